// Rasteriser and renderer correctness: depth, fill rule, silhouettes,
// occlusion, clipping, labels, joints, colours, bad input.
#include <algorithm>
#include <set>

#include "render_fixtures.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::render;
using hamon::render::rtest::camera_at_origin;
using hamon::render::rtest::camera_facing_quad;

namespace {

int count_nonzero(const Mask& m) { return int(std::count_if(m.pixels().begin(), m.pixels().end(), [](auto v) { return v != 0; })); }
int count_label(const LabelImage& l, std::uint8_t x) { return int(std::count(l.pixels().begin(), l.pixels().end(), x)); }

// Area of the convex hull of 2D points (monotone chain).
double hull_area(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](auto& a, auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  double a = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const auto& u = h[i];
    const auto& v = h[(i + 1) % h.size()];
    a += u.x() * v.y() - u.y() * v.x();
  }
  return std::abs(a) / 2;
}

}  // namespace

TEST_CASE("render: a plane facing the camera gives its depth at every pixel") {
  RenderOptions opt;
  Renderer r(opt);
  RenderScene s;
  s.scene.add(camera_facing_quad(2.0f, 5.0f, 5.0f));
  const auto out = r.render(s, camera_at_origin());
  for (int v = 0; v < out.depth_mm.height(); ++v)
    for (int u = 0; u < out.depth_mm.width(); ++u) {
      REQUIRE(out.depth_mm(u, v) == 2000);
      REQUIRE(out.depth_m(u, v) == doctest::Approx(2.0f).epsilon(1e-6));
      REQUIRE(out.labels(u, v) == label_of(SceneClass::wall));
      REQUIRE(out.person(u, v) == 0);
    }
  CHECK(count_nonzero(out.mask) == 0);
  // Normals face the camera.
  CHECK(out.normals(160, 120).z() == doctest::Approx(-1.0f));
}

TEST_CASE("render: depth is perspective-correct on a tilted plane") {
  Renderer r;
  RenderScene s;
  // A plane through (0, 0, 3) tilted 50 degrees about the camera's y axis.
  SceneObject o = camera_facing_quad(0.0f, 8.0f, 8.0f);
  o.world_T_object = Transformf(Eigen::Quaternionf(Eigen::AngleAxisf(0.87f, Eigen::Vector3f::UnitY())), {0, 0, 3});
  s.scene.add(o);
  const auto out = r.render(s, camera_at_origin());
  const Eigen::Vector3d n = (o.world_T_object.rotation.cast<double>() * Eigen::Vector3d::UnitZ());
  const auto& K = out.intrinsics;
  double worst = 0;
  for (int v = 0; v < K.height; v += 3)
    for (int u = 0; u < K.width; u += 3) {
      const Eigen::Vector3d ray((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      const double z = n.dot(Eigen::Vector3d(0, 0, 3)) / n.dot(ray);  // ray with unit z
      if (z <= 0.05 || z > 20) continue;
      const Eigen::Vector3d local = o.world_T_object.rotation.cast<double>().conjugate() * (z * ray - Eigen::Vector3d(0, 0, 3));
      if (std::abs(local.x()) > 7.9 || std::abs(local.y()) > 7.9) continue;
      REQUIRE(out.depth_m(u, v) > 0);
      worst = std::max(worst, std::abs(out.depth_m(u, v) - z) / z);
    }
  CHECK(worst < 1e-5);  // exact to float precision (depth from the triangle's plane)
}

TEST_CASE("render: top-left fill rule covers a tiled square exactly once, without gaps") {
  // Pixel centres at integer coordinates: a square from u = 10 to 30 has
  // 20 columns (its left edge is in, its right edge out), tiled by 2 x 8 x 8
  // triangles whose shared edges run through pixel centres.
  RenderOptions opt;
  opt.intrinsics = {100, 100, 0, 0, 64, 64};
  Renderer r(opt);
  SceneObject o;
  const int n = 8;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) render::detail::add_vertex(o.mesh, {0.1f + 0.2f * i / n, 0.1f + 0.2f * j / n, 1.0f});
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j, b = (i + 1) * (n + 1) + j, c = b + 1, d = a + 1;
      render::detail::add_triangle_facing(o.mesh, a, b, c, -Eigen::Vector3f::UnitZ());
      render::detail::add_triangle_facing(o.mesh, a, c, d, -Eigen::Vector3f::UnitZ());
    }
  o.label = 200;
  RenderScene s;
  s.scene.add(o);
  const auto out = r.render(s, camera_at_origin());
  CHECK(count_label(out.labels, 200) == 400);
  for (int v = 0; v < 64; ++v)
    for (int u = 0; u < 64; ++u) REQUIRE((out.labels(u, v) == 200) == (u >= 10 && u < 30 && v >= 10 && v < 30));
}

TEST_CASE("render: a rotated cube's silhouette matches its analytic projection") {
  Renderer r;
  for (float z : {1.5f, 3.0f}) {
    SceneObject cube = make_box({0.5f, 0.5f, 0.5f}, {100, 150, 200}, 140);
    cube.mesh.vertices.row(2).array() -= 0.25f;  // centre the box on its origin
    const Eigen::Quaternionf q = Eigen::AngleAxisf(0.6f, Eigen::Vector3f::UnitY()) * Eigen::AngleAxisf(0.4f, Eigen::Vector3f::UnitX());
    cube.world_T_object = Transformf(q, {0.1f, -0.05f, z});
    RenderScene s;
    s.scene.add(cube);
    const auto out = r.render(s, camera_at_origin());
    std::vector<Eigen::Vector2d> pts;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3f c(i & 1 ? 0.25f : -0.25f, i & 2 ? 0.25f : -0.25f, i & 4 ? 0.25f : -0.25f);
      pts.push_back(out.intrinsics.project<double>((cube.world_T_object * c).cast<double>()));
    }
    const double area = hull_area(pts);
    const int count = count_label(out.labels, 140);
    CAPTURE(z);
    CHECK(std::abs(count - area) / area < 0.01);
    // Back-face culling loses nothing on a closed mesh: two-sided drawing gives the same image.
    s.scene.objects[0].two_sided = true;
    const auto both = r.render(s, camera_at_origin());
    CHECK(both.depth_mm.pixels() == out.depth_mm.pixels());
    CHECK(both.labels.pixels() == out.labels.pixels());
  }
}

TEST_CASE("render: nearer surfaces occlude farther ones whatever the drawing order") {
  Renderer r;
  SceneObject near_box = make_box({0.4f, 0.4f, 0.4f}, {255, 0, 0}, 150).place(0.0f, 0.0f, 0.0f, 1.8f);
  SceneObject far_box = make_box({1.0f, 1.0f, 0.4f}, {0, 0, 255}, 151).place(0.0f, 0.0f, 0.0f, 3.0f);
  RenderScene a, b;
  a.scene.add(near_box).add(far_box);
  b.scene.add(far_box).add(near_box);
  const auto ra = r.render(a, camera_at_origin()), rb = r.render(b, camera_at_origin());
  CHECK(ra.labels.pixels() == rb.labels.pixels());
  CHECK(ra.depth_mm.pixels() == rb.depth_mm.pixels());
  CHECK(ra.labels(160, 120) == 150);
  CHECK(ra.depth_mm(160, 120) == 1800);
  // Outside the near box (half-width 29 px at 1.8 m), inside the far one (44 px at 3 m).
  CHECK(ra.labels(160 + 36, 120) == 151);
  CHECK(ra.depth_mm(160 + 36, 120) == 3000);
  CHECK(ra.color(160, 120).r > ra.color(160, 120).b);
}

TEST_CASE("render: the floor is clipped at the near plane and its depth is exact") {
  Renderer r;
  RenderScene s;
  s.scene.add(make_floor(40.0f, 40.0f));  // vertices far behind and beside the camera
  const Transformd T = rtest::robot_camera();
  const auto out = r.render(s, T);
  const auto& K = out.intrinsics;
  const Eigen::Vector4f plane = out.floor_plane_cam;
  CHECK(plane[3] == doctest::Approx(1.3f));
  int checked = 0;
  double worst = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3f ray(float((u - K.cx) / K.fx), float((v - K.cy) / K.fy), 1.0f);
      const float den = plane.head<3>().dot(ray);
      const float z = den < 0 ? -plane[3] / den : -1.0f;
      if (z > 0.2f && z < 15.0f) {
        REQUIRE(out.labels(u, v) == label_of(SceneClass::floor));
        worst = std::max(worst, double(std::abs(out.depth_m(u, v) - z) / z));
        ++checked;
      } else if (z < 0 || z > 25.0f) {
        REQUIRE(out.labels(u, v) == kBackgroundLabel);
      }
    }
  CHECK(checked > 20000);
  CHECK(worst < 1e-5);
}

TEST_CASE("render: a tessellated floor through the near plane has no cracks") {
  // Cells are clipped at the near plane and the guard band next to cells
  // that are not; every pixel on the floor must still be covered.
  SceneObject floor;
  const int n = 60;
  const float size = 30.0f, cell = size / n;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) render::detail::add_vertex(floor.mesh, {-size / 2 + cell * i, -size / 2 + cell * j, 0.0f});
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j, b = (i + 1) * (n + 1) + j, c = b + 1, d = a + 1;
      render::detail::add_triangle_facing(floor.mesh, a, b, c, Eigen::Vector3f::UnitZ());
      render::detail::add_triangle_facing(floor.mesh, a, c, d, Eigen::Vector3f::UnitZ());
    }
  floor.label = label_of(SceneClass::floor);
  RenderScene s;
  s.scene.add(floor);
  CameraPlacement cam;
  cam.position_xy = {0.13, -0.07};
  cam.height_m = 0.3;  // low, steep: many cells cross the near plane and the guard band
  cam.tilt_rad = 0.9;
  cam.yaw_rad = 0.3;
  const auto out = Renderer().render(s, cam.world_T_camera());
  const auto& K = out.intrinsics;
  int holes = 0, floor_px = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3f ray(float((u - K.cx) / K.fx), float((v - K.cy) / K.fy), 1.0f);
      const float den = out.floor_plane_cam.head<3>().dot(ray);
      if (!(den < 0)) continue;
      const float z = -out.floor_plane_cam[3] / den;
      const Eigen::Vector3d w = cam.world_T_camera() * (z * ray).cast<double>();
      if (z > 20.0f || std::abs(w.x()) > size / 2 - 0.01 || std::abs(w.y()) > size / 2 - 0.01) continue;
      ++floor_px;
      holes += out.labels(u, v) != label_of(SceneClass::floor);
    }
  CHECK(floor_px > 50000);
  CHECK(holes == 0);
}

TEST_CASE("render: a stick person shows every part label and the subject mask") {
  const StickFigure fig;
  const auto scene = rtest::person_in_room(fig);
  Renderer r;
  const auto out = r.render(scene, rtest::robot_camera());
  std::set<int> parts;
  int subject = 0;
  for (std::size_t i = 0; i < out.labels.size(); ++i) {
    const auto l = out.labels.data()[i];
    REQUIRE((is_part_label(l) || is_scene_label(l) || l == kBackgroundLabel));
    if (is_part_label(l)) {
      parts.insert(part_of_label(l));
      REQUIRE(out.person.data()[i] == 1);
      REQUIRE(out.mask.data()[i] == 255);
      ++subject;
    } else {
      REQUIRE(out.mask.data()[i] == 0);
    }
  }
  CHECK(parts.size() == StickFigure::kParts);
  CHECK(count_nonzero(out.mask) == subject);
  // A 1.75 m person at 2.5 m fills roughly 0.5 m x 1.75 m x (262.5 / 2.5)^2 ~ 9600 px at QVGA.
  CHECK(subject > 4000);
  CHECK(subject < 15000);
}

TEST_CASE("render: the rasteriser agrees with a brute-force ray caster") {
  // Reference: per pixel centre, the nearest ray-triangle hit (Moller-Trumbore)
  // over every triangle of the person and the room.
  const StickFigure fig;
  StickPose q;
  q.shoulder_abd_rad = {0.4, 0.2};
  q.hip_flex_rad = {0.3, -0.2};
  q.knee_flex_rad = {0.4, 0.0};
  const auto scene = rtest::person_in_room(fig, q);
  RenderOptions opt;
  opt.intrinsics = Intrinsics::kinect_qvga().scaled(0.25);  // 80 x 60
  const Transformd T = rtest::robot_camera();
  const auto out = Renderer(opt).render(scene, T);
  const Transformd cTw = T.inverse();
  struct Tri {
    Eigen::Vector3d a, b, c;
    std::uint8_t label;
  };
  std::vector<Tri> tris;
  const auto& body = scene.persons[0].body;
  for (Eigen::Index k = 0; k < body.mesh.triangle_count(); ++k) {
    const int i0 = body.mesh.triangles(0, k), i1 = body.mesh.triangles(1, k), i2 = body.mesh.triangles(2, k);
    const int p = body.vertex_part[i1] == body.vertex_part[i2] ? body.vertex_part[i1] : body.vertex_part[i0];
    tris.push_back({cTw * body.mesh.vertices.col(i0).cast<double>(), cTw * body.mesh.vertices.col(i1).cast<double>(),
                    cTw * body.mesh.vertices.col(i2).cast<double>(), part_label(p)});
  }
  for (const auto& o : scene.scene.objects)
    for (Eigen::Index k = 0; k < o.mesh.triangle_count(); ++k) {
      auto P = [&](int c) { return cTw * (o.world_T_object * o.mesh.vertices.col(o.mesh.triangles(c, k)).eval()).cast<double>(); };
      tris.push_back({P(0), P(1), P(2), o.label});
    }
  const auto& K = opt.intrinsics;
  int agree = 0, both = 0, total = 0;
  double worst_rel = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      double best = 1e9;
      std::uint8_t label = 0;
      for (const auto& t : tris) {
        const Eigen::Vector3d e1 = t.b - t.a, e2 = t.c - t.a, p = d.cross(e2);
        const double det = e1.dot(p);
        if (std::abs(det) < 1e-12) continue;
        const Eigen::Vector3d s0 = -t.a;
        const double bu = s0.dot(p) / det;
        const Eigen::Vector3d qv = s0.cross(e1);
        const double bv = d.dot(qv) / det, z = e2.dot(qv) / det;  // z: ray parameter = depth (d.z = 1)
        if (bu < 0 || bv < 0 || bu + bv > 1 || z < 0.05 || z >= best) continue;
        best = z;
        label = t.label;
      }
      ++total;
      agree += label == out.labels(u, v);
      if (label && out.labels(u, v) == label) {
        ++both;
        worst_rel = std::max(worst_rel, std::abs(best - out.depth_m(u, v)) / best);
      }
    }
  MESSAGE("labels agree on " << agree << " of " << total << " pixels; worst relative depth difference " << worst_rel);
  // Only pixel centres within 1/256 px of an edge may differ.
  CHECK(agree >= total - 3);
  CHECK(both > total / 2);
  // Depth comes from each triangle's 3D plane: exact to float precision.
  CHECK(worst_rel < 1e-5);
}

TEST_CASE("render: ground-truth joints are in camera coordinates and project onto their parts") {
  const StickFigure fig;
  StickPose q;
  q.shoulder_abd_rad = {0.5, 0.5};  // arms away from the torso so hands and elbows are visible
  const auto scene = rtest::person_in_room(fig, q);
  Renderer r;
  const Transformd T = rtest::robot_camera();
  const auto out = r.render(scene, T);
  const Skeleton j = out.subject_joints();
  REQUIRE(j.known_count() == kJointCount);
  // Camera coordinates: the same points as the world joints, moved by camera_T_world.
  const Eigen::Vector3d head_w = scene.persons[0].body.joints[Joint::head].template cast<double>();
  CHECK((j[Joint::head].cast<double>() - T.inverse() * head_w).norm() < 1e-5);
  CHECK(j[Joint::head].z() == doctest::Approx(2.5).epsilon(0.05));
  CHECK(j[Joint::head].y() < j[Joint::left_foot].y());  // y down
  using P = StickFigure::Part;
  const std::vector<std::pair<Joint, std::set<int>>> expect = {
      {Joint::head, {P::head}},
      {Joint::neck, {P::head, P::torso}},
      {Joint::torso, {P::torso}},
      {Joint::left_shoulder, {P::torso, P::left_upper_arm}},
      {Joint::left_elbow, {P::left_upper_arm, P::left_forearm}},
      {Joint::left_hand, {P::left_forearm}},
      {Joint::right_shoulder, {P::torso, P::right_upper_arm}},
      {Joint::right_elbow, {P::right_upper_arm, P::right_forearm}},
      {Joint::right_hand, {P::right_forearm}},
      {Joint::left_hip, {P::torso, P::left_thigh}},
      {Joint::left_knee, {P::left_thigh, P::left_shin}},
      {Joint::left_foot, {P::left_shin}},
      {Joint::right_hip, {P::torso, P::right_thigh}},
      {Joint::right_knee, {P::right_thigh, P::right_shin}},
      {Joint::right_foot, {P::right_shin}},
  };
  for (const auto& [joint, parts] : expect) {
    const std::string_view name = joint_name(joint);  // CAPTURE is a lambda: clang 14 cannot capture a structured binding
    CAPTURE(name);
    const Eigen::Vector2f uv = out.intrinsics.template project<float>(j[joint]);
    const int u = int(std::lround(uv.x())), v = int(std::lround(uv.y()));
    REQUIRE(out.labels.contains(u, v));
    CHECK(parts.count(part_of_label(out.labels(u, v))) == 1);
    // The joint lies inside the body, behind its visible surface.
    const float surf = out.depth_m(u, v);
    CHECK(surf < j[joint].z());
    CHECK(surf > j[joint].z() - 0.2f);
  }
}

TEST_CASE("render: clothing colours, Lambert shading and the lighting gain") {
  const StickFigure fig;
  RenderScene scene = rtest::person_in_room(fig);
  Outfit o;
  o.top = {200, 30, 30};
  o.bottom = {30, 30, 200};
  scene.persons[0].palette = PartPalette::from_outfit(StickFigure::roles(), o);
  RenderOptions opt;
  Renderer r(opt);
  const auto out = r.render(scene, rtest::robot_camera());
  opt.lighting.gain = 0.5f;
  const auto dark = Renderer(opt).render(scene, rtest::robot_camera());
  double torso_r = 0, torso_b = 0, thigh_b = 0, thigh_r = 0, lum = 0, lum_dark = 0;
  int nt = 0, nl = 0;
  for (std::size_t i = 0; i < out.labels.size(); ++i) {
    const auto c = out.color.data()[i];
    if (out.labels.data()[i] == part_label(StickFigure::torso)) torso_r += c.r, torso_b += c.b, ++nt;
    if (out.labels.data()[i] == part_label(StickFigure::left_thigh)) thigh_r += c.r, thigh_b += c.b, ++nl;
    if (out.mask.data()[i]) {
      lum += c.r + c.g + c.b;
      const auto d = dark.color.data()[i];
      lum_dark += d.r + d.g + d.b;
    }
  }
  REQUIRE(nt > 0);
  REQUIRE(nl > 0);
  CHECK(torso_r > 3 * torso_b);
  CHECK(thigh_b > 3 * thigh_r);
  CHECK(lum_dark / lum == doctest::Approx(0.5).epsilon(0.03));
  // Shading varies over the curved torso (not a flat fill).
  std::set<int> shades;
  for (std::size_t i = 0; i < out.labels.size(); ++i)
    if (out.labels.data()[i] == part_label(StickFigure::torso)) shades.insert(out.color.data()[i].r);
  CHECK(shades.size() > 10);
}

TEST_CASE("render: camera placement and floor plane") {
  CameraPlacement c;
  c.position_xy = {1.0, 2.0};
  c.height_m = 1.25;
  c.look_at_point = Eigen::Vector3d(3.0, 2.0, 0.9);
  const Transformd T = c.world_T_camera();
  const Eigen::Vector3d p = T.inverse() * *c.look_at_point;
  CHECK(p.x() == doctest::Approx(0.0).epsilon(1e-9));
  CHECK(p.y() == doctest::Approx(0.0).epsilon(1e-9));
  CHECK(p.z() > 0);
  // Image "down" is world down-ish, "right" is world -y when looking along +x.
  CHECK((T.rotation * Eigen::Vector3d::UnitY()).z() < 0);
  CHECK((T.rotation * Eigen::Vector3d::UnitX()).y() == doctest::Approx(-1.0).epsilon(1e-6));
  const Eigen::Vector4f pl = floor_plane_in_camera(T);
  CHECK(pl[3] == doctest::Approx(1.25f));
  // A world floor point is on the plane in camera coordinates.
  const Eigen::Vector3f f = (T.inverse() * Eigen::Vector3d(2.0, 1.0, 0.0)).cast<float>();
  CHECK(pl.head<3>().dot(f) + pl[3] == doctest::Approx(0.0f).epsilon(1e-5));
  CameraPlacement bad;
  bad.height_m = -1;
  CHECK_THROWS_AS((void)bad.world_T_camera(), ConfigError);
  CHECK_THROWS_AS((void)look_at({0, 0, 1}, {0, 0, 0}), ConfigError);
}

TEST_CASE("render: scene meshes are closed and wound outwards") {
  // Signed volume of a closed mesh with outward (CCW) triangles is positive
  // and equals the solid's volume.
  auto volume = [](const TriangleMeshf& m) {
    double v = 0;
    for (Eigen::Index t = 0; t < m.triangle_count(); ++t) {
      const Eigen::Vector3d a = m.vertices.col(m.triangles(0, t)).cast<double>(), b = m.vertices.col(m.triangles(1, t)).cast<double>(),
                            c = m.vertices.col(m.triangles(2, t)).cast<double>();
      v += a.dot(b.cross(c)) / 6.0;
    }
    return v;
  };
  CHECK(volume(make_box({1.0f, 2.0f, 0.5f}, {}, 130).mesh) == doctest::Approx(1.0));
  CHECK(volume(make_cylinder(0.5f, 1.0f, {}, 130, 64).mesh) == doctest::Approx(M_PI * 0.25).epsilon(0.01));
  CHECK(volume(make_cup().mesh) > 0);
  CHECK(volume(make_table().mesh) > 0);
  const StickFigure fig;
  const auto body = fig.pose({});
  CHECK(volume(body.mesh) > 0.02);  // ~60 litres for a 1.75 m figure, overlaps counted twice
  CHECK(volume(body.mesh) < 0.2);
  // Every stick-figure part touches the floor only through the shins.
  const auto [lo, hi] = body.mesh.bounds();
  CHECK(lo.z() == doctest::Approx(0.0f).epsilon(1e-4));
  CHECK(hi.z() == doctest::Approx(1.75f).epsilon(0.03));
}

TEST_CASE("render: bad input gives clear errors") {
  Renderer r;
  RenderScene s;
  const StickFigure fig;
  s.persons.push_back({fig.pose({}), PartPalette::uniform(3, {1, 2, 3})});
  CHECK_THROWS_AS((void)r.render(s, rtest::robot_camera()), InputError);
  s.persons[0].palette = PartPalette::uniform(StickFigure::kParts, {1, 2, 3});
  s.persons[0].body.vertex_part.pop_back();
  CHECK_THROWS_AS((void)r.render(s, rtest::robot_camera()), InputError);
  RenderScene o;
  o.scene.add(make_box({1, 1, 1}, {}, 7));  // a part label, not a scene label
  CHECK_THROWS_AS((void)r.render(o, rtest::robot_camera()), ConfigError);
  RenderOptions bad;
  bad.raster.near_m = 0;
  CHECK_THROWS_AS(Renderer{bad}, ConfigError);
  bad = {};
  bad.lighting.gain = 0;
  CHECK_THROWS_AS(Renderer{bad}, ConfigError);
  CHECK_THROWS_AS((void)make_box({0, 1, 1}, {}), ConfigError);
  CHECK_THROWS_AS((void)StickFigure(StickFigureOptions{0.1}), ConfigError);
}
