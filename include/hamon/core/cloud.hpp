#pragma once
/// \file
/// Point clouds as Eigen 3xN matrices (metres, camera frame) and
/// back-projection of depth images.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "hamon/core/assert.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"

namespace hamon {

template <class Scalar = float>
using Cloud = Eigen::Matrix<Scalar, 3, Eigen::Dynamic>;
using Cloudf = Cloud<float>;
using Cloudd = Cloud<double>;

/// Options of back_project().
struct BackProjectOptions {
  int stride = 1;             ///< take every stride-th pixel in u and v
  float min_depth_m = 0.0f;   ///< readings nearer than this are dropped
  float max_depth_m = 1e9f;   ///< readings farther than this are dropped

  void validate() const {
    if (stride < 1) throw ConfigError("BackProjectOptions::stride", "an integer >= 1");
    if (!(min_depth_m >= 0) || !(max_depth_m > min_depth_m))
      throw ConfigError("BackProjectOptions::min_depth_m/max_depth_m", "0 <= min < max");
  }
};

/// A back-projected cloud with the linear pixel index (v * width + u) of each point.
template <class Scalar = float>
struct PixelCloud {
  Cloud<Scalar> points;
  std::vector<std::int32_t> pixels;
};

namespace detail {
template <class Scalar, class DepthAt>
PixelCloud<Scalar> back_project_impl(int width, int height, const Intrinsics& K, MaskView mask,
                                     const BackProjectOptions& opt, DepthAt depth_at) {
  opt.validate();
  HAMON_ASSERT(K.width == width && K.height == height,
               "intrinsics are " << K.width << 'x' << K.height << ", image is " << width << 'x' << height);
  HAMON_ASSERT(mask.empty() || (mask.width() == width && mask.height() == height),
               "mask is " << mask.width() << 'x' << mask.height() << ", image is " << width << 'x' << height);
  PixelCloud<Scalar> out;
  std::vector<Scalar> xyz;
  xyz.reserve(std::size_t(width / opt.stride + 1) * std::size_t(height / opt.stride + 1) * 3);
  const Scalar ifx = Scalar(1.0 / K.fx), ify = Scalar(1.0 / K.fy);
  for (int v = 0; v < height; v += opt.stride) {
    for (int u = 0; u < width; u += opt.stride) {
      if (!mask.empty() && mask(u, v) == 0) continue;
      const float z = depth_at(u, v);
      if (!(z > opt.min_depth_m) || !(z < opt.max_depth_m)) continue;  // also drops NaN
      xyz.push_back((Scalar(u) - Scalar(K.cx)) * Scalar(z) * ifx);
      xyz.push_back((Scalar(v) - Scalar(K.cy)) * Scalar(z) * ify);
      xyz.push_back(Scalar(z));
      out.pixels.push_back(v * width + u);
    }
  }
  out.points = Eigen::Map<const Cloud<Scalar>>(xyz.data(), 3, Eigen::Index(xyz.size() / 3));
  return out;
}
}  // namespace detail

/// Back-projects raw millimetre depth; pixels with 0 depth, outside the mask
/// (when given) or outside the depth range give no point.
template <class Scalar = float>
PixelCloud<Scalar> back_project(DepthViewMm depth_mm, const Intrinsics& K, MaskView mask = {},
                                const BackProjectOptions& opt = {}) {
  return detail::back_project_impl<Scalar>(depth_mm.width(), depth_mm.height(), K, mask, opt,
                                           [&](int u, int v) { return 0.001f * float(depth_mm(u, v)); });
}

/// Back-projects metric depth (metres; 0 and NaN are no reading).
template <class Scalar = float>
PixelCloud<Scalar> back_project(DepthViewM depth_m, const Intrinsics& K, MaskView mask = {},
                                const BackProjectOptions& opt = {}) {
  return detail::back_project_impl<Scalar>(depth_m.width(), depth_m.height(), K, mask, opt,
                                           [&](int u, int v) { return depth_m(u, v); });
}

/// Projects camera-frame points to pixel coordinates; points at z <= 0 give NaN.
template <class Scalar>
Eigen::Matrix<Scalar, 2, Eigen::Dynamic> project(const Cloud<Scalar>& points, const Intrinsics& K) {
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> uv(2, points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Scalar z = points(2, i);
    if (z > 0) {
      uv(0, i) = Scalar(K.fx) * points(0, i) / z + Scalar(K.cx);
      uv(1, i) = Scalar(K.fy) * points(1, i) / z + Scalar(K.cy);
    } else {
      uv.col(i).setConstant(std::numeric_limits<Scalar>::quiet_NaN());
    }
  }
  return uv;
}

/// The organised cloud of a depth image: column v * width + u is pixel
/// (u, v) in the camera frame (metres), NaN where there is no reading (0 mm),
/// so a person `Mask` of the same size still indexes it (what monitor's
/// workspace, floor and door functions take). back_project() scattered
/// into pixel order.
template <class Scalar = float>
[[nodiscard]] Cloud<Scalar> organised_cloud(DepthViewMm depth_mm, const Intrinsics& K) {
  const auto pc = back_project<Scalar>(depth_mm, K);
  Cloud<Scalar> out = Cloud<Scalar>::Constant(3, Eigen::Index(depth_mm.width()) * depth_mm.height(),
                                              std::numeric_limits<Scalar>::quiet_NaN());
  for (std::size_t k = 0; k < pc.pixels.size(); ++k) out.col(Eigen::Index(pc.pixels[k])) = pc.points.col(Eigen::Index(k));
  return out;
}

}  // namespace hamon
