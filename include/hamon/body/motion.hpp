#pragma once
/// \file
/// Motions of the 10-part human (seed use cases; module body): a motion is a
/// function of time (seconds) giving a pose of Human10Layout, with the world
/// frame z up and the floor at z = 0. This file holds the pieces every motion
/// is built from - `MotionBody` (the body's proportions), `LimbAim`
/// (a pose authored as world bone directions, turned into quaternions so
/// elbows and knees stay hinges), grounding on the floor, planar placement,
/// sequencing with cross-fades, and BVH retargeting. The procedural motions
/// (walk, sit down, drink, fall, ...) are in procedural_motion.hpp.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "hamon/body/body_rig.hpp"
#include "hamon/body/bvh.hpp"
#include "hamon/body/human10_layout.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/pose.hpp"
#include "hamon/core/skeleton.hpp"
#include "hamon/kinematics/kinematic_tree.hpp"

namespace hamon::body {

using HumanPose = kinematics::TreePose<10, double>;
using HumanTree = kinematics::KinematicTree<Human10Layout, double>;

/// What motions need to know about a body: its tree, where its 15 joints
/// sit on the parts, and the ankle height above the soles. Built from any
/// 10-part rig, so one motion drives Human10 and MakeHuman alike.
struct MotionBody {
  HumanTree tree;
  std::array<std::size_t, kJointCount> joint_part{};
  std::array<Eigen::Vector3d, kJointCount> joint_local{};  ///< part frame, template units
  double ankle_height = 0.08;                              ///< metres at g = 1
  double scale = 1;                                        ///< g used by every generated pose

  template <class B>
    requires(BodyRig<B>::part_count == 10)
  [[nodiscard]] static MotionBody of(const BodyRig<B>& rig, double g = 1) {
    MotionBody m;
    m.tree = HumanTree(rig.template tree<double>().offsets());
    for (std::size_t j = 0; j < kJointCount; ++j) {
      m.joint_part[j] = rig.anchor(Joint(j)).part;
      m.joint_local[j] = rig.anchor(Joint(j)).local.template cast<double>();
    }
    m.ankle_height = 0.5 * double(ankle_z(rig, Joint::left_foot) + ankle_z(rig, Joint::right_foot));
    m.scale = g;
    return m;
  }
  /// The 15 joints (world) of a pose.
  [[nodiscard]] std::array<Eigen::Vector3d, kJointCount> joints(const HumanPose& p) const {
    const auto fk = tree.forward(p);
    std::array<Eigen::Vector3d, kJointCount> out;
    for (std::size_t j = 0; j < kJointCount; ++j) out[j] = fk.point(joint_part[j], joint_local[j]);
    return out;
  }
  [[nodiscard]] double length(std::size_t part) const { return tree.offsets()[part].norm(); }

 private:
  template <class B>
  static float ankle_z(const BodyRig<B>& rig, Joint foot) {
    // rest height of the ankle: rest origin + rest rotation of its part
    const auto& a = rig.anchor(foot);
    return (rig.rest_origin(a.part) + rig.rest_rotation(a.part) * a.local).z();
  }
};

/// Approximate body radius (metres at g = 1) around each joint, for floor contact.
inline constexpr std::array<double, kJointCount> kContactRadius = {0.10, 0.06, 0.11, 0.05, 0.04, 0.03, 0.05, 0.04,
                                                                   0.03, 0.08, 0.05, 0.0, 0.08, 0.05, 0.0};

/// Moves the pose vertically so that its lowest contact (joints with body
/// radii, feet with the ankle height) touches the floor z = 0.
inline HumanPose ground(const MotionBody& mb, HumanPose p) {
  const auto j = mb.joints(p);
  double low = 1e9;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const bool foot = i == index(Joint::left_foot) || i == index(Joint::right_foot);
    low = std::min(low, j[i].z() - p.scale * (foot ? mb.ankle_height : kContactRadius[i]));
  }
  p.translation.z() -= low;
  return p;
}
/// Moves the pose horizontally so that the mean of its ankles is at `feet_xy`.
inline HumanPose plant(const MotionBody& mb, HumanPose p, const Eigen::Vector2d& feet_xy) {
  const auto j = mb.joints(p);
  const Eigen::Vector2d mid = 0.5 * (j[index(Joint::left_foot)] + j[index(Joint::right_foot)]).head<2>();
  p.translation.head<2>() += feet_xy - mid;
  return p;
}

/// A pose authored as bone directions in the world frame ([0] left, [1] right).
/// Elbows and knees come out as hinges: the upper arm's twist is set from
/// the forearm, the thigh's from the shin and the foot.
struct LimbAim {
  Eigen::Quaterniond torso = Eigen::Quaterniond::Identity();  ///< world_R_torso
  Eigen::Vector3d head = Eigen::Vector3d::UnitZ();
  std::array<Eigen::Vector3d, 2> upper_arm{-Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
  std::array<Eigen::Vector3d, 2> forearm{-Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
  std::array<Eigen::Vector3d, 2> thigh{-Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
  std::array<Eigen::Vector3d, 2> shin{-Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
  /// where the toes point (world); default: the torso's forward
  std::array<Eigen::Vector3d, 2> foot{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

namespace detail {
inline Eigen::Matrix3d frame_down(const Eigen::Vector3d& down_dir, const Eigen::Vector3d& fwd_hint) {
  const Eigen::Vector3d z = -down_dir.normalized();
  Eigen::Vector3d y = fwd_hint - fwd_hint.dot(z) * z;
  y.normalize();
  Eigen::Matrix3d R;
  R.col(0) = y.cross(z);
  R.col(1) = y;
  R.col(2) = z;
  return R;
}
/// Global frame of a limb hanging along d: the parent's frame swung onto d,
/// with its forward axis replaced by `hint` where the hint is strong.
inline Eigen::Matrix3d limb_frame(const Eigen::Matrix3d& parent, const Eigen::Vector3d& d, const Eigen::Vector3d& hint) {
  const Eigen::Vector3d dn = d.normalized();
  const Eigen::Matrix3d swung =
      rotation_between(Eigen::Vector3d(-parent.col(2)), dn).toRotationMatrix() * parent;
  const Eigen::Vector3d h = hint - hint.dot(dn) * dn;
  const double s = h.norm();
  // blend continuously from the swung frame (straight joint) to the hinge hint
  const Eigen::Vector3d y = swung.col(1) * std::max(0.0, 0.3 - s) + (s > 1e-9 ? Eigen::Vector3d(h / s * std::min(s, 0.3)) : Eigen::Vector3d::Zero());
  if (y.norm() < 1e-9) return swung;
  return frame_down(dn, y);
}
}  // namespace detail

/// The pose of a LimbAim with the root (hip centre) at `root` and scale g.
inline HumanPose pose_from_aim(const LimbAim& a, const Eigen::Vector3d& root, double g = 1) {
  HumanPose p;
  p.translation = root;
  p.scale = g;
  const Eigen::Matrix3d T = a.torso.normalized().toRotationMatrix();
  p.rotations[0] = Eigen::Quaterniond(T);
  {
    const Eigen::Matrix3d H = rotation_between(Eigen::Vector3d(T.col(2)), a.head.normalized()).toRotationMatrix() * T;
    p.rotations[1] = Eigen::Quaterniond(T.transpose() * H);
  }
  for (int s = 0; s < 2; ++s) {
    const std::size_t ua = s == 0 ? 2 : 4, th = s == 0 ? 6 : 8;
    const Eigen::Vector3d fa = a.forearm[std::size_t(s)].normalized();
    const Eigen::Matrix3d U = detail::limb_frame(T, a.upper_arm[std::size_t(s)], fa);
    const Eigen::Matrix3d F = detail::limb_frame(U, fa, Eigen::Vector3d::Zero());
    const Eigen::Vector3d foot = a.foot[std::size_t(s)].norm() > 1e-9 ? a.foot[std::size_t(s)] : T.col(1);
    const Eigen::Vector3d sh = a.shin[std::size_t(s)].normalized();
    // thigh's forward: away from the shin when the knee bends, else the foot
    const Eigen::Vector3d td = a.thigh[std::size_t(s)].normalized();
    Eigen::Vector3d knee_hint = -(sh - sh.dot(td) * td);
    if (knee_hint.norm() < 0.3) knee_hint += (0.3 - knee_hint.norm()) * (foot - foot.dot(td) * td).normalized();
    const Eigen::Matrix3d Th = detail::frame_down(td, knee_hint);
    const Eigen::Matrix3d S = detail::limb_frame(Th, sh, foot);
    p.rotations[ua] = Eigen::Quaterniond(T.transpose() * U);
    p.rotations[ua + 1] = Eigen::Quaterniond(U.transpose() * F);
    p.rotations[th] = Eigen::Quaterniond(T.transpose() * Th);
    p.rotations[th + 1] = Eigen::Quaterniond(Th.transpose() * S);
  }
  for (auto& q : p.rotations) q.normalize();
  return p;
}

/// Two-bone inverse kinematics: bone directions (upper, lower) from a
/// shoulder/hip at `base` reaching `target` with segment lengths a and b; the
/// middle joint bends towards `pole`. Targets out of reach are approached.
inline std::pair<Eigen::Vector3d, Eigen::Vector3d> two_bone_ik(const Eigen::Vector3d& base, const Eigen::Vector3d& target,
                                                               double a, double b, const Eigen::Vector3d& pole) {
  Eigen::Vector3d u = target - base;
  const double d = std::clamp(u.norm(), std::abs(a - b) + 1e-6, (a + b) * 0.9999);
  u.normalize();
  Eigen::Vector3d v = pole - pole.dot(u) * u;
  if (v.norm() < 1e-9) v = u.unitOrthogonal();
  v.normalize();
  const double ca = std::clamp((a * a + d * d - b * b) / (2 * a * d), -1.0, 1.0);
  const Eigen::Vector3d elbow = base + a * (ca * u + std::sqrt(1 - ca * ca) * v);
  const Eigen::Vector3d hand = base + d * u;
  return {(elbow - base).normalized(), (hand - elbow).normalized()};
}

/// A motion: the pose at time t (seconds); times outside [0, duration] clamp.
struct Motion {
  double duration = 0;
  std::function<HumanPose(double)> sample;
  [[nodiscard]] HumanPose operator()(double t) const { return sample(std::clamp(t, 0.0, duration)); }
};

/// Heading (yaw, radians) of a pose: where the torso's forward axis points on the floor.
[[nodiscard]] inline double heading(const HumanPose& p) {
  const Eigen::Vector3d f = p.rotations[0] * Eigen::Vector3d::UnitY();
  return std::atan2(-f.x(), f.y());
}

/// The 15 joints of one pose as a skeleton in the pose's (world) frame with
/// full confidence.
[[nodiscard]] inline Skeleton skeleton_at(const MotionBody& mb, const HumanPose& pose) {
  Skeleton s;
  const auto j = mb.joints(pose);
  for (std::size_t k = 0; k < kJointCount; ++k) s.positions[k] = j[k].cast<float>(), s.confidence[k] = 1;
  return s;
}

/// The 15 joints of `m` sampled at `fps` from t = 0 to its duration, as
/// skeletons in the motion's (world) frame with full confidence: the
/// training data of action classifiers built from procedural motions.
[[nodiscard]] inline std::vector<Skeleton> sample_skeletons(const MotionBody& mb, const Motion& m, double fps) {
  if (!(fps > 0) || !std::isfinite(fps)) throw ConfigError("sample_skeletons fps", "a positive frame rate");
  std::vector<Skeleton> frames;
  for (double t = 0; t <= m.duration; t += 1.0 / fps) frames.push_back(skeleton_at(mb, m(t)));
  return frames;
}

/// The motion moved on the floor: rotated by `yaw` (radians, about z through
/// the origin) then shifted by (x, y) metres.
[[nodiscard]] inline Motion placed(Motion m, double x, double y, double yaw) {
  const Eigen::Quaterniond R(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  auto f = m.sample;
  m.sample = [f, R, x, y](double t) {
    HumanPose p = f(t);
    p.translation = R * p.translation + Eigen::Vector3d(x, y, 0);
    p.rotations[0] = R * p.rotations[0];
    return p;
  };
  return m;
}

/// Motions played one after another, each placed where the previous one ended
/// (position on the floor and heading) and cross-faded over `blend` seconds
/// (quaternion slerp, translation lerp): e.g. walk in, sit down, drink.
class MotionSequence {
 public:
  /// Appends a motion; `blend` (seconds, >= 0) overlaps it with the end of the previous one.
  MotionSequence& then(const Motion& m, double blend = 0.3) {
    if (!(m.duration >= 0) || !m.sample) throw ConfigError("MotionSequence::then", "a motion with a duration >= 0");
    if (!(blend >= 0)) throw ConfigError("MotionSequence::then blend", "seconds >= 0");
    Clip c;
    if (clips_.empty()) {
      c.motion = m;
      c.start = 0;
      c.blend = 0;
    } else {
      const Clip& prev = clips_.back();
      const HumanPose end = prev.motion(prev.motion.duration), start = m(0);
      const double yaw = heading(end) - heading(start);
      const Eigen::Vector2d rs = Eigen::Rotation2Dd(yaw) * start.translation.head<2>();
      c.motion = placed(m, end.translation.x() - rs.x(), end.translation.y() - rs.y(), yaw);
      c.blend = std::min(blend, m.duration);
      c.start = prev.start + prev.motion.duration;
    }
    clips_.push_back(c);
    return *this;
  }
  [[nodiscard]] double duration() const {
    return clips_.empty() ? 0 : clips_.back().start + clips_.back().motion.duration;
  }
  [[nodiscard]] HumanPose operator()(double t) const {
    HAMON_ASSERT(!clips_.empty(), "empty motion sequence");
    t = std::clamp(t, 0.0, duration());
    std::size_t k = 0;
    while (k + 1 < clips_.size() && t >= clips_[k + 1].start) ++k;
    const Clip& c = clips_[k];
    HumanPose p = c.motion(t - c.start);
    if (k > 0 && c.blend > 0 && t - c.start < c.blend) {
      // fade from the previous motion's last pose into this one
      const Clip& prev = clips_[k - 1];
      const double u = (t - c.start) / c.blend, w = u * u * (3 - 2 * u);
      p = HumanPose::interpolate(prev.motion(prev.motion.duration), p, w);
    }
    return p;
  }
  /// As a Motion (copies the clips).
  [[nodiscard]] Motion motion() const {
    auto self = *this;
    return {duration(), [self](double t) { return self(t); }};
  }

 private:
  struct Clip {
    Motion motion;
    double start = 0, blend = 0;
  };
  std::vector<Clip> clips_;
};

/// A motion from keyframe poses sampled every `dt` seconds (slerp between frames).
[[nodiscard]] inline Motion keyframes(std::vector<HumanPose> frames, double dt) {
  if (frames.empty() || !(dt > 0)) throw ConfigError("keyframes", "at least one frame and dt > 0");
  const double dur = dt * double(frames.size() - 1);
  auto shared = std::make_shared<const std::vector<HumanPose>>(std::move(frames));
  return {dur, [shared, dt](double t) {
            const auto& f = *shared;
            const double x = t / dt;
            const auto i = std::min(std::size_t(std::max(0.0, std::floor(x))), f.size() - 1);
            const auto j = std::min(i + 1, f.size() - 1);
            return HumanPose::interpolate(f[i], f[j], std::clamp(x - double(i), 0.0, 1.0));
          }};
}

/// BVH joint names (first match wins) for the anchors retargeting needs;
/// the defaults cover CMU, MakeHuman's old and default skeletons.
struct BvhNames {
  std::vector<std::string> neck{"Neck", "neck01", "Neck1"}, head{"Head", "head"};
  std::array<std::vector<std::string>, 2> hip{{{"LeftUpLeg", "UpLeg_L", "upperleg01.L", "LeftHip"},
                                               {"RightUpLeg", "UpLeg_R", "upperleg01.R", "RightHip"}}};
  std::array<std::vector<std::string>, 2> knee{{{"LeftLeg", "LoLeg_L", "lowerleg01.L", "LeftKnee"},
                                                {"RightLeg", "LoLeg_R", "lowerleg01.R", "RightKnee"}}};
  std::array<std::vector<std::string>, 2> ankle{{{"LeftFoot", "Foot_L", "foot.L", "LeftAnkle"},
                                                 {"RightFoot", "Foot_R", "foot.R", "RightAnkle"}}};
  std::array<std::vector<std::string>, 2> shoulder{{{"LeftArm", "UpArm_L", "upperarm01.L", "LeftUpArm"},
                                                    {"RightArm", "UpArm_R", "upperarm01.R", "RightUpArm"}}};
  std::array<std::vector<std::string>, 2> elbow{{{"LeftForeArm", "LoArm_L", "lowerarm01.L", "LeftElbow"},
                                                 {"RightForeArm", "LoArm_R", "lowerarm01.R", "RightElbow"}}};
  std::array<std::vector<std::string>, 2> wrist{{{"LeftHand", "Hand_L", "wrist.L", "LeftWrist"},
                                                 {"RightHand", "Hand_R", "wrist.R", "RightWrist"}}};
};

/// Retargets a BVH motion to a 10-part body (seed use cases; synthetic data):
/// bone directions are copied (torso frame from hips and neck, limbs by
/// direction with hinge twists), the root trajectory is scaled by the ratio of
/// leg lengths, axes are detected from the rest pose (up = hips to neck,
/// right = left hip to right hip), and the floor is put under the lowest ankle
/// of the clip. Throws InputError when a needed joint is missing.
[[nodiscard]] inline Motion retarget_bvh(const Bvh& bvh, const MotionBody& mb, const BvhNames& names = {}) {
  auto find = [&](const std::vector<std::string>& aliases) {
    for (const auto& n : aliases)
      if (int i = bvh.find(n); i >= 0) return std::size_t(i);
    throw InputError("BVH retargeting: no joint named " + aliases.front() + " (or its aliases)");
  };
  const std::size_t neck = find(names.neck), head = find(names.head);
  std::array<std::size_t, 2> hip, knee, ankle, sh, el, wr;
  for (std::size_t s = 0; s < 2; ++s) {
    hip[s] = find(names.hip[s]), knee[s] = find(names.knee[s]), ankle[s] = find(names.ankle[s]);
    sh[s] = find(names.shoulder[s]), el[s] = find(names.elbow[s]), wr[s] = find(names.wrist[s]);
  }
  // first child of the ankle (toe or end site) gives the foot direction
  std::array<int, 2> toe{-1, -1};
  for (std::size_t s = 0; s < 2; ++s)
    for (std::size_t j = 0; j < bvh.joints.size() && toe[s] < 0; ++j)
      if (bvh.joints[j].parent == int(ankle[s])) toe[s] = int(j);
  // axes from the rest pose
  const auto rest = bvh.positions(-1);
  auto axis_of = [](const Eigen::Vector3d& v) {
    Eigen::Index k;
    v.cwiseAbs().maxCoeff(&k);
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    a(k) = v(k) > 0 ? 1 : -1;
    return a;
  };
  const Eigen::Vector3d up = axis_of(rest[neck] - 0.5 * (rest[hip[0]] + rest[hip[1]]));
  const Eigen::Vector3d right = axis_of(rest[hip[1]] - rest[hip[0]]);
  if (std::abs(up.dot(right)) > 0.5) throw InputError("BVH retargeting: cannot tell up from right in the rest pose");
  Eigen::Matrix3d C;  // rows: hamon x (right), y (forward), z (up) in BVH axes
  C.row(0) = right.transpose();
  C.row(1) = up.cross(right).transpose();
  C.row(2) = up.transpose();
  double leg_bvh = 0;
  for (std::size_t s = 0; s < 2; ++s) leg_bvh += (rest[hip[s]] - rest[knee[s]]).norm() + (rest[knee[s]] - rest[ankle[s]]).norm();
  // thigh length = offset of the shin, shin length = distance knee->ankle joint
  const double thigh_len = 0.5 * (mb.tree.offsets()[7].norm() + mb.tree.offsets()[9].norm());
  const double shin_len = 0.5 * (mb.joint_local[index(Joint::left_foot)].norm() + mb.joint_local[index(Joint::right_foot)].norm());
  if (leg_bvh <= 0) throw InputError("BVH retargeting: zero leg length in the rest pose");
  const double k = mb.scale * 2 * (thigh_len + shin_len) / leg_bvh;
  std::vector<HumanPose> frames;
  frames.reserve(std::size_t(bvh.frame_count()));
  for (int f = 0; f < bvh.frame_count(); ++f) {
    const auto P = bvh.positions(f);
    auto X = [&](std::size_t j) -> Eigen::Vector3d { return k * (C * P[j]); };
    LimbAim a;
    const Eigen::Vector3d hc = 0.5 * (X(hip[0]) + X(hip[1]));
    const Eigen::Vector3d z = (X(neck) - hc).normalized();
    Eigen::Vector3d x = (X(hip[1]) - X(hip[0])) + (X(sh[1]) - X(sh[0]));
    x = (x - x.dot(z) * z).normalized();
    Eigen::Matrix3d T;
    T.col(0) = x;
    T.col(1) = z.cross(x);
    T.col(2) = z;
    a.torso = Eigen::Quaterniond(T);
    a.head = X(head) - X(neck);
    if (a.head.norm() < 1e-9) a.head = z;
    for (std::size_t s = 0; s < 2; ++s) {
      a.upper_arm[s] = X(el[s]) - X(sh[s]);
      a.forearm[s] = X(wr[s]) - X(el[s]);
      a.thigh[s] = X(knee[s]) - X(hip[s]);
      a.shin[s] = X(ankle[s]) - X(knee[s]);
      if (toe[s] >= 0) a.foot[s] = X(std::size_t(toe[s])) - X(ankle[s]);
    }
    frames.push_back(pose_from_aim(a, hc, mb.scale));
  }
  // the floor under the template's lowest ankle over the clip
  double floor = 1e9;
  for (const auto& p : frames) {
    const auto j = mb.joints(p);
    floor = std::min({floor, j[index(Joint::left_foot)].z(), j[index(Joint::right_foot)].z()});
  }
  for (auto& p : frames) p.translation.z() -= floor - mb.scale * mb.ankle_height;
  return keyframes(std::move(frames), bvh.frame_time);
}

}  // namespace hamon::body
