#include <doctest/doctest.h>

#include <hamon/detect/map_background.hpp>
#include <hamon/detect/motion_background.hpp>
#include <limits>

#include "scene.hpp"

using namespace hamon;
using namespace hamon::detect;
using test::Scene;

namespace {
using test::K;

Scene room() {
  Scene s;
  s.add_box({3.5f, -1.8f, 0.0f}, {4.1f, -0.9f, 1.9f}, 100);  // cupboard
  s.add_box({2.0f, 0.8f, 0.0f}, {2.9f, 1.6f, 0.75f}, 101);   // table
  return s;
}
}  // namespace

TEST_CASE("motion removal: a walking person is found, and stays found when still") {
  const auto cam = test::robot_camera();
  const auto ground = GroundPlane::from_world_pose(cam);
  MotionBackgroundRemoval bgr;
  int found_walking = 0, found_still = 0;
  double acc_sum = 0;
  int acc_n = 0;
  for (int f = 0; f < 40; ++f) {
    Scene s = room();
    // walks from the side into the middle over 20 frames, then stands still
    const float y = f < 20 ? -1.2f + 0.07f * f : 0.2f;
    s.add_standing(3.0f, y, 1.57f, 1);
    const auto r = s.render(K, cam, 1.5f, std::uint64_t(f + 1));
    const auto res = bgr.update(r.depth.view(), K, ground);
    if (f == 0) {
      CHECK(res.status == DetectStatus::warming_up);
      continue;
    }
    CHECK(res.status == DetectStatus::ok);
    if (res.people.size() == 1) {
      (f < 20 ? found_walking : found_still)++;
      if (f >= 3) {
        acc_sum += test::mask_accuracy(r.mask(1), res.people[0].mask);
        ++acc_n;
      }
    }
    for (const auto& p : res.people) CHECK(p.method == DetectionMethod::motion);
  }
  CHECK(found_walking >= 17);
  CHECK(found_still == 20);  // NiTE-like BGR would lose the still person; this one keeps it
  REQUIRE(acc_n > 0);
  CHECK(acc_sum / acc_n > 0.8);
}

TEST_CASE("motion removal: a person walking straight at the camera is found") {
  // 3 cm nearer per frame (0.9 m/s at 30 fps) is below the frame-to-frame
  // threshold at 3-4 m; the learned background lags behind the person.
  const auto cam = test::robot_camera();
  const auto ground = GroundPlane::from_world_pose(cam);
  for (const bool background_changes : {true, false}) {
    CAPTURE(background_changes);
    MotionBackgroundOptions opt;
    opt.background_changes = background_changes;
    MotionBackgroundRemoval bgr(opt);
    int found = 0, false_pos = 0;
    for (int f = 0; f < 40; ++f) {
      Scene s = room();
      s.add_standing(4.0f - 0.03f * f, 0.1f, 3.1416f, 1);  // facing the camera
      const auto r = s.render(K, cam, 1.5f, std::uint64_t(f + 11));
      const auto res = bgr.update(r.depth.view(), K, ground);
      for (const auto& p : res.people) {
        if (test::mask_accuracy(r.mask(1), p.mask) > 0.5) ++found;
        else ++false_pos;
      }
    }
    MESSAGE("background_changes " << background_changes << ": found in " << found << " of 40 frames");
    CHECK(false_pos == 0);
    if (background_changes) CHECK(found >= 30);
    else CHECK(found < 10);  // successive frames alone (the seed's test) barely see it
  }
}

TEST_CASE("motion removal: no ghost where a person stood in the first frame") {
  // The first frame (the background's start) holds the person; as they walk
  // off, the wall they uncover is farther than that "background" and must not
  // be grown into a person-shaped ghost on the wall.
  const auto cam = test::robot_camera();
  const auto ground = GroundPlane::from_world_pose(cam);
  MotionBackgroundRemoval bgr;
  int false_pos = 0, found = 0;
  for (int f = 0; f < 24; ++f) {
    Scene s = room();
    s.add_standing(3.2f, -0.9f + 0.09f * f, 1.57f, 1);
    const auto r = s.render(K, cam, 1.5f, std::uint64_t(f + 7));
    const auto res = bgr.update(r.depth.view(), K, ground);
    const Mask person = r.mask(1);
    for (const auto& p : res.people) {
      std::size_t on = 0, n = 0;
      for (std::size_t i = 0; i < p.mask.size(); ++i)
        if (p.mask.pixels()[i]) {
          ++n;
          on += person.pixels()[i] != 0;
        }
      if (double(on) < 0.5 * double(n)) ++false_pos;
      else ++found;
    }
  }
  CHECK(false_pos == 0);
  CHECK(found >= 20);
}

TEST_CASE("stacked components: pieces on one footprint are one") {
  // Three pieces: two above each other in the image on one footprint, one apart.
  Components c;
  c.labels = Image<std::int32_t>(10, 10, 0);
  for (int v = 0; v < 10; ++v)
    for (int u = 0; u < 10; ++u) c.labels(u, v) = u < 3 ? (v < 5 ? 1 : 2) : (u > 6 ? 3 : 0);
  c.list = {{1, 15, 0, 0, 2, 4}, {2, 15, 0, 5, 2, 9}, {3, 30, 7, 0, 9, 9}};
  // Ground position: columns 0-2 stand on x in [0, 0.1), column u >= 7 at x = u.
  const auto merged = merge_stacked(c, [](int u, int) { return Eigen::Vector2f(u < 3 ? 0.03f * float(u) : float(u), 0.0f); }, 0.1f);
  REQUIRE(merged.list.size() == 2);
  CHECK(merged.list[0].area == 30);
  CHECK(merged.list[1].area == 30);
  CHECK(merged.labels(0, 0) == merged.labels(2, 9));
  CHECK(merged.labels(0, 0) != merged.labels(8, 3));
  CHECK(merge_stacked(c, [](int u, int v) { return Eigen::Vector2f(float(u), float(v)); }, 0.1f).list.size() == 3);
  // Footprints 0.5 m apart (cells 0-2 and 7-9) join only within the reach.
  const auto row = [](int u, int) { return Eigen::Vector2f(0.1f * float(u) + 0.05f, 0.0f); };
  CHECK(merge_stacked(c, row, 0.1f).list.size() == 2);
  CHECK(merge_stacked(c, row, 0.1f, 3).list.size() == 2);
  CHECK(merge_stacked(c, row, 0.1f, 5).list.size() == 1);
}

TEST_CASE("motion removal: a moving camera aborts, an empty frame is reported") {
  const auto ground = GroundPlane::from_world_pose(test::robot_camera());
  MotionBackgroundRemoval bgr;
  Scene s = room();
  (void)bgr.update(s.render(K, test::robot_camera()).depth.view(), K, ground);
  const auto turned = bgr.update(s.render(K, test::robot_camera(1.3f, 0.15f, 0.6f)).depth.view(), K, ground);
  CHECK(turned.status == DetectStatus::camera_moving);
  DepthImageMm empty(K.width, K.height, 0);
  CHECK(bgr.update(empty.view(), K, ground).status == DetectStatus::no_depth);
  MotionBackgroundOptions bad;
  bad.max_change_fraction = 0;
  CHECK_THROWS_AS(MotionBackgroundRemoval{bad}, ConfigError);
  // Nothing moves: nothing is found.
  MotionBackgroundRemoval still;
  for (int f = 0; f < 5; ++f) {
    const auto res = still.update(s.render(K, test::robot_camera(), 1.5f, std::uint64_t(f + 1)).depth.view(), K, ground);
    CHECK(res.people.empty());
  }
}

namespace {
// The room's map: back-projected views from a few poses, in the world frame.
Cloudf room_map(const Scene& s) {
  std::vector<Cloudf> parts;
  Eigen::Index n = 0;
  for (float yaw : {-0.5f, 0.0f, 0.5f})
    for (float tilt : {0.15f, 0.45f}) {
      const auto cam = test::robot_camera(1.3f, tilt, yaw);
      const auto r = s.render(K, cam);
      BackProjectOptions bo;
      bo.stride = 1;
      auto pc = back_project(r.depth.view(), K, {}, bo);
      parts.push_back(cam.apply(pc.points).cast<float>());
      n += parts.back().cols();
    }
  Cloudf map(3, n);
  Eigen::Index at = 0;
  for (const auto& p : parts) {
    map.middleCols(at, p.cols()) = p;
    at += p.cols();
  }
  return map;
}
}  // namespace

TEST_CASE("map removal: a completely still person, with localisation drift corrected by ICP") {
  const Scene empty_room = room();
  const Cloudf map = room_map(empty_room);
  Scene s = room();
  s.add_standing(3.0f, 0.3f, 2.8f, 1);
  const auto true_cam = test::robot_camera();
  const auto r = s.render(K, true_cam, 1.5f);
  // The localisation is off by 4 cm and 1.5 degrees.
  Transformf drift(Eigen::Quaternionf(Eigen::AngleAxisf(0.026f, Eigen::Vector3f::UnitZ())), Eigen::Vector3f(0.04f, -0.03f, 0.0f));
  const Transformf guess = drift * true_cam;
  MapBackgroundRemoval bgr(map);
  const auto out = bgr(r.depth.view(), K, guess);
  CHECK(out.icp.converged);
  CHECK((out.world_T_camera.translation - true_cam.translation).norm() < 0.015f);
  CHECK(out.world_T_camera.rotation.angularDistance(true_cam.rotation) < 0.006f);
  REQUIRE(out.result.people.size() == 1);
  CHECK(out.result.people[0].method == DetectionMethod::map);
  CHECK(test::mask_accuracy(r.mask(1), out.result.people[0].mask) > 0.85);

  // Without the person nothing is found; looking where the map has nothing is a status.
  const auto none = bgr(empty_room.render(K, true_cam, 1.5f).depth.view(), K, guess);
  CHECK(none.result.people.empty());
  Scene far_room = room();
  const Transformf away(Eigen::Quaternionf(Eigen::AngleAxisf(3.14159f, Eigen::Vector3f::UnitZ())), Eigen::Vector3f::Zero());
  const auto behind = bgr(r.depth.view(), K, away * true_cam);
  CHECK(behind.result.status == DetectStatus::no_background);

  // The render is larger than the image by the margin.
  CHECK(out.margin_px == 16);
  CHECK(out.background.width() == K.width + 32);
  CHECK(out.background.height() == K.height + 32);

  // A person bent towards the camera is one person, not pieces.
  Scene bent = room();
  bent.add_bending(3.0f, 0.2f, 3.14159f, 1);
  const auto rb = bent.render(K, true_cam, 1.5f);
  const auto ob = bgr(rb.depth.view(), K, guess);
  REQUIRE(ob.result.people.size() == 1);
  CHECK(test::mask_accuracy(rb.mask(1), ob.result.people[0].mask) > 0.8);
}

TEST_CASE("map removal: a person at the image's edge keeps the pixels the pose correction moves past it") {
  const Cloudf map = room_map(room());
  const auto true_cam = test::robot_camera();
  // The localisation is 1.5 degrees off in yaw: the correction moves every
  // point about 7 pixels sideways in the render.
  const Transformf drift(Eigen::Quaternionf(Eigen::AngleAxisf(0.026f, Eigen::Vector3f::UnitZ())), Eigen::Vector3f::Zero());
  MapBackgroundOptions no_margin;
  no_margin.render_margin = 0;
  const MapBackgroundRemoval with(map), without(map, no_margin);
  double worst_with = 1, worst_without = 1;
  for (const float side : {-1.0f, 1.0f}) {
    Scene s = room();
    s.add_standing(3.0f, side * 1.85f, 2.8f, 1);  // half of the person out of view
    const auto r = s.render(K, true_cam, 1.5f);
    const Mask truth = r.mask(1);
    const auto a = with(r.depth.view(), K, drift * true_cam), b = without(r.depth.view(), K, drift * true_cam);
    CAPTURE(side);
    REQUIRE(a.icp.converged);
    REQUIRE(a.result.people.size() == 1);
    worst_with = std::min(worst_with, test::mask_accuracy(truth, a.result.people[0].mask));
    worst_without = std::min(worst_without, b.result.people.size() == 1 ? test::mask_accuracy(truth, b.result.people[0].mask) : 0.0);
  }
  // Without the margin, on the side the correction moves points out of the
  // image, the strip moved past the edge counts as background (0.60 here).
  CHECK(worst_with > 0.9);
  CHECK(worst_without < worst_with - 0.2);
}

TEST_CASE("map removal: a bad render margin is a ConfigError") {
  MapBackgroundOptions o;
  o.render_margin = -0.1f;
  CHECK_THROWS_AS(o.validate(), ConfigError);
  o.render_margin = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(o.validate(), ConfigError);
}
