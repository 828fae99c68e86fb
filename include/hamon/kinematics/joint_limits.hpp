#pragma once
/// \file
/// Joint limits of a kinematic tree (seed 5.3.1.1, used by the tracker's
/// optimiser and by motion generation): a box on the rotation vector (log map,
/// radians) of each part's rotation relative to its parent, expressed in the
/// parent-aligned frame of the zero pose. Single-axis limits (knee, elbow
/// flexion) are exact; for combined rotations the box is an approximation
/// that keeps clamping cheap and free of Euler-angle singularities.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <numbers>

#include "hamon/core/assert.hpp"
#include "hamon/kinematics/tree_pose.hpp"

namespace hamon::kinematics {

template <std::size_t N, class Scalar = double>
struct JointLimits {
  using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
  std::array<Vec3, N> lower;  ///< radians, per rotation-vector component
  std::array<Vec3, N> upper;  ///< radians
  std::array<bool, N> limited{};  ///< false: the part rotates freely (the root, by default)

  /// No limits at all.
  JointLimits() {
    lower.fill(Vec3::Constant(-Scalar(std::numbers::pi)));
    upper.fill(Vec3::Constant(Scalar(std::numbers::pi)));
    limited.fill(false);
  }
  /// Sets part i's limits in degrees (lo, hi per axis x, y, z of the parent frame).
  JointLimits& set_deg(std::size_t i, const Vec3& lo_deg, const Vec3& hi_deg) {
    HAMON_ASSERT(i < N, "part " << i << " of " << N);
    HAMON_ASSERT((lo_deg.array() <= hi_deg.array()).all(), "joint limit lower > upper for part " << i);
    const Scalar k = Scalar(std::numbers::pi) / Scalar(180);
    lower[i] = lo_deg * k;
    upper[i] = hi_deg * k;
    limited[i] = true;
    return *this;
  }
  /// True when every limited part's rotation vector lies in its box (with tolerance, radians).
  [[nodiscard]] bool contains(const TreePose<N, Scalar>& pose, Scalar tol = Scalar(1e-6)) const {
    for (std::size_t i = 0; i < N; ++i) {
      if (!limited[i]) continue;
      const Vec3 w = quat_log<Scalar>(pose.rotations[i]);
      if ((w.array() < lower[i].array() - tol).any() || (w.array() > upper[i].array() + tol).any()) return false;
    }
    return true;
  }
  /// The projection onto the limits: every limited part's rotation vector clamped to its box.
  [[nodiscard]] TreePose<N, Scalar> clamp(TreePose<N, Scalar> pose) const {
    for (std::size_t i = 0; i < N; ++i) {
      if (!limited[i]) continue;
      const Vec3 w = quat_log<Scalar>(pose.rotations[i]);
      const Vec3 c = w.cwiseMax(lower[i]).cwiseMin(upper[i]);
      if (c != w) pose.rotations[i] = quat_exp<Scalar>(c);
    }
    return pose;
  }
};

}  // namespace hamon::kinematics
