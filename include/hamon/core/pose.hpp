#pragma once
/// \file
/// Rigid transforms as a unit quaternion and a translation.
/// Naming: `a_T_b` maps points from frame b to frame a.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace hamon {

template <class Scalar = double>
struct RigidTransform {
  using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
  using Quat = Eigen::Quaternion<Scalar>;
  Quat rotation = Quat::Identity();
  Vec3 translation = Vec3::Zero();

  RigidTransform() = default;
  RigidTransform(const Quat& q, const Vec3& t) : rotation(q.normalized()), translation(t) {}
  static RigidTransform identity() { return {}; }
  static RigidTransform from_matrix(const Eigen::Matrix<Scalar, 4, 4>& m) {
    return {Quat(Eigen::Matrix<Scalar, 3, 3>(m.template topLeftCorner<3, 3>())), m.template topRightCorner<3, 1>()};
  }

  [[nodiscard]] Vec3 operator*(const Vec3& p) const { return rotation * p + translation; }
  [[nodiscard]] RigidTransform operator*(const RigidTransform& o) const {
    return {rotation * o.rotation, rotation * o.translation + translation};
  }
  [[nodiscard]] RigidTransform inverse() const {
    const Quat qi = rotation.conjugate();
    return {qi, -(qi * translation)};
  }
  [[nodiscard]] Eigen::Matrix<Scalar, 4, 4> matrix() const {
    Eigen::Matrix<Scalar, 4, 4> m = Eigen::Matrix<Scalar, 4, 4>::Identity();
    m.template topLeftCorner<3, 3>() = rotation.toRotationMatrix();
    m.template topRightCorner<3, 1>() = translation;
    return m;
  }
  /// Applies the transform to every column of a 3xN matrix.
  template <class Derived>
  [[nodiscard]] Eigen::Matrix<Scalar, 3, Eigen::Dynamic> apply(const Eigen::MatrixBase<Derived>& pts) const {
    return (rotation.toRotationMatrix() * pts.template cast<Scalar>()).colwise() + translation;
  }
  template <class Other>
  [[nodiscard]] RigidTransform<Other> cast() const {
    return {rotation.template cast<Other>(), translation.template cast<Other>()};
  }
};

/// The shortest-arc rotation taking direction `from` to direction `to`
/// (neither needs unit length). It equals Eigen's Quaternion::FromTwoVectors
/// except for opposite directions, where it turns half a turn about the axis
/// perpendicular to `from` that is nearest to a coordinate axis (Eigen takes
/// one from an SVD). A zero vector gives the identity. FromTwoVectors
/// instantiates a 2x3 JacobiSVD with QR preconditioning, seconds of compile
/// time in every translation unit that includes the caller.
template <class D1, class D2>
[[nodiscard]] Eigen::Quaternion<typename D1::Scalar> rotation_between(const Eigen::MatrixBase<D1>& from,
                                                                      const Eigen::MatrixBase<D2>& to) {
  using S = typename D1::Scalar;
  using V = Eigen::Matrix<S, 3, 1>;
  static_assert(D1::SizeAtCompileTime == 3 && D2::SizeAtCompileTime == 3, "rotation_between takes 3-vectors");
  const V f = from, t = to.template cast<S>();
  if (f.squaredNorm() == S(0) || t.squaredNorm() == S(0)) return Eigen::Quaternion<S>::Identity();
  const V a = f.normalized(), b = t.normalized();
  const S c = a.dot(b);
  if (c < S(-1) + Eigen::NumTraits<S>::dummy_precision()) {
    Eigen::Index k = 0;
    a.cwiseAbs().minCoeff(&k);
    const V axis = a.cross(V::Unit(k)).normalized();
    return {S(0), axis.x(), axis.y(), axis.z()};
  }
  const V axis = a.cross(b);
  const S s = std::sqrt((S(1) + c) * S(2));
  return {s / S(2), axis.x() / s, axis.y() / s, axis.z() / s};
}

using Transformf = RigidTransform<float>;
using Transformd = RigidTransform<double>;

}  // namespace hamon
