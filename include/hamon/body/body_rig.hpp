#pragma once
/// \file
/// A posable body built once from any BodyTemplate (seed 5.3.1.1): the
/// kinematic tree with canonical joint offsets, the skin bound for linear-blend
/// skinning, the width factor s of seed Figure 8 applied to skin, part meshes
/// and leg spheres, and `pose_body()` giving a world-frame PosedBody.
///
/// The global scale g is part of the pose (TreePose::scale); the width s is a
/// rig option because it changes the geometry the SDFs are built from.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <string>

#include "hamon/body/body_template.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/pose.hpp"
#include "hamon/core/posed_body.hpp"
#include "hamon/kinematics/joint_limits.hpp"
#include "hamon/kinematics/kinematic_tree.hpp"

namespace hamon::body {

/// Options of a rig, validated by the BodyRig constructor.
struct RigOptions {
  /// Width factor s (seed Figure 8): every skin vertex moves away from the
  /// bone axis of its parts by the factor (1 + s), perpendicular to the bone.
  /// s = 0 keeps the template; s = 0.5 is 50 % wider. Must be > -0.9.
  float width = 0;
  void validate() const {
    if (!(width > -0.9f && width < 5.0f)) throw ConfigError("RigOptions::width", "a value in (-0.9, 5)");
  }
};

template <class B>
class BodyRig {
  static_assert(check_body_template<B>(), "hamon: see the messages above");

 public:
  using Traits = body_traits<B>;
  static constexpr std::size_t part_count = std::size_t(Traits::part_count);
  static constexpr std::array<int, part_count> parents = Traits::parents;
  template <class Scalar = double>
  using Tree = kinematics::KinematicTree<Traits, Scalar>;
  template <class Scalar = double>
  using Pose = kinematics::TreePose<part_count, Scalar>;
  using Vec3f = Eigen::Vector3f;

  /// A joint anchored on a part: its position in the part frame (template units).
  struct Anchor {
    std::size_t part = 0;
    Vec3f local = Vec3f::Zero();
  };

  explicit BodyRig(const B& body, RigOptions options = {}) : options_(options) {
    options_.validate();
    for (std::size_t i = 0; i < part_count; ++i) {
      rest_origin_[i] = Traits::rest_origin(body, i);
      rest_rotation_[i] = Eigen::Quaternionf(Traits::rest_rotation(body, i)).normalized();
      HAMON_ASSERT(rest_origin_[i].allFinite(), "rest origin of part " << i << " is not finite");
    }
    for (std::size_t i = 0; i < part_count; ++i) {
      if (i == 0) {
        offsets_[0].setZero();
        continue;
      }
      const auto p = std::size_t(parents[i]);
      offsets_[i] = (rest_rotation_[p].conjugate() * (rest_origin_[i] - rest_origin_[p])).template cast<double>();
    }
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const auto part = std::size_t(Traits::joint_parts[j]);
      anchors_[j] = {part, to_part(part, Traits::joint_position(body, Joint(j)))};
    }
    // bone axes (part frame) for the width factor: towards the first child, or
    // towards the farthest joint the part carries (hand, foot, head)
    for (std::size_t i = 0; i < part_count; ++i) {
      Vec3f tip = Vec3f::Zero();
      bool found = false;
      for (std::size_t c = i + 1; c < part_count && !found; ++c)
        if (std::size_t(parents[c]) == i) tip = to_part(i, rest_origin_[c]), found = true;
      for (std::size_t j = 0; j < kJointCount && !found; ++j)
        if (anchors_[j].part == i && anchors_[j].local.norm() > tip.norm()) tip = anchors_[j].local;
      bone_axis_[i] = tip.norm() > 1e-6f ? Vec3f(tip.normalized()) : Vec3f::UnitZ();
    }
    const TriangleMeshf& skin = Traits::skin(body);
    const SkinWeights& w = Traits::skin_weights(body);
    skin.check();
    if (w.vertex_count() != skin.vertex_count())
      throw InputError("body template: " + std::to_string(w.vertex_count()) + " skin weights for " +
                       std::to_string(skin.vertex_count()) + " vertices");
    triangles_ = skin.triangles;
    weights_ = w;
    rest_skin_ = skin.vertices;
    vertex_part_.resize(std::size_t(skin.vertex_count()));
    for (Eigen::Index v = 0; v < skin.vertex_count(); ++v) {
      float sum = 0;
      for (int k = 0; k < 4; ++k) {
        HAMON_ASSERT(weights_.parts(k, v) < part_count && weights_.weights(k, v) >= 0,
                     "skin weight " << k << " of vertex " << v << " is invalid");
        sum += weights_.weights(k, v);
      }
      HAMON_ASSERT(sum > 1e-6f, "vertex " << v << " has no skin weight");
      weights_.weights.col(v) /= sum;
      vertex_part_[std::size_t(v)] = weights_.dominant(v);
      if (options_.width != 0) {
        Vec3f shift = Vec3f::Zero();
        for (int k = 0; k < 4; ++k) {
          const auto part = weights_.parts(k, v);
          shift += weights_.weights(k, v) * (rest_rotation_[part] * radial(part, to_part(part, skin.vertices.col(v))));
        }
        rest_skin_.col(v) += options_.width * shift;
      }
    }
    build_groups();
    for (std::size_t s = 0; s < 4; ++s) {
      leg_spheres_[s] = Traits::leg_spheres(body, s);
      for (auto& sp : leg_spheres_[s]) sp.radius *= 1 + options_.width;
    }
    for (std::size_t i = 0; i < part_count; ++i) part_meshes_[i] = widen(i, Traits::part_mesh(body, i));
    if constexpr (requires { Traits::joint_limits(body); }) limits_ = Traits::joint_limits(body);
  }

  [[nodiscard]] const RigOptions& options() const noexcept { return options_; }
  /// The pose that reproduces the template's rest mesh (g = 1): each part's
  /// rest rotation relative to its parent's, the root at its rest origin.
  template <class Scalar = double>
  [[nodiscard]] Pose<Scalar> rest_pose() const {
    Pose<Scalar> p;
    p.translation = rest_origin_[0].template cast<Scalar>();
    p.rotations[0] = rest_rotation_[0].template cast<Scalar>();
    for (std::size_t i = 1; i < part_count; ++i)
      p.rotations[i] = (rest_rotation_[std::size_t(parents[i])].conjugate() * rest_rotation_[i]).template cast<Scalar>();
    return p;
  }
  /// The kinematic tree (canonical offsets, template units).
  template <class Scalar = double>
  [[nodiscard]] Tree<Scalar> tree() const {
    std::array<Eigen::Matrix<Scalar, 3, 1>, part_count> off;
    for (std::size_t i = 0; i < part_count; ++i) off[i] = offsets_[i].template cast<Scalar>();
    return Tree<Scalar>(off);
  }
  [[nodiscard]] const kinematics::JointLimits<part_count, double>& limits() const noexcept { return limits_; }
  [[nodiscard]] const Anchor& anchor(Joint j) const noexcept { return anchors_[index(j)]; }
  /// Rest skin (template frame, width applied), triangles and weights.
  [[nodiscard]] const Eigen::Matrix3Xf& rest_vertices() const noexcept { return rest_skin_; }
  [[nodiscard]] const Eigen::Matrix<std::int32_t, 3, Eigen::Dynamic>& triangles() const noexcept { return triangles_; }
  [[nodiscard]] const SkinWeights& weights() const noexcept { return weights_; }
  [[nodiscard]] const std::vector<std::uint8_t>& vertex_part() const noexcept { return vertex_part_; }
  /// Rigid geometry of part i in its part frame (template units, width applied), for SDF building.
  [[nodiscard]] const TriangleMeshf& part_mesh(std::size_t i) const { return part_meshes_.at(i); }
  /// The 7 spheres of leg slot s (0 L thigh, 1 L shin, 2 R thigh, 3 R shin) on part `leg_part(s)`.
  [[nodiscard]] const std::array<LegSphere, kSpheresPerLegPart>& leg_spheres(std::size_t s) const {
    return leg_spheres_.at(s);
  }
  [[nodiscard]] static constexpr std::size_t leg_part(std::size_t s) { return std::size_t(Traits::leg_parts[s]); }
  [[nodiscard]] const Eigen::Vector3f& rest_origin(std::size_t i) const { return rest_origin_.at(i); }
  [[nodiscard]] const Eigen::Quaternionf& rest_rotation(std::size_t i) const { return rest_rotation_.at(i); }

  /// The 15 joints (world frame, confidence 1) from forward kinematics.
  template <class Scalar>
  [[nodiscard]] Skeleton joints(const kinematics::ForwardKinematics<part_count, Scalar>& fk) const {
    Skeleton s;
    for (std::size_t j = 0; j < kJointCount; ++j) {
      s.positions[j] = fk.point(anchors_[j].part, anchors_[j].local.template cast<Scalar>()).template cast<float>();
      s.confidence[j] = 1;
    }
    return s;
  }

  /// Linear-blend skinning into `out` (reuses its storage): each vertex is
  /// sum_k w_k (origin_k + g R_k R_rest_k^T (x - o_rest_k)).
  template <class Scalar>
  void pose_into(const Pose<Scalar>& pose, PosedBody& out) const {
    const Pose<float> pf = pose.template cast<float>();
    kinematics::ForwardKinematics<part_count, float> fk;
    tree<float>().forward(pf, fk);
    // per part: x -> g R_k R_rest_k^T (x - o_rest_k) + origin_k, as a 4x4 (SIMD-friendly)
    std::array<Eigen::Matrix4f, part_count> M;
    for (std::size_t i = 0; i < part_count; ++i) {
      const Eigen::Matrix3f A = fk.scale * fk.matrix[i] * rest_rotation_[i].conjugate().toRotationMatrix();
      M[i].setIdentity();
      M[i].template topLeftCorner<3, 3>() = A;
      M[i].template topRightCorner<3, 1>() = fk.origin[i] - A * rest_origin_[i];
    }
    const Eigen::Index n = rest_skin_.cols();
    out.mesh.vertices.resize(3, n);
    // vertices grouped by influence count: fixed-length inner loops over 4x4
    // products (an Eigen 3x4 blend does not vectorise and was 3x slower)
    for (const auto& g : groups_) {
      switch (g.count) {
        case 1: skin_group<1>(g, M, out.mesh.vertices.data()); break;
        case 2: skin_group<2>(g, M, out.mesh.vertices.data()); break;
        case 3: skin_group<3>(g, M, out.mesh.vertices.data()); break;
        default: skin_group<4>(g, M, out.mesh.vertices.data()); break;
      }
    }
    if (out.mesh.triangles.cols() != triangles_.cols()) out.mesh.triangles = triangles_;
    if (out.vertex_part.size() != vertex_part_.size()) out.vertex_part = vertex_part_;
    out.joints = joints(fk);
  }

 private:
  [[nodiscard]] Vec3f to_part(std::size_t i, const Vec3f& x) const {
    return rest_rotation_[i].conjugate() * (x - rest_origin_[i]);
  }
  /// Component of a part-frame point perpendicular to the part's bone axis.
  [[nodiscard]] Vec3f radial(std::size_t i, const Vec3f& p) const {
    return p - bone_axis_[i] * bone_axis_[i].dot(p);
  }
  /// Skinning groups: weights below kMinWeight are dropped (renormalised),
  /// then vertices are grouped by how many parts still move them.
  static constexpr float kMinWeight = 0.02f;
  struct Group {
    int count = 1;
    std::vector<std::int32_t> vertex;
    std::vector<std::uint8_t> part;
    std::vector<float> weight;
  };
  void build_groups() {
    groups_.assign(4, Group{});
    for (int c = 0; c < 4; ++c) groups_[std::size_t(c)].count = c + 1;
    for (Eigen::Index v = 0; v < weights_.vertex_count(); ++v) {
      std::array<std::pair<float, std::uint8_t>, 4> kept;
      int c = 0;
      float sum = 0;
      for (int k = 0; k < 4; ++k)
        if (weights_.weights(k, v) >= kMinWeight) kept[std::size_t(c++)] = {weights_.weights(k, v), weights_.parts(k, v)}, sum += weights_.weights(k, v);
      if (c == 0) kept[std::size_t(c++)] = {1.0f, weights_.dominant(v)}, sum = 1;
      Group& g = groups_[std::size_t(c - 1)];
      g.vertex.push_back(std::int32_t(v));
      for (int k = 0; k < c; ++k) {
        g.part.push_back(kept[std::size_t(k)].second);
        g.weight.push_back(kept[std::size_t(k)].first / sum);
      }
    }
  }
  template <int C>
  void skin_group(const Group& g, const std::array<Eigen::Matrix4f, part_count>& M, float* dst) const {
    const float* src = rest_skin_.data();
    const std::uint8_t* part = g.part.data();
    const float* w = g.weight.data();
    const std::size_t n = g.vertex.size();
    for (std::size_t e = 0; e < n; ++e) {
      const std::size_t v = std::size_t(g.vertex[e]);
      const Eigen::Vector4f x(src[3 * v], src[3 * v + 1], src[3 * v + 2], 1.0f);
      Eigen::Vector4f o = w[std::size_t(C) * e] * (M[part[std::size_t(C) * e]] * x);
      for (int k = 1; k < C; ++k) {
        const std::size_t q = std::size_t(C) * e + std::size_t(k);
        o += w[q] * (M[part[q]] * x);
      }
      dst[3 * v] = o.x();
      dst[3 * v + 1] = o.y();
      dst[3 * v + 2] = o.z();
    }
  }
  [[nodiscard]] TriangleMeshf widen(std::size_t i, TriangleMeshf m) const {
    if (options_.width != 0)
      for (Eigen::Index v = 0; v < m.vertices.cols(); ++v)
        m.vertices.col(v) += options_.width * radial(i, m.vertices.col(v));
    return m;
  }

  RigOptions options_;
  std::array<Eigen::Vector3d, part_count> offsets_;
  std::array<Vec3f, part_count> rest_origin_;
  std::array<Eigen::Quaternionf, part_count> rest_rotation_;
  std::array<Vec3f, part_count> bone_axis_;
  std::array<Anchor, kJointCount> anchors_;
  Eigen::Matrix3Xf rest_skin_;
  Eigen::Matrix<std::int32_t, 3, Eigen::Dynamic> triangles_;
  SkinWeights weights_;
  std::vector<std::uint8_t> vertex_part_;
  std::vector<Group> groups_;
  std::array<std::array<LegSphere, kSpheresPerLegPart>, 4> leg_spheres_;
  std::array<TriangleMeshf, part_count> part_meshes_;
  kinematics::JointLimits<part_count, double> limits_;
};

/// Poses the body (seed 5.3.1.1): posed skin, dominant part per vertex and the
/// 15 joints, all in the world frame. `world_T_pose` places the pose (root
/// translation and rotation) in the world, e.g. a motion's floor frame in a scene.
template <class B, class Scalar>
[[nodiscard]] PosedBody pose_body(const BodyRig<B>& rig, const kinematics::TreePose<BodyRig<B>::part_count, Scalar>& pose,
                                  const RigidTransform<Scalar>& world_T_pose = RigidTransform<Scalar>::identity()) {
  auto p = pose;
  p.translation = world_T_pose * pose.translation;
  p.rotations[0] = world_T_pose.rotation * pose.rotations[0];
  PosedBody out;
  rig.pose_into(p, out);
  return out;
}

}  // namespace hamon::body
