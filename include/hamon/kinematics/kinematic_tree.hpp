#pragma once
/// \file
/// A quaternion kinematic tree over a compile-time parent table (seed
/// 5.3.1.1): T_i,0(theta) = T_parent(i),0(theta) T_i(theta), forward kinematics
/// for every part and analytic Jacobians of points fixed on a part with
/// respect to the tangent parameters of TreePose.
///
/// Frames: at the zero pose (identity quaternions) every part frame is parallel
/// to the root frame; part i's origin (its proximal joint) sits at
/// `offsets[i]` in its parent's frame. Part-frame coordinates are template
/// units (metres at g = 1); a point p fixed on part i is at
/// `origin_i + g R_i p` in the world.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <concepts>
#include <cstddef>
#include <type_traits>

#include "hamon/core/pose.hpp"
#include "hamon/kinematics/tree_pose.hpp"

namespace hamon::kinematics {

/// True when every parent index precedes its child (parents[0] == -1, and
/// 0 <= parents[i] < i for i > 0): a topological order, so one forward sweep
/// computes all transforms.
template <std::size_t N>
[[nodiscard]] constexpr bool valid_parents(const std::array<int, N>& parents) noexcept {
  if (N == 0 || parents[0] != -1) return false;
  for (std::size_t i = 1; i < N; ++i)
    if (parents[i] < 0 || parents[i] >= int(i)) return false;
  return true;
}

namespace detail {
template <class T>
concept has_part_count = requires { T::part_count; } && std::convertible_to<decltype(T::part_count), std::size_t>;
template <class T>
concept has_parents = has_part_count<T> && requires { T::parents; } &&
                      std::same_as<std::remove_cvref_t<decltype(T::parents)>, std::array<int, std::size_t(T::part_count)>>;
template <class T>
constexpr bool topological() {
  if constexpr (has_parents<T>) return valid_parents(T::parents);
  else return false;
}
}  // namespace detail

/// A type giving a tree's topology: `static constexpr std::size_t part_count`
/// and `static constexpr std::array<int, part_count> parents` with parents[0] == -1
/// and parents[i] < i. `body_traits<B>` of every BodyTemplate satisfies it.
template <class T>
concept TreeTopology = detail::has_parents<T> && detail::topological<T>();

/// Transforms of all parts at one pose (the output of forward kinematics).
template <std::size_t N, class Scalar>
struct ForwardKinematics {
  using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
  using Mat3 = Eigen::Matrix<Scalar, 3, 3>;
  std::array<Eigen::Quaternion<Scalar>, N> rotation;  ///< world_R_part as quaternions
  std::array<Mat3, N> matrix;                         ///< world_R_part as matrices
  std::array<Vec3, N> origin;                         ///< world position of each part's origin (metres)
  Vec3 root_translation = Vec3::Zero();
  Scalar scale = 1;  ///< global scale g

  /// World position of point p (template units, part frame) fixed on part i.
  [[nodiscard]] Vec3 point(std::size_t i, const Vec3& p) const { return origin[i] + scale * (matrix[i] * p); }
  /// Part-frame coordinates (template units) of world point x.
  [[nodiscard]] Vec3 to_part(std::size_t i, const Vec3& x) const {
    return matrix[i].transpose() * (x - origin[i]) / scale;
  }
  /// Rigid world_T_part for part-frame points already multiplied by g.
  [[nodiscard]] RigidTransform<Scalar> world_T_part(std::size_t i) const { return {rotation[i], origin[i]}; }
};

/// The tree: topology from `Topology` (compile time), joint offsets (run time).
template <class Topology, class Scalar = double>
class KinematicTree {
  static_assert(detail::has_part_count<Topology>,
                "hamon: the topology (body_traits<B>) must define `static constexpr std::size_t part_count`");
  static_assert(detail::has_parents<Topology>,
                "hamon: the topology (body_traits<B>) must define `static constexpr std::array<int, part_count> parents`");
  static_assert(detail::topological<Topology>(),
                "hamon: parents must be topological: parents[0] == -1 and 0 <= parents[i] < i for every other part");

 public:
  static constexpr std::size_t part_count = std::size_t(Topology::part_count);
  static constexpr std::array<int, part_count> parents = Topology::parents;
  using Pose = TreePose<part_count, Scalar>;
  using FK = ForwardKinematics<part_count, Scalar>;
  using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
  using Mat3 = Eigen::Matrix<Scalar, 3, 3>;
  static constexpr int tangent_dim = Pose::tangent_dim;
  using Jacobian = Eigen::Matrix<Scalar, 3, tangent_dim>;

  /// ancestor[k][j]: part j is k or one of k's ancestors (so q_j moves points on k).
  static constexpr std::array<std::array<bool, part_count>, part_count> ancestor = [] {
    std::array<std::array<bool, part_count>, part_count> a{};
    for (std::size_t k = 0; k < part_count; ++k)
      for (int j = int(k); j >= 0; j = parents[std::size_t(j)]) a[k][std::size_t(j)] = true;
    return a;
  }();

  KinematicTree() { offsets_.fill(Vec3::Zero()); }
  /// offsets[i]: origin of part i in its parent's frame at the zero pose
  /// (template units, metres at g = 1); offsets[0] is ignored (the root's origin is the pose translation).
  explicit KinematicTree(const std::array<Vec3, part_count>& offsets) : offsets_(offsets) {
    offsets_[0].setZero();
    for (const auto& o : offsets_) HAMON_ASSERT(o.allFinite(), "non-finite joint offset");
  }
  [[nodiscard]] const std::array<Vec3, part_count>& offsets() const noexcept { return offsets_; }

  /// Forward kinematics into `out` (no allocation).
  void forward(const Pose& pose, FK& out) const {
    out.scale = pose.scale;
    out.root_translation = pose.translation;
    out.rotation[0] = pose.rotations[0].normalized();
    out.matrix[0] = out.rotation[0].toRotationMatrix();
    out.origin[0] = pose.translation;
    for (std::size_t i = 1; i < part_count; ++i) {
      const auto p = std::size_t(parents[i]);
      out.rotation[i] = out.rotation[p] * pose.rotations[i];
      out.matrix[i] = out.rotation[i].toRotationMatrix();
      out.origin[i] = out.origin[p] + pose.scale * (out.matrix[p] * offsets_[i]);
    }
  }
  [[nodiscard]] FK forward(const Pose& pose) const {
    FK fk;
    forward(pose, fk);
    return fk;
  }

  /// d x / d delta (3 x tangent_dim) for the world point x of point p (template
  /// units) fixed on part k, at delta = 0 of `pose.retract(delta)`; `fk` must be
  /// forward(pose). Columns of parts that are not ancestors of k are zero.
  [[nodiscard]] Jacobian point_jacobian(const FK& fk, std::size_t k, const Vec3& p) const {
    Jacobian J = Jacobian::Zero();
    point_jacobian(fk, k, p, J);
    return J;
  }
  /// As above, writing into J (only the translation, ancestor and scale columns are touched).
  template <class Derived>
  void point_jacobian(const FK& fk, std::size_t k, const Vec3& p, Eigen::MatrixBase<Derived>& J) const {
    HAMON_ASSERT(k < part_count, "part " << k << " of " << part_count);
    const Vec3 x = fk.point(k, p);
    J.template block<3, 3>(0, 0).setIdentity();
    for (int j = int(k); j >= 0; j = parents[std::size_t(j)]) {
      // q_j <- q_j exp(w) turns everything below j about origin_j by R_j w:
      // dx = (R_j w) x (x - o_j) = -[x - o_j]x R_j w
      const Vec3 r = x - fk.origin[std::size_t(j)];
      J.template block<3, 3>(0, Pose::rotation_index(std::size_t(j))) = -skew(r) * fk.matrix[std::size_t(j)];
    }
    J.col(Pose::scale_index) = (x - fk.root_translation) / fk.scale;
  }
  /// grad += J^T v for the point's Jacobian J, without forming J (the
  /// pattern of a tracker's gradient: v = dE/dx for one point).
  template <class Derived>
  void accumulate_gradient(const FK& fk, std::size_t k, const Vec3& p, const Vec3& v,
                           Eigen::MatrixBase<Derived>& grad) const {
    const Vec3 x = fk.point(k, p);
    grad.template segment<3>(0) += v;
    for (int j = int(k); j >= 0; j = parents[std::size_t(j)]) {
      const Vec3 r = x - fk.origin[std::size_t(j)];
      // (-[r]x R)^T v = R^T (r x v)
      grad.template segment<3>(Pose::rotation_index(std::size_t(j))) +=
          fk.matrix[std::size_t(j)].transpose() * r.cross(v);
    }
    grad(Pose::scale_index) += v.dot(x - fk.root_translation) / fk.scale;
  }

  [[nodiscard]] static Mat3 skew(const Vec3& v) {
    Mat3 m;
    m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return m;
  }

 private:
  std::array<Vec3, part_count> offsets_;
};

}  // namespace hamon::kinematics
