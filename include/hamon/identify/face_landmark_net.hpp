#pragma once
/// \file
/// The 68-point facial landmark network of seed 4.2 step b. The seed used
/// a public landmark detector robust to about 20 degrees of yaw; hamon runs
/// face-api's FaceLandmark68Net (four dense blocks of depthwise-separable
/// convolutions on a 112x112 RGB crop, then a fully connected layer giving
/// 68 (x, y) pairs in [0, 1] of the crop), with its own forward pass.
/// Point order is the iBUG 300-W one: 0-16 jaw, 17-26 brows, 27-35 nose,
/// 36-41 right eye (image left), 42-47 left eye, 48-67 mouth.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/identify/detail/cnn.hpp"
#include "hamon/identify/tfjs_weights.hpp"

namespace hamon::identify {

/// 68 landmark positions, pixels of the image they were found in.
using FaceLandmarks = std::array<Eigen::Vector2f, 68>;

/// Forward pass of face-api's FaceLandmark68Net.
class FaceLandmarkNet {
 public:
  static constexpr int kInputSize = 112;  ///< input crop side, pixels
  static constexpr const char* kManifest = "face_landmark_68_model-weights_manifest.json";

  /// Loads `face_landmark_68_model-weights_manifest.json` and its `.bin`
  /// from `model_dir`. Throws FileError for missing or corrupt files.
  static FaceLandmarkNet load(const std::filesystem::path& model_dir) {
    FaceLandmarkNet net;
    net.w_ = TfjsWeights::load(model_dir / kManifest);
    net.check_shapes();
    return net;
  }

  /// The network's raw output on a 112x112 RGB crop: 136 values, x0 y0 x1
  /// y1 ..., each a fraction of the crop side. Throws InputError for
  /// another size.
  [[nodiscard]] Eigen::Matrix<float, 136, 1> raw(ImageView<const Rgb8> crop) const {
    if (crop.width() != kInputSize || crop.height() != kInputSize)
      throw InputError("FaceLandmarkNet needs a 112x112 crop, got " + std::to_string(crop.width()) + "x" +
                       std::to_string(crop.height()));
    using namespace detail;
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
    for (int b = 0; b < 4; ++b) x = dense_block(x, "dense" + std::to_string(b), b == 0);
    x = pool_valid<false>(x, 7, 2);
    const auto& fw = w_.get("fc/weights");
    const auto& fb = w_.get("fc/bias");
    Eigen::Map<const FeatureMap::Mat> W(fw.values.data(), 256, 136);
    Eigen::Map<const Eigen::RowVectorXf> B(fb.values.data(), 136);
    const Eigen::RowVectorXf out = Eigen::Map<const Eigen::RowVectorXf>(x.v.data(), 256) * W + B;
    return out.transpose();
  }

  /// Landmarks (pixels of the crop) of a 112x112 crop.
  [[nodiscard]] FaceLandmarks operator()(ImageView<const Rgb8> crop) const {
    const auto r = raw(crop);
    FaceLandmarks l;
    for (int i = 0; i < 68; ++i) l[i] = Eigen::Vector2f(r[2 * i], r[2 * i + 1]) * float(kInputSize);
    return l;
  }

 private:
  FaceLandmarkNet() = default;

  void check_shapes() const {
    int cin = 3;
    for (int b = 0; b < 4; ++b) {
      const int c = 32 << b;
      const std::string p = "dense" + std::to_string(b);
      if (b == 0) {
        (void)w_.get(p + "/conv0/filters", {3, 3, 3, c});
      } else {
        (void)w_.get(p + "/conv0/depthwise_filter", {3, 3, cin, 1});
        (void)w_.get(p + "/conv0/pointwise_filter", {1, 1, cin, c});
      }
      (void)w_.get(p + "/conv0/bias", {c});
      for (int k = 1; k <= 3; ++k) {
        const std::string q = p + "/conv" + std::to_string(k);
        (void)w_.get(q + "/depthwise_filter", {3, 3, c, 1});
        (void)w_.get(q + "/pointwise_filter", {1, 1, c, c});
        (void)w_.get(q + "/bias", {c});
      }
      cin = c;
    }
    (void)w_.get("fc/weights", {256, 136});
    (void)w_.get("fc/bias", {136});
  }

  detail::FeatureMap sep(const detail::FeatureMap& x, const std::string& p, int stride) const {
    return detail::separable_conv2d(x, w_.get(p + "/depthwise_filter"), w_.get(p + "/pointwise_filter"),
                                    w_.get(p + "/bias"), stride);
  }
  // A dense block: out1 = relu(conv0 stride 2); out_k = sepconv(relu(sum of
  // the previous outputs)); the block returns relu(out1 + ... + out4).
  detail::FeatureMap dense_block(const detail::FeatureMap& x, const std::string& p, bool first) const {
    using namespace detail;
    FeatureMap out1 = first ? conv2d(x, w_.get(p + "/conv0/filters"), w_.get(p + "/conv0/bias"), 2, Padding::same)
                            : sep(x, p + "/conv0", 2);
    relu(out1);
    FeatureMap sum = out1;  // out1 + ... + out_k, before the ReLU
    FeatureMap in = out1;   // relu(sum): the next separable conv's input
    for (int k = 1; k <= 3; ++k) {
      const FeatureMap out = sep(in, p + "/conv" + std::to_string(k), 1);
      for (std::size_t i = 0; i < sum.v.size(); ++i) {
        sum.v[i] += out.v[i];
        in.v[i] = std::max(sum.v[i], 0.0f);
      }
    }
    return in;
  }

  TfjsWeights w_;
};

}  // namespace hamon::identify
