#pragma once
/// \file
/// Placing a camera in the world: `look_at` and the robot camera of the
/// seed's platform (an RGB-D sensor on the robot's head, 1.2-1.4 m above the
/// floor, tilted down; seed sections 3 and 5 use such a view). Returns
/// `world_T_camera` (camera frame x right, y down, z forward; world z up,
/// floor z = 0) and the floor plane in camera coordinates.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <optional>

#include "hamon/core/error.hpp"
#include "hamon/core/pose.hpp"

namespace hamon::render {

/// The camera at `eye` looking at `target` (world, metres) with image "up"
/// towards world `up`. Throws ConfigError when eye == target or the view
/// direction is parallel to `up`.
[[nodiscard]] inline Transformd look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                        const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ()) {
  const Eigen::Vector3d d = target - eye;
  if (!(d.norm() > 1e-9)) throw ConfigError("look_at target", "a point different from the eye");
  const Eigen::Vector3d f = d.normalized();
  const Eigen::Vector3d r = f.cross(up);
  if (!(r.norm() > 1e-9)) throw ConfigError("look_at up", "a direction not parallel to the view direction");
  Eigen::Matrix3d R;
  R.col(0) = r.normalized();           // camera x: right
  R.col(2) = f;                        // camera z: forward
  R.col(1) = R.col(2).cross(R.col(0)); // camera y: down
  return {Eigen::Quaterniond(R), eye};
}

/// A camera on a robot: standing at `position_xy` on the floor, the optical
/// centre `height_m` above it, heading `yaw_rad` (0 = world +x, counter-clockwise
/// seen from above), pitched down by `tilt_rad`, or aimed at `look_at_point`.
struct CameraPlacement {
  Eigen::Vector2d position_xy = Eigen::Vector2d::Zero();  ///< metres
  double height_m = 1.3;                                   ///< optical centre above the floor, metres
  double yaw_rad = 0.0;                                    ///< heading about world z
  double tilt_rad = 0.30;                                  ///< downward pitch (positive looks down)
  double roll_rad = 0.0;                                   ///< about the optical axis
  std::optional<Eigen::Vector3d> look_at_point;           ///< when set, overrides yaw and tilt

  void validate() const {
    if (!position_xy.allFinite()) throw ConfigError("CameraPlacement::position_xy", "finite metres");
    if (!(height_m > 0.05 && height_m < 10.0)) throw ConfigError("CameraPlacement::height_m", "metres in (0.05, 10)");
    if (!std::isfinite(yaw_rad) || !std::isfinite(roll_rad)) throw ConfigError("CameraPlacement::yaw_rad/roll_rad", "finite radians");
    if (!(std::abs(tilt_rad) < 1.5)) throw ConfigError("CameraPlacement::tilt_rad", "radians in (-1.5, 1.5)");
    if (look_at_point && !look_at_point->allFinite()) throw ConfigError("CameraPlacement::look_at_point", "a finite point");
  }

  /// The camera pose in the world.
  [[nodiscard]] Transformd world_T_camera() const {
    validate();
    const Eigen::Vector3d eye(position_xy.x(), position_xy.y(), height_m);
    Eigen::Vector3d target;
    if (look_at_point) {
      target = *look_at_point;
    } else {
      target = eye + Eigen::Vector3d(std::cos(yaw_rad) * std::cos(tilt_rad), std::sin(yaw_rad) * std::cos(tilt_rad),
                                     -std::sin(tilt_rad));
    }
    Transformd T = look_at(eye, target);
    if (roll_rad != 0.0) T.rotation = T.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()));
    return T;
  }
};

/// The floor (world z = 0) in camera coordinates as (n, d) with n . p + d = 0,
/// n a unit vector pointing up (away from the floor): d is the camera height.
[[nodiscard]] inline Eigen::Vector4f floor_plane_in_camera(const Transformd& world_T_camera) {
  const Eigen::Vector3d n = world_T_camera.rotation.conjugate() * Eigen::Vector3d::UnitZ();
  return {float(n.x()), float(n.y()), float(n.z()), float(world_T_camera.translation.z())};
}

}  // namespace hamon::render
