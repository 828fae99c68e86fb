#pragma once
/// \file
/// Rigid transforms as a unit quaternion and a translation.
/// Naming: `a_T_b` maps points from frame b to frame a.
#include <Eigen/Core>
#include <Eigen/Geometry>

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

using Transformf = RigidTransform<float>;
using Transformd = RigidTransform<double>;

}  // namespace hamon
