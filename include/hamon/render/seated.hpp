#pragma once
/// \file
/// Furniture that fits a body: a chair under a seated pose, so synthetic
/// scenes of people sitting down (seed use cases: meals, drinking at the
/// table) have something to sit on.
#include <cmath>
#include <numbers>

#include "hamon/body/motion.hpp"
#include "hamon/body/procedural_motion.hpp"
#include "hamon/render/scene.hpp"

namespace hamon::render {

/// A chair under `seated` (a pose of `mb`'s body, world frame): facing where
/// the body faces, the seat at the template's seat height, its centre a
/// little in front of the hip joints (the hips sit over the back half of a
/// 45 cm seat).
[[nodiscard]] inline SceneObject chair_under(const body::MotionBody& mb, const body::HumanPose& seated,
                                             Rgb8 color = {110, 70, 45}) {
  const auto j = mb.joints(seated);
  const Eigen::Vector3d hips = 0.5 * (j[index(Joint::left_hip)] + j[index(Joint::right_hip)]);
  const double h = body::heading(seated);
  const Eigen::Vector2d forward(-std::sin(h), std::cos(h));
  const Eigen::Vector2d c = hips.head<2>() + 0.06 * mb.scale * forward;
  // make_chair faces +x at yaw 0; the body faces +y at heading 0
  return make_chair(color, float(body::motions::seat_height(mb)))
      .place(float(c.x()), float(c.y()), float(h + std::numbers::pi / 2));
}

}  // namespace hamon::render
