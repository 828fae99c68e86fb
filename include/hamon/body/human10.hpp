#pragma once
/// \file
/// Human10: the built-in procedural 10-part human template (seed 5.3.1.1,
/// Figure 7), generated in code - no data files. Each rigid part is a smooth
/// union of round cones and ellipsoids; the skin is one closed surface-net
/// mesh of the union of all parts (about 15,000 vertices at the default 1.2 cm
/// cell), with linear-blend weights from the distances to the parts (at most
/// 4 parts per vertex, blending only across a joint: a part with its parent
/// and children). Per-part closed meshes (part frame) feed the SDF builder.
///
/// Rest shape: a 1.77 m adult at g = 1, soles on z = 0, facing +y, arms
/// hanging 12 degrees from the body, legs 2 degrees apart. Skeleton joints:
/// hand = palm centre (7 cm beyond the wrist), foot = ankle, head = skull
/// centre, neck = head-part origin, torso = mid-spine at 1.20 m.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "hamon/body/body_template.hpp"
#include "hamon/body/detail/surface_nets.hpp"
#include "hamon/body/human10_layout.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/pose.hpp"

namespace hamon::body {

struct Human10Options {
  /// Surface-net cell size of the generated meshes (metres): 0.012 gives
  /// about 15,000 skin vertices (the seed's template has 13,000); must lie in [0.004, 0.04].
  float cell_size = 0.012f;
  void validate() const {
    if (!(cell_size >= 0.004f && cell_size <= 0.04f))
      throw ConfigError("Human10Options::cell_size", "metres in [0.004, 0.04]");
  }
};

class Human10 {
 public:
  using Vec3 = Eigen::Vector3f;

  explicit Human10(Human10Options options = {}) : options_(options) {
    options_.validate();
    build_skeleton();
    build_primitives();
    build_meshes();
  }

  [[nodiscard]] const Human10Options& options() const noexcept { return options_; }
  [[nodiscard]] const Vec3& rest_origin(std::size_t i) const { return origin_.at(i); }
  [[nodiscard]] const Eigen::Quaternionf& rest_rotation(std::size_t i) const { return rotation_.at(i); }
  [[nodiscard]] const Vec3& joint_position(Joint j) const { return joints_[index(j)]; }
  [[nodiscard]] const TriangleMeshf& skin() const noexcept { return skin_; }
  [[nodiscard]] const SkinWeights& skin_weights() const noexcept { return weights_; }
  /// Closed mesh of part i alone, in its part frame.
  [[nodiscard]] const TriangleMeshf& part_mesh(std::size_t i) const { return part_mesh_.at(i); }
  [[nodiscard]] std::array<LegSphere, kSpheresPerLegPart> leg_spheres(std::size_t slot) const {
    return leg_spheres_.at(slot);
  }
  /// Approximate signed distance (metres, template frame) to part i's surface.
  [[nodiscard]] float part_distance(std::size_t i, const Vec3& p) const {
    // the torso's ellipsoids blend widely (a smooth trunk), limbs and head tightly
    const float k = i == 0 ? 0.07f : 0.02f;
    float d = 1e9f;
    for (const auto& q : prims_[i]) d = smin(d, q.distance(p), k);
    return d;
  }
  /// Approximate signed distance (metres, template frame) to the skin.
  [[nodiscard]] float skin_distance(const Vec3& p) const {
    float d = 1e9f;
    for (std::size_t i = 0; i < 10; ++i) d = smin(d, part_distance(i, p), 0.012f);
    return d;
  }

 private:
  struct Prim {
    bool ellipsoid = false;
    Vec3 a, b;       // round cone ends, or ellipsoid centre (a) and radii (b)
    float ra = 0, rb = 0;
    [[nodiscard]] float distance(const Vec3& p) const {
      if (ellipsoid) {
        const Vec3 q = p - a;
        const float k0 = (q.array() / b.array()).matrix().norm();
        const float k1 = (q.array() / (b.array() * b.array())).matrix().norm();
        return k1 > 1e-9f ? k0 * (k0 - 1) / k1 : -b.minCoeff();
      }
      const Vec3 ab = b - a;
      const float t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0f, 1.0f);
      return (p - (a + t * ab)).norm() - (ra + t * (rb - ra));
    }
    [[nodiscard]] Eigen::AlignedBox3f box() const {
      Eigen::AlignedBox3f bx;
      if (ellipsoid) {
        bx.extend(a - b);
        bx.extend(a + b);
      } else {
        bx.extend(a - Vec3::Constant(ra));
        bx.extend(a + Vec3::Constant(ra));
        bx.extend(b - Vec3::Constant(rb));
        bx.extend(b + Vec3::Constant(rb));
      }
      return bx;
    }
  };
  static Prim cone(Vec3 a, Vec3 b, float ra, float rb) { return {false, a, b, ra, rb}; }
  static Prim ell(Vec3 c, Vec3 r) { return {true, c, r, 0, 0}; }
  static float smin(float a, float b, float k) {
    const float h = std::max(k - std::abs(a - b), 0.0f) / k;
    return std::min(a, b) - h * h * k * 0.25f;
  }

  // proportions of a 1.77 m adult (metres)
  static constexpr float kArmAbduction = 12.0f, kLegAbduction = 2.0f;  // degrees
  static constexpr float kUpperArm = 0.29f, kForearm = 0.25f, kHand = 0.17f, kThigh = 0.42f;
  static constexpr float kHipZ = 0.92f, kAnkleZ = 0.085f, kShoulderZ = 1.415f;

  void build_skeleton() {
    const float deg = float(std::numbers::pi) / 180;
    origin_[0] = {0, 0, kHipZ};
    origin_[1] = {0, 0, 1.50f};
    rotation_.fill(Eigen::Quaternionf::Identity());
    for (int side = 0; side < 2; ++side) {  // 0 left (-x), 1 right (+x)
      const float sx = side == 0 ? -1.0f : 1.0f;
      const Vec3 arm(sx * std::sin(kArmAbduction * deg), 0, -std::cos(kArmAbduction * deg));
      const Vec3 leg(sx * std::sin(kLegAbduction * deg), 0, -std::cos(kLegAbduction * deg));
      const std::size_t ua = side == 0 ? 2 : 4, th = side == 0 ? 6 : 8;
      origin_[ua] = {sx * 0.185f, 0, kShoulderZ};
      origin_[ua + 1] = origin_[ua] + kUpperArm * arm;
      origin_[th] = {sx * 0.09f, 0, kHipZ};
      origin_[th + 1] = origin_[th] + kThigh * leg;
      const Eigen::Quaternionf ra = rotation_between(Vec3(-Vec3::UnitZ()), arm);
      const Eigen::Quaternionf rl = rotation_between(Vec3(-Vec3::UnitZ()), leg);
      rotation_[ua] = rotation_[ua + 1] = ra;
      rotation_[th] = rotation_[th + 1] = rl;
      arm_dir_[std::size_t(side)] = arm;
      leg_dir_[std::size_t(side)] = leg;
      // the shin ends at the ankle height
      shin_len_ = (origin_[th + 1].z() - kAnkleZ) / std::cos(kLegAbduction * deg);
      const Vec3 wrist = origin_[ua + 1] + kForearm * arm;
      const Vec3 ankle = origin_[th + 1] + shin_len_ * leg;
      const Joint sh = side == 0 ? Joint::left_shoulder : Joint::right_shoulder;
      joints_[index(sh)] = origin_[ua];
      joints_[index(sh) + 1] = origin_[ua + 1];
      joints_[index(sh) + 2] = wrist + 0.07f * arm;
      const Joint hip = side == 0 ? Joint::left_hip : Joint::right_hip;
      joints_[index(hip)] = origin_[th];
      joints_[index(hip) + 1] = origin_[th + 1];
      joints_[index(hip) + 2] = ankle;
    }
    joints_[index(Joint::head)] = {0, 0.015f, 1.655f};
    joints_[index(Joint::neck)] = origin_[1];
    joints_[index(Joint::torso)] = {0, 0, 1.20f};
  }

  void build_primitives() {
    auto& torso = prims_[0];
    torso.push_back(ell({0, -0.005f, 0.95f}, {0.165f, 0.112f, 0.12f}));
    torso.push_back(ell({0, 0.0f, 1.13f}, {0.145f, 0.10f, 0.15f}));
    torso.push_back(ell({0, 0.0f, 1.31f}, {0.17f, 0.11f, 0.15f}));
    torso.push_back(cone({-0.165f, 0, 1.41f}, {0.165f, 0, 1.41f}, 0.055f, 0.055f));
    torso.push_back(cone({0, 0, 1.40f}, {0, 0, 1.52f}, 0.056f, 0.052f));
    prims_[1].push_back(cone({0, 0, 1.50f}, {0, 0.01f, 1.60f}, 0.052f, 0.05f));
    prims_[1].push_back(ell({0, 0.015f, 1.655f}, {0.077f, 0.097f, 0.112f}));
    prims_[1].push_back(ell({0, 0.085f, 1.64f}, {0.013f, 0.025f, 0.025f}));  // nose, breaks the front/back symmetry
    for (int side = 0; side < 2; ++side) {
      const std::size_t ua = side == 0 ? 2 : 4, th = side == 0 ? 6 : 8;
      const Vec3 arm = arm_dir_[std::size_t(side)], leg = leg_dir_[std::size_t(side)];
      const Vec3 elbow = origin_[ua + 1], wrist = elbow + kForearm * arm;
      prims_[ua].push_back(cone(origin_[ua], elbow, 0.048f, 0.038f));
      prims_[ua + 1].push_back(cone(elbow, wrist, 0.037f, 0.027f));
      prims_[ua + 1].push_back(cone(wrist + 0.02f * arm, wrist + (kHand - 0.03f) * arm, 0.03f, 0.022f));
      const Vec3 knee = origin_[th + 1], ankle = knee + shin_len_ * leg;
      prims_[th].push_back(cone(origin_[th] + Vec3(0, 0, 0.02f), knee, 0.085f, 0.052f));
      prims_[th + 1].push_back(cone(knee, ankle, 0.05f, 0.033f));
      prims_[th + 1].push_back(cone(ankle + Vec3(0, -0.03f, -0.045f), ankle + Vec3(0, 0.15f, -0.057f), 0.04f, 0.028f));
      // leg-crossing spheres (seed 5.3.1.3): 7 per leg part along the bone,
      // 75 % of the local radius so they stay inside the geometry
      for (int pi = 0; pi < 2; ++pi) {
        const std::size_t part = th + std::size_t(pi);
        const float len = pi == 0 ? kThigh : shin_len_;
        const float r0 = pi == 0 ? 0.075f : 0.05f, r1 = pi == 0 ? 0.052f : 0.033f;
        auto& spheres = leg_spheres_[std::size_t(2 * side + pi)];
        (void)part;
        for (std::size_t s = 0; s < kSpheresPerLegPart; ++s) {
          const float f = (float(s) + 0.5f) / float(kSpheresPerLegPart);
          spheres[s].centre = Vec3(0, 0, -f * len);
          spheres[s].radius = 0.75f * (r0 + f * (r1 - r0));
        }
      }
    }
  }

  void build_meshes() {
    const float h = options_.cell_size;
    Eigen::AlignedBox3f all;
    for (std::size_t i = 0; i < 10; ++i) {
      Eigen::AlignedBox3f box;
      for (const auto& q : prims_[i]) box.extend(q.box());
      all.extend(box);
      TriangleMeshf m = detail::surface_nets([&](const Vec3& p) { return part_distance(i, p); }, box.min(), box.max(), h);
      const Eigen::Matrix3f Rt = rotation_[i].conjugate().toRotationMatrix();
      m.vertices = (Rt * (m.vertices.colwise() - origin_[i])).eval();
      part_mesh_[i] = std::move(m);
    }
    skin_ = detail::surface_nets([&](const Vec3& p) { return skin_distance(p); }, all.min(), all.max(), h);
    const Eigen::Index n = skin_.vertex_count();
    weights_.parts.setZero(4, n);
    weights_.weights.setZero(4, n);
    constexpr float sigma = 0.012f;  // metres over which a joint blends
    for (Eigen::Index v = 0; v < n; ++v) {
      const Vec3 p = skin_.vertices.col(v);
      std::array<float, 10> d;
      for (std::size_t i = 0; i < 10; ++i) d[i] = part_distance(i, p);
      const auto dom = std::size_t(std::min_element(d.begin(), d.end()) - d.begin());
      std::array<std::pair<float, std::size_t>, 10> cand;
      std::size_t nc = 0;
      for (std::size_t i = 0; i < 10; ++i) {
        const bool adjacent = i == dom || Human10Layout::parents[dom] == int(i) || Human10Layout::parents[i] == int(dom);
        if (adjacent && d[i] - d[dom] < 5 * sigma) cand[nc++] = {d[i] - d[dom], i};
      }
      std::sort(cand.begin(), cand.begin() + long(nc));
      float sum = 0;
      for (std::size_t k = 0; k < std::min<std::size_t>(nc, 4); ++k) {
        const float w = std::exp(-cand[k].first / sigma);
        weights_.parts(Eigen::Index(k), v) = std::uint8_t(cand[k].second);
        weights_.weights(Eigen::Index(k), v) = w;
        sum += w;
      }
      weights_.weights.col(v) /= sum;
    }
  }

  Human10Options options_;
  std::array<Vec3, 10> origin_;
  std::array<Eigen::Quaternionf, 10> rotation_;
  std::array<Vec3, kJointCount> joints_;
  std::array<Vec3, 2> arm_dir_, leg_dir_;
  float shin_len_ = 0.42f;
  std::array<std::vector<Prim>, 10> prims_;
  std::array<std::array<LegSphere, kSpheresPerLegPart>, 4> leg_spheres_;
  std::array<TriangleMeshf, 10> part_mesh_;
  TriangleMeshf skin_;
  SkinWeights weights_;
};

template <>
struct body_traits<Human10> : member_body_traits<Human10, Human10Layout> {
  static kinematics::JointLimits<10, double> joint_limits(const Human10&) { return human_limits(); }
};

static_assert(BodyTemplate<Human10>);

}  // namespace hamon::body
