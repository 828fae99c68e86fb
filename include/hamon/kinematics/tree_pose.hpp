#pragma once
/// \file
/// The pose vector of a kinematic tree (seed 5.3.1.1): a global translation,
/// one unit quaternion per rigid part (the root's relative to the world, every
/// other part's relative to its parent) and the global scale g.
///
/// Ambient layout (`vector()` / `from_vector()`), size 3 + 4N + 1:
///   [ tx ty tz | q0.w q0.x q0.y q0.z | ... | q(N-1).w .. q(N-1).z | g ]
/// Tangent layout (`retract()` / `local()`), size 3 + 3N + 1, the space an
/// optimiser such as BFGS works in:
///   [ dtx dty dtz | w0x w0y w0z | ... | w(N-1)x .. w(N-1)z | dg ]
/// where `w_i` is a rotation vector (radians) applied on the right of q_i
/// (a rotation about axes of part i's own frame) and dg a scale increment.
/// The retraction renormalises every quaternion, so an unconstrained step can
/// never leave the manifold of unit quaternions.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstddef>

#include "hamon/core/assert.hpp"

namespace hamon::kinematics {

/// exp map: rotation vector (radians) to unit quaternion; exact near zero.
template <class Scalar>
[[nodiscard]] Eigen::Quaternion<Scalar> quat_exp(const Eigen::Matrix<Scalar, 3, 1>& w) {
  const Scalar theta2 = w.squaredNorm();
  if (theta2 < Scalar(1e-12)) {
    // second-order series keeps |q| = 1 to rounding and stays differentiable
    Eigen::Quaternion<Scalar> q(Scalar(1) - theta2 / Scalar(8), w.x() / 2, w.y() / 2, w.z() / 2);
    return q.normalized();
  }
  const Scalar theta = std::sqrt(theta2);
  const Scalar s = std::sin(theta / 2) / theta;
  return Eigen::Quaternion<Scalar>(std::cos(theta / 2), s * w.x(), s * w.y(), s * w.z());
}

/// log map: unit quaternion to rotation vector (radians), angle in [0, pi].
template <class Scalar>
[[nodiscard]] Eigen::Matrix<Scalar, 3, 1> quat_log(Eigen::Quaternion<Scalar> q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // the shorter of the two equal rotations
  const Eigen::Matrix<Scalar, 3, 1> v = q.vec();
  const Scalar n = v.norm();
  if (n < Scalar(1e-9)) return Scalar(2) * v / q.w();
  return (Scalar(2) * std::atan2(n, q.w()) / n) * v;
}

/// A pose of a tree of N rigid parts. Units: metres, radians; g is unitless.
template <std::size_t N, class Scalar = double>
struct TreePose {
  static_assert(N >= 1, "a kinematic tree needs at least one part");
  using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
  using Quat = Eigen::Quaternion<Scalar>;
  static constexpr std::size_t part_count = N;
  static constexpr int ambient_dim = int(3 + 4 * N + 1);
  static constexpr int tangent_dim = int(3 + 3 * N + 1);
  using Ambient = Eigen::Matrix<Scalar, ambient_dim, 1>;
  using Tangent = Eigen::Matrix<Scalar, tangent_dim, 1>;
  /// Tangent index of the translation, of part i's rotation vector and of g.
  static constexpr int translation_index = 0;
  static constexpr int rotation_index(std::size_t i) { return int(3 + 3 * i); }
  static constexpr int scale_index = int(3 + 3 * N);

  Vec3 translation = Vec3::Zero();  ///< world position of the root part's origin (metres)
  std::array<Quat, N> rotations;    ///< [0]: world_R_root; [i > 0]: parent_R_part at this pose
  Scalar scale = 1;                 ///< global scale g (seed Figure 8), > 0

  TreePose() { rotations.fill(Quat::Identity()); }

  [[nodiscard]] Ambient vector() const {
    Ambient v;
    v.template head<3>() = translation;
    for (std::size_t i = 0; i < N; ++i)
      v.template segment<4>(Eigen::Index(3 + 4 * i)) << rotations[i].w(), rotations[i].x(), rotations[i].y(),
          rotations[i].z();
    v(ambient_dim - 1) = scale;
    return v;
  }
  /// Reads the ambient layout; quaternions are normalised. Asserts finite
  /// values, non-zero quaternions and g > 0.
  [[nodiscard]] static TreePose from_vector(const Ambient& v) {
    HAMON_ASSERT(v.allFinite(), "pose vector has non-finite entries");
    TreePose p;
    p.translation = v.template head<3>();
    for (std::size_t i = 0; i < N; ++i) {
      const auto s = v.template segment<4>(Eigen::Index(3 + 4 * i));
      HAMON_ASSERT(s.norm() > Scalar(1e-9), "quaternion of part " << i << " is zero");
      p.rotations[i] = Quat(s(0), s(1), s(2), s(3)).normalized();
    }
    p.scale = v(ambient_dim - 1);
    HAMON_ASSERT(p.scale > 0, "global scale g must be positive, got " << p.scale);
    return p;
  }

  /// The pose moved by a tangent step: t += dt, q_i <- normalise(q_i exp(w_i)),
  /// g <- g exp(dg / g) (first order g + dg, but never leaves g > 0).
  [[nodiscard]] TreePose retract(const Tangent& delta) const {
    TreePose p;
    p.translation = translation + delta.template head<3>();
    for (std::size_t i = 0; i < N; ++i)
      p.rotations[i] =
          (rotations[i] * quat_exp<Scalar>(delta.template segment<3>(rotation_index(i)))).normalized();
    p.scale = scale * std::exp(delta(scale_index) / scale);
    return p;
  }
  /// The tangent step d with retract(d) == other (inverse of retract).
  [[nodiscard]] Tangent local(const TreePose& other) const {
    Tangent d;
    d.template head<3>() = other.translation - translation;
    for (std::size_t i = 0; i < N; ++i)
      d.template segment<3>(rotation_index(i)) = quat_log<Scalar>(rotations[i].conjugate() * other.rotations[i]);
    d(scale_index) = scale * std::log(other.scale / scale);
    return d;
  }
  /// Interpolation: lerp of translation and g, slerp of every quaternion; w in [0, 1].
  [[nodiscard]] static TreePose interpolate(const TreePose& a, const TreePose& b, Scalar w) {
    TreePose p;
    p.translation = (1 - w) * a.translation + w * b.translation;
    for (std::size_t i = 0; i < N; ++i) p.rotations[i] = a.rotations[i].slerp(w, b.rotations[i]).normalized();
    p.scale = (1 - w) * a.scale + w * b.scale;
    return p;
  }
  template <class Other>
  [[nodiscard]] TreePose<N, Other> cast() const {
    TreePose<N, Other> p;
    p.translation = translation.template cast<Other>();
    for (std::size_t i = 0; i < N; ++i) p.rotations[i] = rotations[i].template cast<Other>();
    p.scale = Other(scale);
    return p;
  }
};

}  // namespace hamon::kinematics
