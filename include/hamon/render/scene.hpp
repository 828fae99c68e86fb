#pragma once
/// \file
/// Scene geometry as closed triangle meshes: a finite floor, walls, boxes
/// (table, chair, cupboard, bed), cylinders (cups, pill box), each with a
/// label (labels.hpp) and a colour, placed in the world by `world_T_object`.
/// World frame: x, y on the floor, z up, floor at z = 0, metres. Objects are
/// built standing on z = 0 of their own frame, so placing one on the floor
/// is `place(x, y, yaw)`; on a table, add the table height to z.
/// The home objects are those the seed's use cases need (sections 3.7 and 7:
/// tables, chairs, cupboards, cups and pill boxes in a home).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/mesh.hpp"
#include "hamon/core/pose.hpp"
#include "hamon/render/labels.hpp"

namespace hamon::render {

/// One rigid scene object.
struct SceneObject {
  TriangleMeshf mesh;                        ///< object frame, metres, CCW outward
  Transformf world_T_object = Transformf::identity();
  std::uint8_t label = label_of(SceneClass::other);  ///< in [kFirstSceneLabel, kLastSceneLabel]
  Rgb8 color{128, 128, 128};
  bool two_sided = false;  ///< draw back faces too (open surfaces); closed meshes leave it false

  /// The same object at floor position (x, y) (metres), height z, turned by `yaw_rad` about z.
  [[nodiscard]] SceneObject place(float x, float y, float yaw_rad = 0.0f, float z = 0.0f) const {
    SceneObject o = *this;
    o.world_T_object = Transformf(Eigen::Quaternionf(Eigen::AngleAxisf(yaw_rad, Eigen::Vector3f::UnitZ())),
                                  Eigen::Vector3f(x, y, z));
    return o;
  }
  /// Throws ConfigError for a label outside the scene range or a broken mesh.
  void validate() const {
    if (!is_scene_label(label))
      throw ConfigError("SceneObject::label", "a scene label in [128, 254] (see render/labels.hpp)");
    for (Eigen::Index t = 0; t < mesh.triangles.cols(); ++t)
      for (int k = 0; k < 3; ++k)
        if (mesh.triangles(k, t) < 0 || mesh.triangles(k, t) >= mesh.vertices.cols())
          throw ConfigError("SceneObject::mesh", "triangle indices within the vertex count");
  }
};

/// A set of scene objects.
struct Scene {
  std::vector<SceneObject> objects;
  Scene& add(SceneObject o) {
    objects.push_back(std::move(o));
    return *this;
  }
  Scene& add(const Scene& s) {
    objects.insert(objects.end(), s.objects.begin(), s.objects.end());
    return *this;
  }
  [[nodiscard]] std::size_t size() const noexcept { return objects.size(); }
  [[nodiscard]] Eigen::Index triangle_count() const noexcept {
    Eigen::Index n = 0;
    for (const auto& o : objects) n += o.mesh.triangle_count();
    return n;
  }
};

namespace detail {

inline int add_vertex(TriangleMeshf& m, const Eigen::Vector3f& p) {
  const auto n = m.vertices.cols();
  m.vertices.conservativeResize(3, n + 1);
  m.vertices.col(n) = p;
  return int(n);
}
/// Appends triangle (a, b, c) wound so that its normal points along `outward`.
inline void add_triangle_facing(TriangleMeshf& m, int a, int b, int c, const Eigen::Vector3f& outward) {
  const Eigen::Vector3f n = (m.vertices.col(b) - m.vertices.col(a)).cross(m.vertices.col(c) - m.vertices.col(a));
  if (n.dot(outward) < 0) std::swap(b, c);
  const auto t = m.triangles.cols();
  m.triangles.conservativeResize(3, t + 1);
  m.triangles.col(t) << a, b, c;
}
/// A quad with its own four vertices (so shading has a crease at its border).
inline void add_quad(TriangleMeshf& m, const Eigen::Vector3f& p0, const Eigen::Vector3f& p1,
                     const Eigen::Vector3f& p2, const Eigen::Vector3f& p3, const Eigen::Vector3f& outward) {
  const int a = add_vertex(m, p0), b = add_vertex(m, p1), c = add_vertex(m, p2), d = add_vertex(m, p3);
  add_triangle_facing(m, a, b, c, outward);
  add_triangle_facing(m, a, c, d, outward);
}
/// Appends an axis-aligned box [lo, hi] (24 vertices, 12 triangles).
inline void add_box(TriangleMeshf& m, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  auto P = [&](int x, int y, int z) { return Eigen::Vector3f(x ? hi.x() : lo.x(), y ? hi.y() : lo.y(), z ? hi.z() : lo.z()); };
  add_quad(m, P(1, 0, 0), P(1, 1, 0), P(1, 1, 1), P(1, 0, 1), Eigen::Vector3f::UnitX());
  add_quad(m, P(0, 0, 0), P(0, 0, 1), P(0, 1, 1), P(0, 1, 0), -Eigen::Vector3f::UnitX());
  add_quad(m, P(0, 1, 0), P(0, 1, 1), P(1, 1, 1), P(1, 1, 0), Eigen::Vector3f::UnitY());
  add_quad(m, P(0, 0, 0), P(1, 0, 0), P(1, 0, 1), P(0, 0, 1), -Eigen::Vector3f::UnitY());
  add_quad(m, P(0, 0, 1), P(1, 0, 1), P(1, 1, 1), P(0, 1, 1), Eigen::Vector3f::UnitZ());
  add_quad(m, P(0, 0, 0), P(0, 1, 0), P(1, 1, 0), P(1, 0, 0), -Eigen::Vector3f::UnitZ());
}
/// Appends a closed cylinder along z from z0 to z1 around (cx, cy): smooth side, flat caps.
inline void add_cylinder(TriangleMeshf& m, float cx, float cy, float radius, float z0, float z1, int segments) {
  const int base = int(m.vertices.cols());
  for (int i = 0; i < segments; ++i) {
    const float a = 2.0f * float(M_PI) * float(i) / float(segments);
    const float x = cx + radius * std::cos(a), y = cy + radius * std::sin(a);
    add_vertex(m, {x, y, z0});
    add_vertex(m, {x, y, z1});
  }
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    const float a = 2.0f * float(M_PI) * (float(i) + 0.5f) / float(segments);
    const Eigen::Vector3f out(std::cos(a), std::sin(a), 0);
    add_triangle_facing(m, base + 2 * i, base + 2 * j, base + 2 * j + 1, out);
    add_triangle_facing(m, base + 2 * i, base + 2 * j + 1, base + 2 * i + 1, out);
  }
  for (int cap = 0; cap < 2; ++cap) {
    const float z = cap ? z1 : z0;
    const Eigen::Vector3f out(0, 0, cap ? 1.0f : -1.0f);
    const int c = add_vertex(m, {cx, cy, z});
    const int ring = int(m.vertices.cols());
    for (int i = 0; i < segments; ++i) {
      const float a = 2.0f * float(M_PI) * float(i) / float(segments);
      add_vertex(m, {cx + radius * std::cos(a), cy + radius * std::sin(a), z});
    }
    for (int i = 0; i < segments; ++i) add_triangle_facing(m, c, ring + i, ring + (i + 1) % segments, out);
  }
}

inline void check_positive(float v, const char* field) {
  if (!(v > 0) || !std::isfinite(v)) throw ConfigError(field, "a positive size in metres");
}

}  // namespace detail

/// A finite floor quad `size_x` x `size_y` (metres) centred at (cx, cy), z = 0, facing up.
[[nodiscard]] inline SceneObject make_floor(float size_x, float size_y, float cx = 0, float cy = 0,
                                            Rgb8 color = {150, 128, 100}) {
  detail::check_positive(size_x, "make_floor size_x");
  detail::check_positive(size_y, "make_floor size_y");
  SceneObject o;
  const float hx = size_x / 2, hy = size_y / 2;
  detail::add_quad(o.mesh, {cx - hx, cy - hy, 0}, {cx + hx, cy - hy, 0}, {cx + hx, cy + hy, 0}, {cx - hx, cy + hy, 0},
                   Eigen::Vector3f::UnitZ());
  o.label = label_of(SceneClass::floor);
  o.color = color;
  return o;
}

/// A box of size (x, y, z) metres centred on the origin in x, y, standing on z = 0.
[[nodiscard]] inline SceneObject make_box(const Eigen::Vector3f& size, Rgb8 color, std::uint8_t label = label_of(SceneClass::other)) {
  detail::check_positive(size.x(), "make_box size.x");
  detail::check_positive(size.y(), "make_box size.y");
  detail::check_positive(size.z(), "make_box size.z");
  SceneObject o;
  detail::add_box(o.mesh, {-size.x() / 2, -size.y() / 2, 0}, {size.x() / 2, size.y() / 2, size.z()});
  o.color = color;
  o.label = label;
  return o;
}

/// A closed cylinder (radius, height metres) on its axis z, standing on z = 0.
[[nodiscard]] inline SceneObject make_cylinder(float radius, float height, Rgb8 color,
                                               std::uint8_t label = label_of(SceneClass::other), int segments = 24) {
  detail::check_positive(radius, "make_cylinder radius");
  detail::check_positive(height, "make_cylinder height");
  if (segments < 3) throw ConfigError("make_cylinder segments", "at least 3");
  SceneObject o;
  detail::add_cylinder(o.mesh, 0, 0, radius, 0, height, segments);
  o.color = color;
  o.label = label;
  return o;
}

/// A table: top of `size` (x, y) at `height` (metres), 4 cm thick, four legs.
[[nodiscard]] inline SceneObject make_table(float size_x = 1.2f, float size_y = 0.8f, float height = 0.75f,
                                            Rgb8 color = {130, 90, 55}) {
  detail::check_positive(size_x, "make_table size_x");
  detail::check_positive(size_y, "make_table size_y");
  if (!(height > 0.05f)) throw ConfigError("make_table height", "more than 0.05 m");
  SceneObject o;
  const float hx = size_x / 2, hy = size_y / 2, leg = 0.05f;
  detail::add_box(o.mesh, {-hx, -hy, height - 0.04f}, {hx, hy, height});
  for (int i = 0; i < 4; ++i) {
    const float x = (i & 1) ? hx - leg - 0.03f : -hx + 0.03f, y = (i & 2) ? hy - leg - 0.03f : -hy + 0.03f;
    detail::add_box(o.mesh, {x, y, 0}, {x + leg, y + leg, height - 0.04f});
  }
  o.color = color;
  o.label = label_of(SceneClass::table);
  return o;
}

/// A chair facing +x: seat 45x45 cm at 45 cm, backrest to 90 cm on the -x side, four legs.
[[nodiscard]] inline SceneObject make_chair(Rgb8 color = {110, 70, 45}, float seat_height = 0.45f) {
  if (!(seat_height > 0.1f)) throw ConfigError("make_chair seat_height", "more than 0.1 m");
  SceneObject o;
  const float h = 0.225f, leg = 0.04f;
  detail::add_box(o.mesh, {-h, -h, seat_height - 0.05f}, {h, h, seat_height});
  detail::add_box(o.mesh, {-h, -h, seat_height}, {-h + 0.05f, h, seat_height + 0.45f});
  for (int i = 0; i < 4; ++i) {
    const float x = (i & 1) ? h - leg : -h, y = (i & 2) ? h - leg : -h;
    detail::add_box(o.mesh, {x, y, 0}, {x + leg, y + leg, seat_height - 0.05f});
  }
  o.color = color;
  o.label = label_of(SceneClass::chair);
  return o;
}

/// A cupboard (closed box) of the given size, metres.
[[nodiscard]] inline SceneObject make_cupboard(float size_x = 0.5f, float size_y = 1.0f, float height = 1.9f,
                                               Rgb8 color = {200, 190, 170}) {
  auto o = make_box({size_x, size_y, height}, color, label_of(SceneClass::cupboard));
  return o;
}

/// A bed along x: frame, mattress and pillow (metres).
[[nodiscard]] inline SceneObject make_bed(float length = 2.0f, float width = 0.9f, Rgb8 color = {180, 180, 200}) {
  detail::check_positive(length, "make_bed length");
  detail::check_positive(width, "make_bed width");
  SceneObject o;
  const float hx = length / 2, hy = width / 2;
  detail::add_box(o.mesh, {-hx, -hy, 0}, {hx, hy, 0.30f});
  detail::add_box(o.mesh, {-hx + 0.02f, -hy + 0.02f, 0.30f}, {hx - 0.02f, hy - 0.02f, 0.50f});
  detail::add_box(o.mesh, {hx - 0.45f, -hy + 0.15f, 0.50f}, {hx - 0.1f, hy - 0.15f, 0.60f});
  detail::add_box(o.mesh, {hx - 0.05f, -hy, 0}, {hx, hy, 0.9f});  // headboard
  o.color = color;
  o.label = label_of(SceneClass::bed);
  return o;
}

/// A cup: 4 cm radius, 10 cm high.
[[nodiscard]] inline SceneObject make_cup(Rgb8 color = {230, 230, 235}) {
  return make_cylinder(0.04f, 0.10f, color, label_of(SceneClass::cup), 16);
}
/// A pill box: 3 cm radius, 7 cm high.
[[nodiscard]] inline SceneObject make_pillbox(Rgb8 color = {220, 60, 50}) {
  return make_cylinder(0.03f, 0.07f, color, label_of(SceneClass::pillbox), 16);
}

/// A room `size_x` x `size_y` x `height` metres with its floor centred at
/// (cx, cy): floor plus four walls facing inwards (open box).
[[nodiscard]] inline Scene make_room(float size_x = 6.0f, float size_y = 5.0f, float height = 2.6f, float cx = 0,
                                     float cy = 0, Rgb8 wall_color = {215, 210, 195}) {
  detail::check_positive(height, "make_room height");
  Scene s;
  s.add(make_floor(size_x, size_y, cx, cy));
  const float x0 = cx - size_x / 2, x1 = cx + size_x / 2, y0 = cy - size_y / 2, y1 = cy + size_y / 2;
  auto wall = [&](Eigen::Vector3f a, Eigen::Vector3f b, Eigen::Vector3f inward) {
    SceneObject w;
    detail::add_quad(w.mesh, a, b, b + Eigen::Vector3f(0, 0, height), a + Eigen::Vector3f(0, 0, height), inward);
    w.label = label_of(SceneClass::wall);
    w.color = wall_color;
    s.add(std::move(w));
  };
  wall({x0, y0, 0}, {x1, y0, 0}, Eigen::Vector3f::UnitY());
  wall({x1, y0, 0}, {x1, y1, 0}, -Eigen::Vector3f::UnitX());
  wall({x1, y1, 0}, {x0, y1, 0}, -Eigen::Vector3f::UnitY());
  wall({x0, y1, 0}, {x0, y0, 0}, Eigen::Vector3f::UnitX());
  return s;
}

/// A furnished living room 6 x 5 m for demos and tests: the camera's natural
/// place is near the origin looking along +x; the free floor in front of it
/// (x in [1, 3.5], y in [-1, 1]) is for persons. Table and chair at y ~ 1.5,
/// a bed at y ~ -1.9, a cupboard against the far wall.
[[nodiscard]] inline Scene make_living_room() {
  Scene s = make_room(6.0f, 5.0f, 2.6f, 2.0f, 0.0f);
  s.add(make_table(1.2f, 0.8f, 0.75f).place(3.6f, 1.5f));
  s.add(make_chair().place(2.8f, 1.5f));
  s.add(make_cup().place(3.4f, 1.4f, 0.0f, 0.75f));
  s.add(make_pillbox().place(3.8f, 1.6f, 0.0f, 0.75f));
  s.add(make_cupboard(0.5f, 1.0f, 1.9f).place(4.7f, 0.0f));
  s.add(make_bed(2.0f, 0.9f).place(3.5f, -1.9f));
  return s;
}

}  // namespace hamon::render
