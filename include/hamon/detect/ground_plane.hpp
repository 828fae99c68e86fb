#pragma once
/// \file
/// The floor plane in the camera frame and the ground frame built on it
/// (seed 3.4: "the ground plane with respect to the camera frame is assumed
/// to be available"); also a RANSAC fit for when it is not.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <optional>

#include "hamon/core/cloud.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/pose.hpp"
#include "hamon/core/random.hpp"

namespace hamon::detect {

/// The floor as `normal . p + offset = 0` in the camera frame, `normal` a unit
/// vector pointing up (away from the floor), so `height(p)` is metres above it.
struct GroundPlane {
  Eigen::Vector3f normal{0.0f, -1.0f, 0.0f};
  float offset = 1.3f;

  /// A camera `height_m` above the floor, pitched down by `tilt_rad` (x right, y down, z forward).
  static GroundPlane from_camera(float height_m, float tilt_rad) {
    GroundPlane g;
    // Up in the world is -y in a level camera; pitching the camera down by
    // tilt rotates the world's up towards +z (forward) in camera coordinates.
    g.normal = Eigen::Vector3f(0.0f, -std::cos(tilt_rad), -std::sin(tilt_rad));
    g.offset = height_m;
    return g;
  }
  /// The floor seen from a camera at `world_T_camera`, world z up and floor z = 0.
  static GroundPlane from_world_pose(const Transformf& world_T_camera) {
    GroundPlane g;
    const Eigen::Matrix3f R = world_T_camera.rotation.toRotationMatrix();
    g.normal = R.transpose() * Eigen::Vector3f::UnitZ();
    g.offset = world_T_camera.translation.z();
    return g;
  }

  [[nodiscard]] float height(const Eigen::Vector3f& p) const { return normal.dot(p) + offset; }

  /// The ground frame: z up along the normal, origin below the camera, x along
  /// the camera's optical axis projected on the floor. Returns ground_T_camera.
  [[nodiscard]] Transformf ground_T_camera() const {
    const Eigen::Vector3f z = normal.normalized();
    Eigen::Vector3f x = Eigen::Vector3f::UnitZ() - z * z.z();  // optical axis on the floor
    if (x.norm() < 1e-4f) x = Eigen::Vector3f::UnitX() - z * z.x();
    x.normalize();
    const Eigen::Vector3f y = z.cross(x);
    Eigen::Matrix3f camera_R_ground;
    camera_R_ground << x, y, z;
    Transformf t;
    t.rotation = Eigen::Quaternionf(camera_R_ground.transpose());
    t.translation = Eigen::Vector3f(0, 0, offset);  // the camera origin is `offset` above the floor
    return t;
  }
};

/// Options of fit_ground_plane().
struct GroundFitOptions {
  int iterations = 200;
  float inlier_m = 0.02f;          ///< RANSAC inlier distance
  float max_angle_rad = 0.5f;      ///< allowed deviation from the prior normal
  float min_inlier_fraction = 0.05f;
  std::uint64_t seed = 1;
};

/// Fits the floor by RANSAC to a cloud (camera frame) near a prior plane:
/// among planes whose normal is within `max_angle_rad` of the prior's, the one
/// with most inliers, lowest first on ties. Returns nullopt when no plane has
/// enough inliers (e.g. the floor is not in view).
inline std::optional<GroundPlane> fit_ground_plane(const Cloudf& points, const GroundPlane& prior,
                                                   const GroundFitOptions& opt = {}) {
  if (opt.iterations < 1) throw ConfigError("GroundFitOptions::iterations", ">= 1");
  if (!(opt.inlier_m > 0)) throw ConfigError("GroundFitOptions::inlier_m", "> 0");
  const Eigen::Index n = points.cols();
  if (n < 3) return std::nullopt;
  Rng rng(opt.seed);
  const float cos_max = std::cos(opt.max_angle_rad);
  std::optional<GroundPlane> best;
  Eigen::Index best_count = 0;
  // Evaluate on a subsample: the plane does not need every point.
  const Eigen::Index step = std::max<Eigen::Index>(1, n / 20000);
  for (int it = 0; it < opt.iterations; ++it) {
    const Eigen::Vector3f a = points.col(rng.uniform_int(0, n - 1)), b = points.col(rng.uniform_int(0, n - 1)),
                          c = points.col(rng.uniform_int(0, n - 1));
    Eigen::Vector3f nrm = (b - a).cross(c - a);
    if (nrm.norm() < 1e-6f) continue;
    nrm.normalize();
    if (nrm.dot(prior.normal) < 0) nrm = -nrm;
    if (nrm.dot(prior.normal) < cos_max) continue;
    const float off = -nrm.dot(a);
    Eigen::Index count = 0;
    for (Eigen::Index i = 0; i < n; i += step) count += std::abs(nrm.dot(points.col(i)) + off) < opt.inlier_m;
    if (count > best_count) {
      best_count = count;
      best = GroundPlane{nrm, off};
    }
  }
  if (!best || float(best_count) < opt.min_inlier_fraction * float((n + step - 1) / step)) return std::nullopt;
  // Least-squares refinement on the inliers.
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
  Eigen::Index m = 0;
  for (Eigen::Index i = 0; i < n; i += step)
    if (std::abs(best->height(points.col(i))) < opt.inlier_m) {
      mean += points.col(i);
      ++m;
    }
  mean /= float(m);
  for (Eigen::Index i = 0; i < n; i += step)
    if (std::abs(best->height(points.col(i))) < opt.inlier_m) {
      const Eigen::Vector3f d = points.col(i) - mean;
      cov += d * d.transpose();
    }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> es(cov);
  Eigen::Vector3f nrm = es.eigenvectors().col(0);
  if (nrm.dot(prior.normal) < 0) nrm = -nrm;
  return GroundPlane{nrm, -nrm.dot(mean)};
}

}  // namespace hamon::detect
