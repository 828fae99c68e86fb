#pragma once
// Small scenes shared by the render tests.
#include <hamon/render.hpp>

namespace hamon::render::rtest {

/// Camera frame = world frame (so object poses are camera poses).
inline Transformd camera_at_origin() { return Transformd::identity(); }

/// A quad facing the camera at depth z, half-size h (metres), centred on the optical axis.
inline SceneObject camera_facing_quad(float z, float hx, float hy, std::uint8_t label = label_of(SceneClass::wall)) {
  SceneObject o;
  render::detail::add_quad(o.mesh, {-hx, -hy, z}, {hx, -hy, z}, {hx, hy, z}, {-hx, hy, z}, -Eigen::Vector3f::UnitZ());
  o.label = label;
  o.color = {200, 200, 200};
  return o;
}

/// A standing stick person 2.5 m in front of a robot camera, facing it.
inline RenderScene person_in_room(const StickFigure& fig, StickPose q = {}) {
  RenderScene s;
  q.position_xy = {2.5, 0.0};
  q.yaw_rad = M_PI;  // facing the camera at the origin
  s.persons.push_back({fig.pose(q), PartPalette::from_outfit(StickFigure::roles(), Outfit{})});
  s.scene = make_room(6.0f, 5.0f, 2.6f, 2.0f, 0.0f);
  return s;
}

inline Transformd robot_camera() {
  CameraPlacement c;
  c.height_m = 1.3;
  c.tilt_rad = 0.25;
  return c.world_T_camera();
}

}  // namespace hamon::render::rtest
