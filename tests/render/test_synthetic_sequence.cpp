// SyntheticSequence: determinism, random access, ground truth consistency,
// occluders, a second person, bad options.
#include <algorithm>

#include "render_fixtures.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::render;

namespace {

SequenceOptions small_options() {
  SequenceOptions o;
  o.frames = 6;
  o.fps = 10;
  o.seed = 11;
  o.camera.height_m = 1.3;
  o.camera.tilt_rad = 0.25;
  return o;
}

void check_same(const SyntheticFrame& a, const SyntheticFrame& b) {
  CHECK(a.index == b.index);
  CHECK(a.timestamp_s == b.timestamp_s);
  CHECK(a.depth_mm.pixels() == b.depth_mm.pixels());
  CHECK(a.depth_clean_mm.pixels() == b.depth_clean_mm.pixels());
  CHECK(a.labels.pixels() == b.labels.pixels());
  CHECK(a.mask.pixels() == b.mask.pixels());
  CHECK(a.color.pixels() == b.color.pixels());
  CHECK(a.joints_cam.matrix() == b.joints_cam.matrix());
  CHECK(a.world_T_camera.matrix() == b.world_T_camera.matrix());
}

int count(const Mask& m) { return int(std::count_if(m.pixels().begin(), m.pixels().end(), [](auto v) { return v != 0; })); }

}  // namespace

TEST_CASE("sequence: frame(i) equals the i-th next() and two runs are identical") {
  const StickFigure fig;
  const auto motion = stick_walk_line(fig, {3.0, 1.0}, -M_PI / 2, 1.0);
  SyntheticSequence a(motion, small_options()), b(motion, small_options());
  REQUIRE(a.size() == 6);
  std::size_t i = 0;
  while (auto f = a.next()) {
    check_same(*f, b.frame(i));
    ++i;
  }
  CHECK(i == 6);
  CHECK_FALSE(a.next().has_value());
  a.reset();
  check_same(*a.next(), b.frame(0));
  // Out of order access gives the same frames.
  check_same(b.frame(4), a.frame(4));
  CHECK_THROWS_AS((void)a.frame(6), AssertionError);
}

TEST_CASE("sequence: the seed changes the noise, not the scene") {
  const StickFigure fig;
  const auto motion = stick_walk_line(fig, {3.0, 1.0}, -M_PI / 2, 1.0);
  auto o1 = small_options(), o2 = small_options();
  o2.seed = 12;
  const auto f1 = SyntheticSequence(motion, o1).frame(2), f2 = SyntheticSequence(motion, o2).frame(2);
  CHECK(f1.depth_clean_mm.pixels() == f2.depth_clean_mm.pixels());
  CHECK(f1.labels.pixels() == f2.labels.pixels());
  CHECK(f1.depth_mm.pixels() != f2.depth_mm.pixels());
  // The noisy depth stays close to the ideal one where it reads: the error,
  // which grows as z^2, is ~1.3 mm / m^2 in the median (sigma ~1.9 mm at 1 m).
  std::vector<double> err;
  for (std::size_t i = 0; i < f1.depth_mm.size(); ++i)
    if (f1.depth_mm.data()[i] && f1.depth_clean_mm.data()[i]) {
      const double z = 0.001 * f1.depth_clean_mm.data()[i];
      err.push_back(std::abs(int(f1.depth_mm.data()[i]) - int(f1.depth_clean_mm.data()[i])) / (z * z));
    }
  REQUIRE(err.size() > f1.depth_mm.size() / 2);
  std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
  MESSAGE("median |error| / z^2: " << err[err.size() / 2] << " mm/m^2");
  CHECK(err[err.size() / 2] < 3.0);
  CHECK(err[err.size() / 2] > 0.3);
  o1.sensor_noise = false;
  const auto clean = SyntheticSequence(motion, o1).frame(2);
  CHECK(clean.depth_mm.pixels() == clean.depth_clean_mm.pixels());
}

TEST_CASE("sequence: ground truth matches the motion, camera and floor") {
  const StickFigure fig;
  const auto motion = stick_walk_line(fig, {3.0, 1.0}, -M_PI / 2, 1.0);
  const auto opt = small_options();
  SyntheticSequence seq(motion, opt);
  const auto f = seq.frame(3);
  CHECK(f.timestamp_s == doctest::Approx(0.3));
  const Transformd T = opt.camera.world_T_camera();
  const PosedBody body = motion(0.3);
  for (std::size_t j = 0; j < kJointCount; ++j)
    CHECK((f.joints_cam.positions[j].cast<double>() - T.inverse() * body.joints.positions[j].cast<double>()).norm() < 1e-5);
  CHECK(f.floor_plane_cam[3] == doctest::Approx(1.3f));
  // Floor pixels lie on the floor plane.
  int on_floor = 0, floor_px = 0;
  for (int v = 0; v < f.intrinsics.height; v += 4)
    for (int u = 0; u < f.intrinsics.width; u += 4) {
      if (f.labels(u, v) != label_of(SceneClass::floor) || !f.depth_clean_mm(u, v)) continue;
      const Eigen::Vector3f p = f.intrinsics.back_project<float>(float(u), float(v), 0.001f * f.depth_clean_mm(u, v));
      ++floor_px;
      on_floor += std::abs(f.floor_plane_cam.head<3>().dot(p) + f.floor_plane_cam[3]) < 0.01f;
    }
  REQUIRE(floor_px > 100);
  CHECK(on_floor > 0.98 * floor_px);
  // The subject is visible, its mask covers exactly its part labels.
  REQUIRE(count(f.mask) > 1000);
  for (std::size_t i = 0; i < f.labels.size(); ++i) REQUIRE((f.mask.data()[i] != 0) == is_part_label(f.labels.data()[i]));
  const Frame plain = f.to_frame();
  CHECK(plain.depth_mm.pixels() == f.depth_mm.pixels());
  CHECK(plain.color.has_value());
}

TEST_CASE("sequence: a moving occluder hides the subject, a second person has its own index") {
  const StickFigure fig;
  StickPose q;
  q.position_xy = {2.6, 0.0};
  q.yaw_rad = M_PI;
  const PosedBody still = fig.pose(q);
  auto opt = small_options();
  opt.scene = make_room(6.0f, 5.0f, 2.6f, 2.0f, 0.0f);
  const auto base = SyntheticSequence([&](double) { return still; }, opt);
  // A 60 cm wide panel sweeping across in front of the person.
  opt.moving_objects = [](double t) {
    Scene s;
    SceneObject panel = make_box({0.1f, 0.6f, 1.6f}, {90, 90, 90}, label_of(SceneClass::occluder));
    s.add(panel.place(1.6f, float(1.0 - 4.0 * t), 0.0f));
    return s;
  };
  PersonSpec other;
  other.motion = [&](double) {
    StickPose p;
    p.position_xy = {3.4, -0.9};
    p.yaw_rad = M_PI;
    return fig.pose(p);
  };
  opt.second_person = other;
  const auto occluded = SyntheticSequence([&](double) { return still; }, opt);
  const auto b = base.frame(2), o = occluded.frame(2);  // panel at y = 0.2 at t = 0.2 s
  CHECK(count(o.mask) < count(b.mask) / 2);
  const auto occl = std::count(o.labels.pixels().begin(), o.labels.pixels().end(), label_of(SceneClass::occluder));
  CHECK(occl > 1000);
  const auto second = std::count(o.person.pixels().begin(), o.person.pixels().end(), std::uint8_t(2));
  CHECK(second > 1000);
  REQUIRE(o.second_joints_cam.has_value());
  CHECK(o.second_joints_cam->known_count() == kJointCount);
  for (std::size_t i = 0; i < o.labels.size(); ++i)
    if (o.person.data()[i] == 2) {
      REQUIRE(is_part_label(o.labels.data()[i]));
      REQUIRE(o.mask.data()[i] == 0);
    }
}

TEST_CASE("sequence: bad options are refused") {
  const StickFigure fig;
  const auto motion = stick_walk_line(fig, {3.0, 1.0}, -M_PI / 2, 1.0);
  auto o = small_options();
  o.fps = 0;
  CHECK_THROWS_AS(SyntheticSequence(motion, o), ConfigError);
  o = small_options();
  o.frames = -1;
  CHECK_THROWS_AS(SyntheticSequence(motion, o), ConfigError);
  CHECK_THROWS_AS(SyntheticSequence(Motion{}, small_options()), ConfigError);
  o = small_options();
  o.camera.height_m = 0;
  CHECK_THROWS_AS(SyntheticSequence(motion, o), ConfigError);
  // A motion that gives a body without part indices is bad input at render time.
  SyntheticSequence broken([&](double t) {
    auto b = motion(t);
    b.vertex_part.clear();
    return b;
  }, small_options());
  CHECK_THROWS_AS((void)broken.frame(0), InputError);
}

TEST_CASE("sequence: camera motion, lighting changes and outfits") {
  const StickFigure fig;
  const auto motion = stick_wave(fig, {2.5, 0.0}, M_PI);
  auto opt = small_options();
  opt.camera_motion = [](double t) {
    CameraPlacement c;
    c.position_xy = {0.0, -0.5 + t};  // the robot drives sideways
    c.look_at_point = Eigen::Vector3d(2.5, 0.0, 1.0);
    return c.world_T_camera();
  };
  opt.lighting_gain_at = [](double t) { return 1.0 - t; };  // dimming
  SyntheticSequence seq(motion, opt);
  const auto f0 = seq.frame(0), f5 = seq.frame(5);
  CHECK(f0.world_T_camera.translation.y() == doctest::Approx(-0.5));
  CHECK(f5.world_T_camera.translation.y() == doctest::Approx(0.0));
  // The person stays in view (the camera looks at it) and the image darkens.
  auto mean_lum = [](const SyntheticFrame& f) {
    double s = 0;
    for (const auto& p : f.color.pixels()) s += p.r + p.g + p.b;
    return s / double(f.color.size());
  };
  CHECK(count(f0.mask) > 1000);
  CHECK(count(f5.mask) > 1000);
  CHECK(mean_lum(f5) / mean_lum(f0) == doctest::Approx(0.5).epsilon(0.1));
  opt.lighting_gain_at = [](double) { return 0.0; };
  CHECK_THROWS_AS((void)SyntheticSequence(motion, opt).frame(0), ConfigError);
  // Outfits: deterministic per seed, different between seeds; a given outfit is used.
  CHECK(Outfit::random(3).top == Outfit::random(3).top);
  int differ = 0;
  for (std::uint64_t s = 0; s < 10; ++s) differ += !(Outfit::random(s).top == Outfit::random(s + 100).top);
  CHECK(differ >= 9);
  PersonSpec red;
  red.motion = motion;
  red.outfit = Outfit{};
  red.outfit->top = {220, 20, 20};
  const auto fr = SyntheticSequence(red, small_options()).frame(0);
  double r = 0, g = 0;
  for (std::size_t i = 0; i < fr.labels.size(); ++i)
    if (fr.labels.data()[i] == part_label(StickFigure::torso)) r += fr.color.data()[i].r, g += fr.color.data()[i].g;
  CHECK(r > 4 * g);
}
