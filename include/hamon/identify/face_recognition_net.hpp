#pragma once
/// \file
/// The 128-D face embedding network of seed 4.2 step d. The seed used
/// OpenFace's triplet network (96x96 input, 128-D); hamon runs dlib's
/// ResNet-34-like metric network (29 convolutions, 150x150 RGB input,
/// 128-D output, trained with a pairwise hinge loss so that the Euclidean
/// distance between two faces of one person is below ~0.6) in the form
/// shipped by `@vladmandic/face-api` 1.7.15 (`face_recognition_model.*`),
/// with its own forward pass over Eigen.
#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/identify/detail/cnn.hpp"
#include "hamon/identify/tfjs_weights.hpp"

namespace hamon::identify {

/// A 128-D face descriptor (unitless; not normalised, its norm is about 1).
using FaceEmbedding = Eigen::Matrix<float, 128, 1>;

/// Forward pass of face-api's FaceRecognitionNet. Load once, then call
/// `operator()` from any thread (the object is immutable after loading).
class FaceRecognitionNet {
 public:
  static constexpr int kInputSize = 150;  ///< input crop side, pixels
  static constexpr const char* kManifest = "face_recognition_model-weights_manifest.json";

  /// Loads `face_recognition_model-weights_manifest.json` and its `.bin`
  /// from `model_dir` (see scripts/setup.d/face-models.sh). Throws
  /// FileError for missing, truncated or inconsistent files.
  static FaceRecognitionNet load(const std::filesystem::path& model_dir) {
    FaceRecognitionNet net;
    net.w_ = TfjsWeights::load(model_dir / kManifest);
    net.check_shapes();
    return net;
  }

  /// Embedding of a 150x150 RGB face crop (aligned as in FaceAligner).
  /// Throws InputError for another size.
  [[nodiscard]] FaceEmbedding operator()(ImageView<const Rgb8> crop) const {
    if (crop.width() != kInputSize || crop.height() != kInputSize)
      throw InputError("FaceRecognitionNet needs a " + std::to_string(kInputSize) + "x" + std::to_string(kInputSize) +
                       " crop, got " + std::to_string(crop.width()) + "x" + std::to_string(crop.height()));
    using namespace detail;
    // The network was trained on (RGB - mean) / 255.
    FeatureMap x(kInputSize, kInputSize, 3);
    constexpr float mean[3] = {122.782f, 117.001f, 104.298f};
    for (int v = 0; v < kInputSize; ++v)
      for (int u = 0; u < kInputSize; ++u) {
        const Rgb8 p = crop(u, v);
        float* d = x.px(v, u);
        d[0] = (float(p.r) - mean[0]) / 255.0f;
        d[1] = (float(p.g) - mean[1]) / 255.0f;
        d[2] = (float(p.b) - mean[2]) / 255.0f;
      }
    x = conv_layer(x, "conv32_down", 2, Padding::valid, true);
    x = pool_valid<true>(x, 3, 2);
    for (const char* n : {"conv32_1", "conv32_2", "conv32_3"}) x = residual(x, n);
    x = residual_down(x, "conv64_down");
    for (const char* n : {"conv64_1", "conv64_2", "conv64_3"}) x = residual(x, n);
    x = residual_down(x, "conv128_down");
    for (const char* n : {"conv128_1", "conv128_2"}) x = residual(x, n);
    x = residual_down(x, "conv256_down");
    for (const char* n : {"conv256_1", "conv256_2"}) x = residual(x, n);
    x = residual_down(x, "conv256_down_out");
    const Eigen::RowVectorXf avg = x.mat().colwise().mean();
    const auto& fc = w_.get("fc");
    Eigen::Map<const FeatureMap::Mat> W(fc.values.data(), 256, 128);
    return (avg * W).transpose();
  }

  [[nodiscard]] const TfjsWeights& weights() const noexcept { return w_; }

 private:
  FaceRecognitionNet() = default;

  void check_shapes() const {
    auto conv = [&](const std::string& p, int k, int cin, int cout) {
      (void)w_.get(p + "/conv/filters", {k, k, cin, cout});
      (void)w_.get(p + "/conv/bias", {cout});
      (void)w_.get(p + "/scale/weights", {cout});
      (void)w_.get(p + "/scale/biases", {cout});
    };
    conv("conv32_down", 7, 3, 32);
    auto res = [&](const std::string& p, int cin, int cout) {
      conv(p + "/conv1", 3, cin, cout);
      conv(p + "/conv2", 3, cout, cout);
    };
    for (const char* n : {"conv32_1", "conv32_2", "conv32_3"}) res(n, 32, 32);
    res("conv64_down", 32, 64);
    for (const char* n : {"conv64_1", "conv64_2", "conv64_3"}) res(n, 64, 64);
    res("conv128_down", 64, 128);
    for (const char* n : {"conv128_1", "conv128_2"}) res(n, 128, 128);
    res("conv256_down", 128, 256);
    for (const char* n : {"conv256_1", "conv256_2", "conv256_down_out"}) res(n, 256, 256);
    (void)w_.get("fc", {256, 128});
  }

  detail::FeatureMap conv_layer(const detail::FeatureMap& x, const std::string& p, int stride, detail::Padding pad,
                                bool with_relu) const {
    auto out = detail::conv2d(x, w_.get(p + "/conv/filters"), w_.get(p + "/conv/bias"), stride, pad);
    detail::scale_channels(out, w_.get(p + "/scale/weights"), w_.get(p + "/scale/biases"));
    if (with_relu) detail::relu(out);
    return out;
  }
  detail::FeatureMap residual(const detail::FeatureMap& x, const std::string& p) const {
    auto out = conv_layer(x, p + "/conv1", 1, detail::Padding::same, true);
    out = conv_layer(out, p + "/conv2", 1, detail::Padding::same, false);
    for (std::size_t i = 0; i < out.v.size(); ++i) out.v[i] = std::max(out.v[i] + x.v[i], 0.0f);
    return out;
  }
  // Down-sampling block: the shortcut is a 2x2 average pool with zero
  // channels appended; when the strided VALID conv yields one row/column
  // fewer than the pool, the conv output is zero-padded at the bottom/right
  // (as face-api does to mirror dlib's layout).
  detail::FeatureMap residual_down(const detail::FeatureMap& x, const std::string& p) const {
    auto conv = conv_layer(x, p + "/conv1", 2, detail::Padding::valid, true);
    conv = conv_layer(conv, p + "/conv2", 1, detail::Padding::same, false);
    const auto pooled = detail::pool_valid<false>(x, 2, 2);
    detail::FeatureMap out(pooled.h, pooled.w, conv.c);
    for (int y = 0; y < out.h; ++y)
      for (int u = 0; u < out.w; ++u) {
        float* d = out.px(y, u);
        if (y < conv.h && u < conv.w) std::copy(conv.px(y, u), conv.px(y, u) + conv.c, d);
        const float* s = pooled.px(y, u);
        for (int ch = 0; ch < pooled.c; ++ch) d[ch] += s[ch];
        for (int ch = 0; ch < out.c; ++ch) d[ch] = std::max(d[ch], 0.0f);
      }
    return out;
  }

  TfjsWeights w_;
};

}  // namespace hamon::identify
