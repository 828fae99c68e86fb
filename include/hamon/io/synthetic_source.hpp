#pragma once
/// \file
/// A small analytic RGB-D scene for demos and tests that need no data files:
/// a room (floor, back wall), a table-height box and a person-sized capsule
/// that walks across, ray-cast exactly. The render module builds full
/// articulated scenes; this one needs Eigen only.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "hamon/core/frame.hpp"
#include "hamon/core/random.hpp"

namespace hamon::io {

struct SyntheticSourceOptions {
  Intrinsics intrinsics = Intrinsics::kinect_qvga();
  int frames = 60;
  double fps = 30.0;
  double camera_height_m = 1.3;   ///< above the floor
  double noise_sigma_mm = 2.0;    ///< at 1 m; grows with depth squared
  std::uint64_t seed = 1;
};

class SyntheticSource {
 public:
  explicit SyntheticSource(SyntheticSourceOptions opt = {}) : opt_(opt), rng_(opt.seed) {
    opt_.intrinsics.validate();
    if (opt_.frames < 0) throw ConfigError("SyntheticSourceOptions::frames", "a count >= 0");
  }
  [[nodiscard]] std::size_t size() const noexcept { return std::size_t(opt_.frames); }

  std::optional<Frame> next() {
    if (index_ >= opt_.frames) return std::nullopt;
    const auto& K = opt_.intrinsics;
    Frame f;
    f.intrinsics = K;
    f.index = index_;
    f.timestamp_s = index_ / opt_.fps;
    f.origin = "synthetic";
    f.depth_mm = DepthImageMm(K.width, K.height);
    ColorImage color(K.width, K.height);
    const double t = opt_.frames > 1 ? double(index_) / (opt_.frames - 1) : 0.0;
    const Eigen::Vector3d person(-1.0 + 2.0 * t, 0.0, 3.0);  // floor-level centre, camera frame x/z
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        const Eigen::Vector3d d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        auto [z, c] = cast(d, person);
        if (z > 0 && z < 8.0) {
          const double sigma = opt_.noise_sigma_mm * z * z;
          f.depth_mm(u, v) = std::uint16_t(std::clamp(std::lround(z * 1000.0 + rng_.normal(0, sigma)), 1L, 65535L));
        }
        color(u, v) = c;
      }
    f.color = std::move(color);
    ++index_;
    return f;
  }

 private:
  // Returns the depth (z, metres) of the first surface along ray d, and its colour.
  std::pair<double, Rgb8> cast(const Eigen::Vector3d& d, const Eigen::Vector3d& person) const {
    const double h = opt_.camera_height_m;
    double best = std::numeric_limits<double>::infinity();
    Rgb8 col{0, 0, 0};
    auto take = [&](double s, Rgb8 c) {
      if (s > 0 && s < best) {
        best = s;
        col = c;
      }
    };
    if (d.y() > 1e-9) take(h / d.y(), {150, 130, 110});           // floor at y = +h
    take(5.0 / d.z(), {200, 200, 190});                            // wall at z = 5
    // table: box x in [0.6, 1.6], y in [h-0.75, h], z in [2.2, 3.0]
    take(ray_box(d, {0.6, h - 0.75, 2.2}, {1.6, h, 3.0}), {120, 80, 40});
    // person: vertical capsule of radius 0.2 from y = h - 0.2 down to y = h - 1.5
    take(ray_capsule(d, person + Eigen::Vector3d(0, h - 1.5, 0), person + Eigen::Vector3d(0, h - 0.2, 0), 0.2),
         {40, 60, 180});
    return {std::isfinite(best) ? best * d.z() : 0.0, col};
  }
  static double ray_box(const Eigen::Vector3d& d, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    double t0 = 0, t1 = 1e9;
    for (int i = 0; i < 3; ++i) {
      if (std::abs(d[i]) < 1e-12) {
        if (0 < lo[i] || 0 > hi[i]) return -1;
        continue;
      }
      double a = lo[i] / d[i], b = hi[i] / d[i];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
    }
    return t0 <= t1 ? t0 : -1;
  }
  static double ray_capsule(const Eigen::Vector3d& d, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
    // Sphere-swept segment: sample the segment finely enough for a picture and a test.
    double best = -1;
    for (int k = 0; k <= 32; ++k) {
      const Eigen::Vector3d c = a + (b - a) * (k / 32.0);
      const double bb = d.dot(c), cc = c.squaredNorm() - r * r, dd = d.squaredNorm();
      const double disc = bb * bb - dd * cc;
      if (disc < 0) continue;
      const double s = (bb - std::sqrt(disc)) / dd;
      if (s > 0 && (best < 0 || s < best)) best = s;
    }
    return best;
  }

  SyntheticSourceOptions opt_;
  Rng rng_;
  int index_ = 0;
};

}  // namespace hamon::io
