#pragma once
/// \file
/// A procedural stick person for tests, benchmarks and demos of the render
/// module: ten closed capsules in the seed's 10-part partition (section
/// 5.3.1.1: torso, head, upper arms, forearms, thighs, shins) with
/// anthropometric proportions from the body height, posed by a few joint
/// angles, with simple walk, turn and wave motions. It is a *fixture*, not a
/// body template: real bodies (module `body`, `Human10`) give the same
/// `PosedBody` and plug into the renderer and `SyntheticSequence` unchanged.
///
/// Part order (0-based, the `vertex_part` values): torso, head, left upper
/// arm, left forearm, right upper arm, right forearm, left thigh, left shin,
/// right thigh, right shin.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <functional>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/posed_body.hpp"
#include "hamon/render/appearance.hpp"
#include "hamon/render/scene.hpp"

namespace hamon::render {

/// Options of the stick figure.
struct StickFigureOptions {
  double height_m = 1.75;  ///< standing height
  double width = 1.0;      ///< girth factor of every capsule (seed's width s, Figure 8)
  int segments = 12;       ///< around each capsule
  int rings = 4;           ///< per hemisphere; a part has 4 * segments * rings triangles

  void validate() const {
    if (!(height_m > 0.3 && height_m < 3.0)) throw ConfigError("StickFigureOptions::height_m", "metres in (0.3, 3)");
    if (!(width > 0.2 && width < 5.0)) throw ConfigError("StickFigureOptions::width", "a factor in (0.2, 5)");
    if (segments < 3 || segments > 512) throw ConfigError("StickFigureOptions::segments", "an integer in [3, 512]");
    if (rings < 1 || rings > 256) throw ConfigError("StickFigureOptions::rings", "an integer in [1, 256]");
  }
};

/// Joint angles of the stick figure (radians); index 0 = left, 1 = right.
struct StickPose {
  Eigen::Vector2d position_xy = Eigen::Vector2d::Zero();  ///< pelvis over the floor, world metres
  double yaw_rad = 0;          ///< facing direction (0 = world +x)
  double torso_pitch_rad = 0;  ///< forward bend of the upper body at the pelvis
  std::array<double, 2> shoulder_flex_rad{0, 0};  ///< arm swing forward
  std::array<double, 2> shoulder_abd_rad{0.12, 0.12};  ///< arm raised sideways
  std::array<double, 2> elbow_flex_rad{0.1, 0.1};
  std::array<double, 2> hip_flex_rad{0, 0};  ///< thigh swing forward
  std::array<double, 2> hip_abd_rad{0.03, 0.03};
  std::array<double, 2> knee_flex_rad{0, 0};
  bool grounded = true;        ///< lift/lower so that the lowest point touches z = 0
  double pelvis_z_m = 0;       ///< pelvis height when not grounded
};

class StickFigure {
 public:
  static constexpr int kParts = 10;
  enum Part { torso, head, left_upper_arm, left_forearm, right_upper_arm, right_forearm,
              left_thigh, left_shin, right_thigh, right_shin };

  explicit StickFigure(StickFigureOptions opt = {}) : opt_(opt) {
    opt_.validate();
    const double H = opt_.height_m, w = opt_.width;
    // Proportions of the standing body as fractions of its height (Drillis & Contini).
    len_ = {0.30 * H, 0.045 * H, 0.186 * H, 0.19 * H, 0.186 * H, 0.19 * H, 0.245 * H, 0.246 * H, 0.245 * H, 0.246 * H};
    const std::array<double, kParts> rx = {0.068, 0.052, 0.029, 0.025, 0.029, 0.025, 0.05, 0.037, 0.05, 0.037};
    const std::array<double, kParts> ry = {0.098, 0.047, 0.029, 0.025, 0.029, 0.025, 0.05, 0.037, 0.05, 0.037};
    for (int p = 0; p < kParts; ++p) {
      const float a = float(rx[p] * H * w), b = float(ry[p] * H * w);
      local_[p] = capsule(float(len_[p]), a, b, p == torso ? 0.55f * std::min(a, b) : std::min(a, b), opt_.segments, opt_.rings);
      radius_z_[p] = p == torso ? 0.55 * std::min(a, b) : std::min(a, b);
    }
  }

  [[nodiscard]] const StickFigureOptions& options() const noexcept { return opt_; }
  [[nodiscard]] Eigen::Index triangle_count() const noexcept {
    Eigen::Index n = 0;
    for (const auto& m : local_) n += m.triangle_count();
    return n;
  }
  /// Clothing role of each part, for PartPalette::from_outfit.
  [[nodiscard]] static std::vector<ClothingRole> roles() {
    return {ClothingRole::top,    ClothingRole::skin,   ClothingRole::top,    ClothingRole::sleeve, ClothingRole::top,
            ClothingRole::sleeve, ClothingRole::bottom, ClothingRole::bottom, ClothingRole::bottom, ClothingRole::bottom};
  }

  /// The posed figure in the world (joints with confidence 1).
  [[nodiscard]] PosedBody pose(const StickPose& q) const {
    using V3 = Eigen::Vector3d;
    const double H = opt_.height_m;
    const Eigen::Matrix3d Ryaw = Eigen::AngleAxisd(q.yaw_rad, V3::UnitZ()).toRotationMatrix();
    auto Rx = [](double a) { return Eigen::AngleAxisd(a, V3::UnitX()).toRotationMatrix(); };
    auto Ry = [](double a) { return Eigen::AngleAxisd(a, V3::UnitY()).toRotationMatrix(); };
    const V3 down(0, 0, -1);
    // Body frame: x forward, y left, z up, origin at the pelvis.
    const Eigen::Matrix3d Rup = Ry(q.torso_pitch_rad);
    std::array<V3, kJointCount> J;
    auto at = [&](Joint j) -> V3& { return J[index(j)]; };
    at(Joint::neck) = Rup * V3(0, 0, 0.30 * H);
    at(Joint::torso) = Rup * V3(0, 0, 0.15 * H);
    at(Joint::head) = Rup * V3(0, 0, 0.392 * H);
    for (int s = 0; s < 2; ++s) {
      const double side = s == 0 ? 1.0 : -1.0;  // left = +y
      const Joint sh = s == 0 ? Joint::left_shoulder : Joint::right_shoulder;
      const Joint el = s == 0 ? Joint::left_elbow : Joint::right_elbow;
      const Joint ha = s == 0 ? Joint::left_hand : Joint::right_hand;
      const Joint hi = s == 0 ? Joint::left_hip : Joint::right_hip;
      const Joint kn = s == 0 ? Joint::left_knee : Joint::right_knee;
      const Joint fo = s == 0 ? Joint::left_foot : Joint::right_foot;
      at(sh) = Rup * V3(0, side * 0.105 * H, 0.27 * H);
      const Eigen::Matrix3d Ra = Rup * Rx(side * q.shoulder_abd_rad[s]);
      at(el) = at(sh) + Ra * Ry(-q.shoulder_flex_rad[s]) * down * len_[left_upper_arm];
      at(ha) = at(el) + Ra * Ry(-(q.shoulder_flex_rad[s] + q.elbow_flex_rad[s])) * down * len_[left_forearm];
      at(hi) = V3(0, side * 0.055 * H, 0);
      const Eigen::Matrix3d Rh = Rx(side * q.hip_abd_rad[s]);
      at(kn) = at(hi) + Rh * Ry(-q.hip_flex_rad[s]) * down * len_[left_thigh];
      at(fo) = at(kn) + Rh * Ry(-(q.hip_flex_rad[s] - q.knee_flex_rad[s])) * down * len_[left_shin];
    }
    // Segment end points per part, body frame.
    const V3 head0 = Rup * V3(0, 0, 0.37 * H);
    const V3 head1 = head0 + Rup * V3(0, 0, len_[head]);
    const std::array<std::pair<V3, V3>, kParts> seg = {{
        {V3::Zero(), at(Joint::neck)}, {head0, head1},
        {at(Joint::left_shoulder), at(Joint::left_elbow)}, {at(Joint::left_elbow), at(Joint::left_hand)},
        {at(Joint::right_shoulder), at(Joint::right_elbow)}, {at(Joint::right_elbow), at(Joint::right_hand)},
        {at(Joint::left_hip), at(Joint::left_knee)}, {at(Joint::left_knee), at(Joint::left_foot)},
        {at(Joint::right_hip), at(Joint::right_knee)}, {at(Joint::right_knee), at(Joint::right_foot)},
    }};
    // Lowest point: the shin caps (feet) or, when bent over, anything else.
    double lowest = 1e9;
    for (int p = 0; p < kParts; ++p)
      lowest = std::min({lowest, seg[p].first.z() - radius_z_[p], seg[p].second.z() - radius_z_[p]});
    const double pelvis_z = q.grounded ? -lowest : q.pelvis_z_m;
    const V3 origin(q.position_xy.x(), q.position_xy.y(), pelvis_z);
    const V3 forward = Ryaw * V3::UnitX();

    PosedBody out;
    Eigen::Index nv = 0, nt = 0;
    for (const auto& m : local_) nv += m.vertex_count(), nt += m.triangle_count();
    out.mesh.vertices.resize(3, nv);
    out.mesh.triangles.resize(3, nt);
    out.vertex_part.resize(std::size_t(nv));
    Eigen::Index vo = 0, to = 0;
    for (int p = 0; p < kParts; ++p) {
      const V3 a = origin + Ryaw * seg[p].first, b = origin + Ryaw * seg[p].second;
      V3 z = b - a;
      z = z.norm() > 1e-9 ? V3(z.normalized()) : V3::UnitZ();
      V3 x = forward - forward.dot(z) * z;
      if (x.norm() < 1e-6) x = (Ryaw * V3::UnitY()).cross(z);
      x.normalize();
      Eigen::Matrix3f R;
      R.col(0) = x.cast<float>();
      R.col(1) = z.cross(x).cast<float>();
      R.col(2) = z.cast<float>();
      const auto& m = local_[p];
      out.mesh.vertices.middleCols(vo, m.vertex_count()) = (R * m.vertices).colwise() + a.cast<float>();
      out.mesh.triangles.middleCols(to, m.triangle_count()) = m.triangles.array() + std::int32_t(vo);
      std::fill(out.vertex_part.begin() + vo, out.vertex_part.begin() + vo + m.vertex_count(), std::uint8_t(p));
      vo += m.vertex_count();
      to += m.triangle_count();
    }
    for (std::size_t j = 0; j < kJointCount; ++j) {
      out.joints.positions[j] = (origin + Ryaw * J[j]).cast<float>();
      out.joints.confidence[j] = 1.0f;
    }
    return out;
  }

  /// Walking pose at time `t` (s): gait phase from `cadence_hz` strides per second.
  [[nodiscard]] static StickPose walk_pose(double t, double cadence_hz = 0.9) {
    StickPose q;
    const double ph = 2.0 * M_PI * cadence_hz * t;
    for (int s = 0; s < 2; ++s) {
      const double p = ph + (s == 0 ? 0.0 : M_PI);
      q.hip_flex_rad[s] = 0.38 * std::sin(p);
      // The knee bends while the leg swings forward, and is nearly straight in stance.
      q.knee_flex_rad[s] = 0.15 + 0.55 * std::max(0.0, std::sin(p + 0.9));
      q.shoulder_flex_rad[s] = -0.30 * std::sin(p);  // arms swing opposite to the legs
      q.elbow_flex_rad[s] = 0.25 + 0.15 * std::max(0.0, -std::sin(p));
    }
    q.torso_pitch_rad = 0.05;
    return q;
  }

 private:
  // A closed capsule along z from 0 to `length` with elliptical cross-section
  // (rx, ry) and caps of height rz, CCW outward.
  static TriangleMeshf capsule(float length, float rx, float ry, float rz, int segments, int rings) {
    TriangleMeshf m;
    const int nrings = 2 * rings;
    m.vertices.resize(3, 2 + nrings * segments);
    m.vertices.col(0) = Eigen::Vector3f(0, 0, -rz);
    int v = 1;
    for (int r = 0; r < nrings; ++r) {
      // Latitudes from just above the bottom pole to just below the top pole;
      // the two equators (z = 0 and z = length) both exist.
      const bool top = r >= rings;
      const int i = top ? r - rings : r + 1;
      const float phi = float(top ? (M_PI / 2) * i / rings : -M_PI / 2 + (M_PI / 2) * i / rings);
      const float zc = top ? length : 0.0f;
      for (int s = 0; s < segments; ++s, ++v) {
        const float th = 2.0f * float(M_PI) * float(s) / float(segments);
        m.vertices.col(v) = Eigen::Vector3f(rx * std::cos(phi) * std::cos(th), ry * std::cos(phi) * std::sin(th),
                                            zc + rz * std::sin(phi));
      }
    }
    const int top_pole = v;
    m.vertices.col(top_pole) = Eigen::Vector3f(0, 0, length + rz);
    m.triangles.resize(3, 0);
    auto ring = [&](int r, int s) { return 1 + r * segments + (s % segments); };
    auto outward = [&](int a, int b, int c) {
      const Eigen::Vector3f cen = (m.vertices.col(a) + m.vertices.col(b) + m.vertices.col(c)) / 3.0f;
      const float z = std::clamp(cen.z(), 0.0f, length);
      return Eigen::Vector3f(cen - Eigen::Vector3f(0, 0, z));
    };
    std::vector<std::array<int, 3>> tris;
    for (int s = 0; s < segments; ++s) tris.push_back({0, ring(0, s), ring(0, s + 1)});
    for (int r = 0; r + 1 < nrings; ++r)
      for (int s = 0; s < segments; ++s) {
        tris.push_back({ring(r, s), ring(r + 1, s), ring(r + 1, s + 1)});
        tris.push_back({ring(r, s), ring(r + 1, s + 1), ring(r, s + 1)});
      }
    for (int s = 0; s < segments; ++s) tris.push_back({top_pole, ring(nrings - 1, s), ring(nrings - 1, s + 1)});
    for (const auto& t : tris) detail::add_triangle_facing(m, t[0], t[1], t[2], outward(t[0], t[1], t[2]));
    return m;
  }

  StickFigureOptions opt_;
  std::array<double, kParts> len_{};
  std::array<double, kParts> radius_z_{};
  std::array<TriangleMeshf, kParts> local_;
};

/// A motion: the figure walking from `start_xy` along `heading_rad` at `speed_mps`.
[[nodiscard]] inline std::function<PosedBody(double)> stick_walk_line(const StickFigure& fig, Eigen::Vector2d start_xy,
                                                                      double heading_rad, double speed_mps = 1.0) {
  return [fig, start_xy, heading_rad, speed_mps](double t) {
    StickPose q = StickFigure::walk_pose(t, 0.9 * speed_mps / 1.0);
    q.position_xy = start_xy + speed_mps * t * Eigen::Vector2d(std::cos(heading_rad), std::sin(heading_rad));
    q.yaw_rad = heading_rad;
    return fig.pose(q);
  };
}

/// A motion: walking counter-clockwise on a circle (radius metres) around
/// `centre_xy` at `speed_mps`, starting at angle `start_rad`; shows the
/// figure from every side (turning).
[[nodiscard]] inline std::function<PosedBody(double)> stick_walk_circle(const StickFigure& fig, Eigen::Vector2d centre_xy,
                                                                        double radius_m, double speed_mps = 0.8,
                                                                        double start_rad = 0) {
  if (!(radius_m > 0)) throw ConfigError("stick_walk_circle radius_m", "a positive radius in metres");
  return [fig, centre_xy, radius_m, speed_mps, start_rad](double t) {
    const double a = start_rad + speed_mps * t / radius_m;
    StickPose q = StickFigure::walk_pose(t, 0.9 * speed_mps);
    q.position_xy = centre_xy + radius_m * Eigen::Vector2d(std::cos(a), std::sin(a));
    q.yaw_rad = a + M_PI / 2;
    return fig.pose(q);
  };
}

/// A motion: standing at `xy` facing `yaw_rad`, waving the right hand at `wave_hz`.
[[nodiscard]] inline std::function<PosedBody(double)> stick_wave(const StickFigure& fig, Eigen::Vector2d xy,
                                                                 double yaw_rad, double wave_hz = 1.0) {
  return [fig, xy, yaw_rad, wave_hz](double t) {
    StickPose q;
    q.position_xy = xy;
    q.yaw_rad = yaw_rad;
    q.shoulder_abd_rad[1] = 1.6;
    q.elbow_flex_rad[1] = 0.3 + 0.5 * (0.5 + 0.5 * std::sin(2.0 * M_PI * wave_hz * t));
    q.shoulder_flex_rad[1] = 0.2;
    return fig.pose(q);
  };
}

}  // namespace hamon::render
