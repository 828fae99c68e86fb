#pragma once
/// \file
/// The seed's 10-part human layout (seed 5.3.1.1, Figure 7), shared by the
/// procedural Human10 and the MakeHuman template: part order, parent table,
/// joint mapping, leg parts and anatomical joint limits.
#include <array>
#include <cstddef>
#include <numbers>
#include <string_view>

#include "hamon/core/skeleton.hpp"
#include "hamon/kinematics/joint_limits.hpp"

namespace hamon::body {

/// Parts of the 10-part human, in tree order (parents precede children).
enum class Part10 : int {
  torso, head, left_upper_arm, left_forearm, right_upper_arm, right_forearm,
  left_thigh, left_shin, right_thigh, right_shin,
};
[[nodiscard]] constexpr std::size_t index(Part10 p) noexcept { return std::size_t(p); }

/// Tables every 10-part human's body_traits inherits.
struct Human10Layout {
  static constexpr std::size_t part_count = 10;
  //                                        torso head lua lfa rua rfa lth lsh rth rsh
  static constexpr std::array<int, 10> parents = {-1, 0, 0, 2, 0, 4, 0, 6, 0, 8};
  static constexpr std::array<std::string_view, 10> part_names = {
      "torso", "head", "left_upper_arm", "left_forearm", "right_upper_arm", "right_forearm",
      "left_thigh", "left_shin", "right_thigh", "right_shin"};
  /// Part carrying each Skeleton joint (NiTE order): head and neck ride on the
  /// head, torso on the torso, shoulder/hip on the upper arm/thigh (their
  /// proximal joints), elbow/knee and hand/foot on the forearm/shin.
  static constexpr std::array<int, kJointCount> joint_parts = {1, 1, 0, 2, 3, 3, 4, 5, 5, 6, 7, 7, 8, 9, 9};
  static constexpr std::array<int, 4> leg_parts = {6, 7, 8, 9};

  /// Anatomical limits (degrees, rotation vector in the parent frame of the
  /// zero pose, x to the right, y forward, z up; see joint_limits.hpp),
  /// after the usual clinical ranges of motion (AAOS): neck flexion 50 /
  /// extension 60 / lateral 45 / rotation 80; shoulder flexion 180 /
  /// extension 60 / abduction 180 / adduction 30 / rotation 90; elbow flexion
  /// 150 / pronation-supination 90; hip flexion 125 / extension 30 / abduction
  /// 45 / adduction 30 / rotation 45; knee flexion 150. Positive x tilts a
  /// limb forward (flexion for hip and shoulder); knee flexion is negative x.
  /// The torso (root) is free.
  [[nodiscard]] static kinematics::JointLimits<10, double> human_limits() {
    using V = Eigen::Vector3d;
    kinematics::JointLimits<10, double> l;
    l.set_deg(1, V(-50, -45, -80), V(60, 45, 80));
    // abduction of the left arm (at -x) is +y, of the right arm -y
    l.set_deg(2, V(-60, -30, -90), V(180, 180, 90));
    l.set_deg(4, V(-60, -180, -90), V(180, 30, 90));
    l.set_deg(3, V(-5, -15, -90), V(150, 15, 90));
    l.set_deg(5, V(-5, -15, -90), V(150, 15, 90));
    l.set_deg(6, V(-30, -30, -45), V(125, 45, 45));
    l.set_deg(8, V(-30, -45, -45), V(125, 30, 45));
    l.set_deg(7, V(-150, -5, -30), V(0, 5, 30));
    l.set_deg(9, V(-150, -5, -30), V(0, 5, 30));
    return l;
  }
};

}  // namespace hamon::body
