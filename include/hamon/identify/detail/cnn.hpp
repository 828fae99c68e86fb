#pragma once
/// \file
/// A small CPU forward pass for the face networks: HWC float feature maps,
/// convolution by im2col + Eigen GEMM, depthwise convolution, pooling, with
/// TensorFlow's SAME/VALID padding rules (the networks were trained in
/// TensorFlow, so the padding must match theirs exactly).
#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "hamon/core/assert.hpp"
#include "hamon/identify/tfjs_weights.hpp"

namespace hamon::identify::detail {

/// A feature map, height x width x channels, channels fastest.
struct FeatureMap {
  int h = 0, w = 0, c = 0;
  std::vector<float> v;
  FeatureMap() = default;
  FeatureMap(int h_, int w_, int c_) : h(h_), w(w_), c(c_), v(std::size_t(h_) * w_ * c_, 0.0f) {}
  float* px(int y, int x) { return v.data() + (std::size_t(y) * w + x) * c; }
  const float* px(int y, int x) const { return v.data() + (std::size_t(y) * w + x) * c; }
  using Mat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  /// (h*w) x c matrix view.
  Eigen::Map<Mat> mat() { return {v.data(), Eigen::Index(h) * w, c}; }
  Eigen::Map<const Mat> mat() const { return {v.data(), Eigen::Index(h) * w, c}; }
};

enum class Padding { same, valid };

/// Output size and leading padding of TensorFlow's rule.
struct PadInfo {
  int out = 0, before = 0;
};
inline PadInfo pad_info(int in, int k, int stride, Padding p) {
  if (p == Padding::valid) return {(in - k + stride) / stride, 0};  // ceil((in - k + 1) / stride)
  const int out = (in + stride - 1) / stride;
  const int total = std::max(0, (out - 1) * stride + k - in);
  return {out, total / 2};
}

/// Dense convolution with filters [k, k, cin, cout] (TF order) and bias [cout].
inline FeatureMap conv2d(const FeatureMap& x, const Tensor& filters, const Tensor& bias, int stride, Padding pad) {
  const int k = filters.shape[0], cin = filters.shape[2], cout = filters.shape[3];
  HAMON_ASSERT(filters.shape[1] == k && cin == x.c, "filter " << TfjsWeights::shape_string(filters.shape)
                                                              << " does not fit " << x.c << " input channels");
  const auto py = pad_info(x.h, k, stride, pad), px = pad_info(x.w, k, stride, pad);
  FeatureMap out(py.out, px.out, cout);
  const int K = k * k * cin;
  FeatureMap::Mat cols(Eigen::Index(py.out) * px.out, K);
  for (int oy = 0; oy < py.out; ++oy)
    for (int ox = 0; ox < px.out; ++ox) {
      float* dst = cols.data() + (Eigen::Index(oy) * px.out + ox) * K;
      for (int ky = 0; ky < k; ++ky) {
        const int iy = oy * stride + ky - py.before;
        for (int kx = 0; kx < k; ++kx, dst += cin) {
          const int ix = ox * stride + kx - px.before;
          if (iy < 0 || iy >= x.h || ix < 0 || ix >= x.w)
            std::fill(dst, dst + cin, 0.0f);
          else
            std::copy(x.px(iy, ix), x.px(iy, ix) + cin, dst);
        }
      }
    }
  Eigen::Map<const FeatureMap::Mat> W(filters.values.data(), K, cout);
  Eigen::Map<const Eigen::RowVectorXf> b(bias.values.data(), cout);
  out.mat().noalias() = cols * W;
  out.mat().rowwise() += b;
  return out;
}

/// Depthwise convolution (filters [k, k, c, 1]) followed by a pointwise
/// convolution ([1, 1, c, cout]) and bias: TF's separableConv2d.
inline FeatureMap separable_conv2d(const FeatureMap& x, const Tensor& depthwise, const Tensor& pointwise,
                                   const Tensor& bias, int stride) {
  const int k = depthwise.shape[0], c = x.c;
  HAMON_ASSERT(depthwise.shape[2] == c && pointwise.shape[2] == c, "separable filter does not fit " << c << " channels");
  const auto py = pad_info(x.h, k, stride, Padding::same), px = pad_info(x.w, k, stride, Padding::same);
  FeatureMap dw(py.out, px.out, c);
  for (int oy = 0; oy < py.out; ++oy)
    for (int ox = 0; ox < px.out; ++ox) {
      float* dst = dw.px(oy, ox);
      for (int ky = 0; ky < k; ++ky) {
        const int iy = oy * stride + ky - py.before;
        if (iy < 0 || iy >= x.h) continue;
        for (int kx = 0; kx < k; ++kx) {
          const int ix = ox * stride + kx - px.before;
          if (ix < 0 || ix >= x.w) continue;
          const float* src = x.px(iy, ix);
          const float* f = depthwise.values.data() + std::size_t(ky * k + kx) * c;
          for (int ch = 0; ch < c; ++ch) dst[ch] += src[ch] * f[ch];
        }
      }
    }
  const int cout = pointwise.shape[3];
  FeatureMap out(dw.h, dw.w, cout);
  Eigen::Map<const FeatureMap::Mat> W(pointwise.values.data(), c, cout);
  Eigen::Map<const Eigen::RowVectorXf> b(bias.values.data(), cout);
  out.mat().noalias() = dw.mat() * W;
  out.mat().rowwise() += b;
  return out;
}

/// Per-channel affine y = x * w + b (the "scale" layer after each conv).
inline void scale_channels(FeatureMap& x, const Tensor& w, const Tensor& b) {
  Eigen::Map<const Eigen::RowVectorXf> W(w.values.data(), x.c), B(b.values.data(), x.c);
  auto m = x.mat();
  m.array().rowwise() *= W.array();
  m.rowwise() += B;
}

inline void relu(FeatureMap& x) {
  for (auto& a : x.v) a = std::max(a, 0.0f);
}

/// Max or average pooling with VALID padding.
template <bool Max>
inline FeatureMap pool_valid(const FeatureMap& x, int k, int stride) {
  const auto py = pad_info(x.h, k, stride, Padding::valid), px = pad_info(x.w, k, stride, Padding::valid);
  FeatureMap out(py.out, px.out, x.c);
  for (int oy = 0; oy < py.out; ++oy)
    for (int ox = 0; ox < px.out; ++ox) {
      float* dst = out.px(oy, ox);
      std::fill(dst, dst + x.c, Max ? -std::numeric_limits<float>::infinity() : 0.0f);
      int n = 0;
      for (int ky = 0; ky < k; ++ky)
        for (int kx = 0; kx < k; ++kx) {
          const int iy = oy * stride + ky, ix = ox * stride + kx;
          if (iy >= x.h || ix >= x.w) continue;
          const float* src = x.px(iy, ix);
          ++n;
          for (int ch = 0; ch < x.c; ++ch) dst[ch] = Max ? std::max(dst[ch], src[ch]) : dst[ch] + src[ch];
        }
      if (!Max)
        for (int ch = 0; ch < x.c; ++ch) dst[ch] /= float(n);
    }
  return out;
}

}  // namespace hamon::identify::detail
