#pragma once
/// \file
/// Exact 2D Euclidean distance transforms of binary images (Felzenszwalb &
/// Huttenlocher, "Distance Transforms of Sampled Functions", 2012) and a
/// bilinear value+gradient lookup, for the tracker's 2D reciprocal term
/// (seed 5.3.1.3, "2D reciprocal error": template vertices projected into the
/// SDF of the observed silhouette).
///
/// Pixel (u, v) is the centre of column u, row v (hamon's Intrinsics put
/// pixel centres at integer coordinates); distances are in pixels.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "hamon/core/assert.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"

namespace hamon::sdf {

namespace detail {

/// Column pass for a binary image: per pixel, the vertical distance (pixels)
/// to the nearest feature in its column, or +inf. Row-by-row scans so that
/// the inner loops run over contiguous, vectorisable rows.
template <class IsFeature>
void column_distances(int w, int h, IsFeature&& is_feature, std::vector<float>& g) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  g.assign(std::size_t(w) * std::size_t(h), inf);
  for (int y = 0; y < h; ++y) {
    float* row = g.data() + std::size_t(y) * w;
    const float* prev = y > 0 ? row - w : nullptr;
    for (int x = 0; x < w; ++x) row[x] = is_feature(x, y) ? 0.f : (prev ? prev[x] + 1.f : inf);
  }
  for (int y = h - 2; y >= 0; --y) {
    float* row = g.data() + std::size_t(y) * w;
    const float* next = row + w;
    for (int x = 0; x < w; ++x) row[x] = std::min(row[x], next[x] + 1.f);
  }
}

/// Row pass: squared distances from the lower envelope of parabolas
/// (x - q)^2 + g(q)^2 over the finite entries of `g` (one row, n pixels).
inline void row_envelope(const float* g, int n, float* out, std::vector<int>& v, std::vector<float>& z) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  v.resize(std::size_t(n));
  z.resize(std::size_t(n) + 1);
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (!(g[q] < inf)) continue;
    const float fq = g[q] * g[q] + float(q) * float(q);
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -inf;
      z[1] = inf;
      continue;
    }
    float s;
    for (;;) {  // z[0] = -inf ends the loop at k = 0 at the latest
      const int p = v[std::size_t(k)];
      const float fp = g[p] * g[p] + float(p) * float(p);
      s = (fq - fp) / (2.f * float(q - p));
      if (s > z[std::size_t(k)]) break;
      --k;
    }
    ++k;
    v[std::size_t(k)] = q;
    z[std::size_t(k)] = s;
    z[std::size_t(k) + 1] = inf;
  }
  if (k < 0) {
    std::fill(out, out + n, inf);
    return;
  }
  int j = 0;
  for (int x = 0; x < n; ++x) {
    while (z[std::size_t(j) + 1] < float(x)) ++j;
    const int p = v[std::size_t(j)];
    const float dx = float(x - p);
    out[x] = dx * dx + g[p] * g[p];
  }
}

template <class IsFeature>
Image<float> squared_edt(int w, int h, IsFeature&& is_feature) {
  std::vector<float> g;
  column_distances(w, h, is_feature, g);
  Image<float> out(w, h);
  std::vector<int> v;
  std::vector<float> z;
  for (int y = 0; y < h; ++y) row_envelope(g.data() + std::size_t(y) * w, w, &out(0, y), v, z);
  return out;
}

}  // namespace detail

/// Squared Euclidean distance (pixels^2) from every pixel to the nearest
/// non-zero pixel of `features`; 0 on features, +inf when there is none.
inline Image<float> squared_distance_transform(MaskView features) {
  return detail::squared_edt(features.width(), features.height(),
                             [&](int x, int y) { return features(x, y) != 0; });
}

/// Euclidean distance (pixels) from every pixel to the nearest non-zero pixel
/// of `features`; 0 on features, +inf when there is none. Exact; equals
/// cv::distanceTransform(features == 0, DIST_L2, DIST_MASK_PRECISE).
inline Image<float> distance_transform(MaskView features) {
  Image<float> d = squared_distance_transform(features);
  for (auto& x : d.pixels()) x = std::sqrt(x);
  return d;
}

/// Signed distance (pixels) of a silhouette (non-zero = inside): outside it
/// is (distance to the nearest silhouette pixel) - 1/2, inside it is
/// -((distance to the nearest background pixel) - 1/2), so the zero level
/// runs half-way between boundary pixels. Pixels beyond the image border
/// count as background (a silhouette touching the border stays finite).
/// Throws InputError for an empty image or an empty silhouette.
inline Image<float> signed_distance_transform(MaskView silhouette) {
  const int w = silhouette.width(), h = silhouette.height();
  if (silhouette.empty()) throw InputError("signed_distance_transform: empty image");
  Image<float> out = detail::squared_edt(w, h, [&](int x, int y) { return silhouette(x, y) != 0; });
  if (!(out(0, 0) < std::numeric_limits<float>::infinity()))
    throw InputError("signed_distance_transform: the silhouette has no pixel");
  const Image<float> in = detail::squared_edt(w, h, [&](int x, int y) { return silhouette(x, y) == 0; });
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (silhouette(x, y) == 0) {
        out(x, y) = std::sqrt(out(x, y)) - 0.5f;
      } else {
        const float border = float(std::min({x + 1, y + 1, w - x, h - y}));
        out(x, y) = -(std::min(std::sqrt(in(x, y)), border) - 0.5f);
      }
    }
  return out;
}

/// A 2D distance field (pixels) with bilinear value+gradient lookup.
/// Outside the image, the query is clamped to the pixel-centre box
/// [0, w-1] x [0, h-1] giving c, and the value is field(c) + |p - c| (the 2D
/// twin of SdfGrid's rule: continuous, gradient pointing away from the image).
template <class Scalar = float>
class DistanceField2D {
 public:
  using Vec2 = Eigen::Matrix<Scalar, 2, 1>;
  DistanceField2D() = default;
  /// Takes a finite field of at least 2x2 pixels; InputError otherwise.
  explicit DistanceField2D(Image<float> field) : f_(std::move(field)) {
    if (f_.width() < 2 || f_.height() < 2) throw InputError("DistanceField2D: the field must be at least 2x2 pixels");
    for (float x : f_.pixels())
      if (!std::isfinite(x)) throw InputError("DistanceField2D: the field has non-finite values (no feature pixel?)");
    hx_ = Scalar(f_.width() - 1);
    hy_ = Scalar(f_.height() - 1);
  }
  [[nodiscard]] const Image<float>& field() const noexcept { return f_; }
  [[nodiscard]] int width() const noexcept { return f_.width(); }
  [[nodiscard]] int height() const noexcept { return f_.height(); }

  /// Value (pixels) at image point (u, v) and its gradient (pixels per pixel).
  Scalar value_and_gradient(Scalar u, Scalar v, Vec2& gradient) const {
    HAMON_ASSERT(!f_.empty(), "lookup in an empty DistanceField2D");
    const Scalar cu = std::min(hx_, std::max(Scalar(0), u));
    const Scalar cv = std::min(hy_, std::max(Scalar(0), v));
    const int iu = std::min(int(cu), f_.width() - 2), iv = std::min(int(cv), f_.height() - 2);
    const Scalar fu = cu - Scalar(iu), fv = cv - Scalar(iv);
    const float* r0 = &f_(iu, iv);
    const float* r1 = r0 + f_.width();
    const Scalar a = r0[0], b = r0[1], c = r1[0], d = r1[1];
    const Scalar top = a + fu * (b - a), bottom = c + fu * (d - c);
    Scalar value = top + fv * (bottom - top);
    Scalar gu = (b - a) + fv * ((d - c) - (b - a));
    Scalar gv = bottom - top;
    const Scalar ou = u - cu, ov = v - cv, o2 = ou * ou + ov * ov;
    if (!(o2 <= 0)) [[unlikely]] {  // outside, or NaN
      const Scalar o = std::sqrt(o2);
      value += o;
      gu = (ou != 0 ? Scalar(0) : gu) + ou / o;
      gv = (ov != 0 ? Scalar(0) : gv) + ov / o;
    }
    gradient = Vec2(gu, gv);
    return value;
  }
  [[nodiscard]] Scalar value(Scalar u, Scalar v) const {
    Vec2 g;
    return value_and_gradient(u, v, g);
  }

 private:
  Image<float> f_;
  Scalar hx_ = 0, hy_ = 0;
};

}  // namespace hamon::sdf
