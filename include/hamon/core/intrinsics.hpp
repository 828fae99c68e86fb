#pragma once
/// \file
/// Pinhole camera intrinsics, projection and back-projection.
/// Camera frame: x right, y down, z forward, metres.
#include <Eigen/Core>
#include <cmath>
#include <concepts>
#include <string>

#include "hamon/core/error.hpp"

namespace hamon {

/// std::lround for pixel coordinates (the nearest integer, halves away from
/// zero), without the library call that std::lround makes: in the per-point
/// loops (rendering the map, projective ICP, resampling template windows)
/// that call showed in profiles. The same results as std::lround; values
/// beyond +-2^29 (and NaN, which gives -2^29) are clamped there, far outside
/// any image, so a caller's range check rejects them and `i +- r` cannot
/// overflow.
template <std::floating_point T>
[[nodiscard]] inline int round_to_pixel(T x) noexcept {
  constexpr T kFar = T(536870912);  // 2^29
  if (!(x > -kFar)) return -536870912;
  if (!(x < kFar)) return 536870912;
  const int i = static_cast<int>(x);     // towards zero
  const T rest = x - static_cast<T>(i);  // exact: i has no more bits than x
  return rest >= T(0.5) ? i + 1 : rest <= T(-0.5) ? i - 1 : i;
}

/// Pinhole intrinsics of a depth or colour camera (pixels).
struct Intrinsics {
  double fx = 0, fy = 0;  ///< focal lengths, pixels
  double cx = 0, cy = 0;  ///< principal point, pixels
  int width = 0, height = 0;

  /// Kinect v1 / Xtion depth camera at 640x480 (OpenNI defaults).
  static Intrinsics kinect_vga() { return {525.0, 525.0, 319.5, 239.5, 640, 480}; }
  /// Kinect v1 / Xtion at 320x240 (QVGA), the resolution hamon tracks at.
  static Intrinsics kinect_qvga() { return kinect_vga().scaled(0.5); }
  /// Asus Xtion PRO Live at 640x480 (its factory focal length).
  static Intrinsics xtion_vga() { return {570.3, 570.3, 319.5, 239.5, 640, 480}; }
  static Intrinsics xtion_qvga() { return xtion_vga().scaled(0.5); }

  /// The intrinsics of the same camera with the image resized by `factor`.
  [[nodiscard]] Intrinsics scaled(double factor) const {
    return {fx * factor, fy * factor, (cx + 0.5) * factor - 0.5, (cy + 0.5) * factor - 0.5,
            static_cast<int>(std::lround(width * factor)), static_cast<int>(std::lround(height * factor))};
  }

  /// The intrinsics of the same camera with the image `margin_px` larger on
  /// every side (the principal point moves with it; negative crops).
  [[nodiscard]] Intrinsics padded(int margin_px) const {
    return {fx, fy, cx + margin_px, cy + margin_px, width + 2 * margin_px, height + 2 * margin_px};
  }

  /// Throws ConfigError when a value is not usable.
  void validate() const {
    if (!(fx > 0) || !std::isfinite(fx)) throw ConfigError("fx", "a positive focal length in pixels");
    if (!(fy > 0) || !std::isfinite(fy)) throw ConfigError("fy", "a positive focal length in pixels");
    if (!std::isfinite(cx)) throw ConfigError("cx", "a finite principal point");
    if (!std::isfinite(cy)) throw ConfigError("cy", "a finite principal point");
    if (width <= 0) throw ConfigError("width", "a positive image width");
    if (height <= 0) throw ConfigError("height", "a positive image height");
  }

  [[nodiscard]] bool contains(double u, double v) const {
    return u >= 0 && v >= 0 && u < width && v < height;
  }

  /// Camera-frame point (metres) to pixel coordinates (u right, v down).
  template <class Scalar>
  [[nodiscard]] Eigen::Matrix<Scalar, 2, 1> project(const Eigen::Matrix<Scalar, 3, 1>& p) const {
    return {static_cast<Scalar>(fx) * p.x() / p.z() + static_cast<Scalar>(cx),
            static_cast<Scalar>(fy) * p.y() / p.z() + static_cast<Scalar>(cy)};
  }

  /// Pixel (u, v) at depth z (metres) to a camera-frame point.
  template <class Scalar>
  [[nodiscard]] Eigen::Matrix<Scalar, 3, 1> back_project(Scalar u, Scalar v, Scalar z) const {
    return {(u - static_cast<Scalar>(cx)) * z / static_cast<Scalar>(fx),
            (v - static_cast<Scalar>(cy)) * z / static_cast<Scalar>(fy), z};
  }

  friend bool operator==(const Intrinsics&, const Intrinsics&) = default;
};

}  // namespace hamon
