#pragma once
/// \file
/// Geometry of a foreground blob in the ground frame and the human check of
/// seed 3.3 (overall size, height-to-width ratio, position relative to the
/// floor), including the lying-on-the-floor case of 3.3.1.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <limits>

#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/core/linalg.hpp"
#include "hamon/detect/ground_plane.hpp"

namespace hamon::detect {

/// A blob measured in the ground frame (z up, metres).
struct BlobGeometry {
  int pixels = 0;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  ///< ground frame
  float top_m = 0;          ///< highest point above the floor
  float bottom_m = 0;       ///< lowest point above the floor
  float major_m = 0;        ///< horizontal extent along the principal axis (robust: 2nd-98th percentile)
  float minor_m = 0;        ///< horizontal extent across it
  Eigen::Vector3f top_point = Eigen::Vector3f::Zero();  ///< camera frame
  int top_u = 0, top_v = 0; ///< pixel of the highest point
  [[nodiscard]] float span_m() const { return top_m - bottom_m; }
};

/// Measures the pixels of `mask` (non-zero) in `depth_mm`. Pixels without
/// depth are ignored; a blob without any depth gives pixels == 0.
inline BlobGeometry measure_blob(DepthViewMm depth_mm, const Intrinsics& K, MaskView mask, const GroundPlane& ground) {
  const Transformf g_T_c = ground.ground_T_camera();
  const Eigen::Matrix3f R = g_T_c.rotation.toRotationMatrix();
  BlobGeometry b;
  std::vector<Eigen::Vector3f> pts;
  float top = -std::numeric_limits<float>::infinity(), bottom = std::numeric_limits<float>::infinity();
  for (int v = 0; v < depth_mm.height(); ++v)
    for (int u = 0; u < depth_mm.width(); ++u) {
      if (!mask(u, v) || !depth_mm(u, v)) continue;
      const Eigen::Vector3f pc = K.back_project<float>(float(u), float(v), 0.001f * depth_mm(u, v));
      const Eigen::Vector3f pg = R * pc + g_T_c.translation;
      pts.push_back(pg);
      if (pg.z() > top) {
        top = pg.z();
        b.top_point = pc;
        b.top_u = u;
        b.top_v = v;
      }
      bottom = std::min(bottom, pg.z());
    }
  b.pixels = int(pts.size());
  if (pts.empty()) return b;
  for (const auto& p : pts) b.centroid += p;
  b.centroid /= float(pts.size());
  b.top_m = top;
  b.bottom_m = bottom;
  Eigen::Matrix2f cov = Eigen::Matrix2f::Zero();
  for (const auto& p : pts) {
    const Eigen::Vector2f d = p.head<2>() - b.centroid.head<2>();
    cov += d * d.transpose();
  }
  const auto es = symmetric_eigen2(cov);
  const Eigen::Vector2f major = es.vectors.col(1), minor = es.vectors.col(0);
  std::vector<float> a, c;
  a.reserve(pts.size());
  c.reserve(pts.size());
  for (const auto& p : pts) {
    const Eigen::Vector2f d = p.head<2>() - b.centroid.head<2>();
    a.push_back(d.dot(major));
    c.push_back(d.dot(minor));
  }
  auto extent = [](std::vector<float>& x) {
    const auto lo = x.begin() + std::ptrdiff_t(x.size() * 2 / 100), hi = x.begin() + std::ptrdiff_t(x.size() * 98 / 100);
    std::nth_element(x.begin(), lo, x.end());
    const float l = *lo;
    std::nth_element(x.begin(), hi, x.end());
    return *hi - l;
  };
  b.major_m = extent(a);
  b.minor_m = extent(c);
  return b;
}

/// What a blob looks like.
enum class BlobKind { not_human, upright, lying };

/// Human-size limits (metres). Defaults cover standing, walking, sitting
/// (lower body hidden by a table) and bending adults.
struct HumanCriteria {
  float min_top_m = 0.85f, max_top_m = 2.2f;    ///< upright: head height range
  float max_bottom_m = 0.9f;                     ///< upright: lowest visible point (a table may hide the legs)
  float min_span_m = 0.45f;                      ///< upright: visible vertical extent
  float min_major_m = 0.15f, max_major_m = 1.3f; ///< upright: horizontal extent
  float min_ratio = 0.6f;                        ///< upright: span / horizontal extent
  float lying_max_top_m = 0.65f;                 ///< lying: nothing higher than this
  float lying_min_major_m = 0.9f, lying_max_major_m = 2.3f;
  float lying_min_minor_m = 0.15f, lying_max_minor_m = 1.0f;
  int min_pixels = 150;                          ///< at QVGA; scale with resolution
};

inline BlobKind classify_blob(const BlobGeometry& b, const HumanCriteria& c = {}) {
  if (b.pixels < c.min_pixels) return BlobKind::not_human;
  if (b.top_m <= c.lying_max_top_m && b.major_m >= c.lying_min_major_m && b.major_m <= c.lying_max_major_m &&
      b.minor_m >= c.lying_min_minor_m && b.minor_m <= c.lying_max_minor_m && b.bottom_m < 0.25f)
    return BlobKind::lying;
  if (b.top_m >= c.min_top_m && b.top_m <= c.max_top_m && b.bottom_m <= c.max_bottom_m && b.span_m() >= c.min_span_m &&
      b.major_m >= c.min_major_m && b.major_m <= c.max_major_m && b.span_m() >= c.min_ratio * b.major_m)
    return BlobKind::upright;
  return BlobKind::not_human;
}

}  // namespace hamon::detect
