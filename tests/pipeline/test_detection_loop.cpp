// The detection loop of seed 3.7 on rendered frames and synthetic laser
// scans of the same person: dwell -> camera target -> motion, map, single image.
#include <hamon/core/cloud.hpp>
#include <hamon/pipeline/detection_loop.hpp>

#include "pipeline_scene.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::pipeline;
namespace mo = hamon::body::motions;

namespace {

const detect::LegClassifier& leg_classifier() {
  static const detect::LegClassifier c = test::synthetic_leg_classifier();
  return c;
}

DetectionLoopOptions short_dwell() {
  DetectionLoopOptions o;
  o.dwell_s = 2.0;  // the seed's 15 s, shortened to keep the test small
  return o;
}

struct Step {
  render::SyntheticFrame frame;
  DetectionInput input;
};

// Laser at 10 Hz; a camera frame with every other scan.
template <class Loop, class F>
void play(const render::SyntheticSequence& seq, Loop& loop, Rng& rng, F&& check) {
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const auto f = seq.frame(i);
    DetectionInput in;
    in.laser = LaserInput{test::laser_scan(test::shins_of(f), f.timestamp_s, rng), {}};
    if (i % 2 == 0) in.camera = CameraInput{f.depth_mm.view(), f.intrinsics, f.world_T_camera.cast<float>(), f.timestamp_s};
    check(f, loop(in), i % 2 == 0);
  }
}

Cloudf room_map(const render::SequenceOptions& so) {
  render::Renderer renderer(so.render);
  render::RenderScene rs;
  rs.scene = so.scene;
  const auto T = so.camera.world_T_camera();
  const auto r = renderer.render(rs, T);
  const auto pc = back_project(r.depth_mm.view(), r.intrinsics);
  return T.cast<float>().apply(pc.points).cast<float>();
}

}  // namespace

TEST_CASE("detection loop: a person standing still becomes the target, the single-image detector finds the mask") {
  const auto actor = test::make_actor(1.0, 0.05);
  const auto so = test::robot_view(50, 10.0, 3);
  const render::SyntheticSequence seq(test::as_render(actor, body::placed(mo::stand(actor.mb, 8), 3.2, 0.2, M_PI / 2)), so);
  int orientation_calls = 0;
  auto orientation = [&](DepthViewMm, const Intrinsics&, const detect::PersonDetection& p) -> std::optional<float> {
    ++orientation_calls;
    return p.geometry.major_m > 0 ? std::optional<float>(0.5f) : std::nullopt;
  };
  DetectionLoop<LegPipeline, detect::MotionBackgroundRemoval, NoMapRemoval, detect::SingleImageDetector, decltype(orientation)> loop(
      LegPipeline(leg_classifier()), short_dwell(), detect::MotionBackgroundRemoval(), NoMapRemoval(), detect::SingleImageDetector(),
      orientation);
  Rng rng(1);
  int early_frames = 0, early_no_target = 0, late_frames = 0, late_found = 0, found = 0;
  double acc = 0;
  play(seq, loop, rng, [&](const render::SyntheticFrame& f, const DetectionOutput& out, bool camera) {
    CHECK(out.status != DetectionStatus::bad_scan);
    CHECK(out.status != DetectionStatus::bad_frame);
    if (f.timestamp_s > 0.5) CHECK(out.tracks.size() == 1);  // one confirmed track, no ghost from the walls
    if (!out.tracks.empty()) CHECK((out.tracks[0].position() - Eigen::Vector2d(3.2, 0.2)).norm() < 0.25);
    if (!camera) {
      CHECK(out.status == DetectionStatus::tracking);
      return;
    }
    found += out.found();
    if (f.timestamp_s < 1.9) {
      ++early_frames;
      early_no_target += out.status == DetectionStatus::no_target;
      CHECK(out.targets.empty());
    }
    if (f.timestamp_s >= 2.5) {
      ++late_frames;
      REQUIRE(out.targets.size() == 1);
      CHECK(out.targets[0].dwell_s >= 2.0);
      if (out.found()) {
        ++late_found;
        CHECK(out.on_target);
        CHECK(out.orientation_rad == std::optional<float>(0.5f));
        acc += test::mask_accuracy(f.mask, out.person->mask);
        // the still person: motion removal finds nobody, there is no map, the single image does
        REQUIRE(!out.tried.empty());
        CHECK(out.tried.front().first == detect::DetectionMethod::motion);
      }
    }
  });
  CHECK(early_frames > 3);
  CHECK(early_no_target == early_frames);
  REQUIRE(late_frames >= 10);
  // the single-image detector alone finds a still person in ~80 % of frames (docs/detect.md)
  CHECK(late_found >= late_frames / 2);
  CHECK(orientation_calls == found);
  REQUIRE(late_found > 0);
  MESSAGE("mask accuracy " << acc / late_found);
  CHECK(acc / late_found > 0.6);
}

TEST_CASE("detection loop: the motion verifier policy decides which motion blobs count") {
  // A person turning on the spot: the laser track dwells, and motion
  // removal sees the turning body. A verifier that accepts every blob lets
  // motion publish it; one that refuses every blob leaves it to the later
  // methods. Both are asked, so the policy really is the loop's check.
  const auto actor = test::make_actor(1.0, 0.0);
  const auto so = test::robot_view(60, 10.0, 5);
  const render::SyntheticSequence seq(test::as_render(actor, body::placed(mo::turn_around(actor.mb, 6.0, 2 * M_PI), 3.2, 0.2, M_PI / 2)), so);
  struct Fixed {
    bool accept;
    int* calls;
    detect::HeadVerdict operator()(DepthViewMm, const Intrinsics&, const detect::GroundPlane&, MaskView, const detect::HeadCandidate&) const {
      ++*calls;
      return {accept, accept ? 1.f : 0.f};
    }
  };
  auto run = [&](bool accept, int& calls) {
    DetectionLoop<LegPipeline, detect::MotionBackgroundRemoval, NoMapRemoval, detect::SingleImageDetector, NoOrientation, Fixed> loop(
        LegPipeline(leg_classifier()), short_dwell(), detect::MotionBackgroundRemoval(), NoMapRemoval(), detect::SingleImageDetector(),
        NoOrientation(), Fixed{accept, &calls});
    Rng rng(3);
    int by_motion = 0;
    play(seq, loop, rng, [&](const render::SyntheticFrame&, const DetectionOutput& out, bool) {
      by_motion += out.found() && out.person->method == detect::DetectionMethod::motion;
    });
    return by_motion;
  };
  int accept_calls = 0, refuse_calls = 0;
  const int accepted = run(true, accept_calls);
  const int refused = run(false, refuse_calls);
  MESSAGE("motion blobs verified: " << accept_calls << " (published " << accepted << "), refused: " << refuse_calls);
  CHECK(accept_calls > 0);
  CHECK(accepted > 0);
  CHECK(refuse_calls > 0);
  CHECK(refused == 0);
}

TEST_CASE("detection loop: the map-based removal finds a still person before the single-image detector") {
  const auto actor = test::make_actor(0.95, 0.0);
  const auto so = test::robot_view(40, 10.0, 4);
  const render::SyntheticSequence seq(test::as_render(actor, body::placed(mo::stand(actor.mb, 8), 3.0, -0.3, M_PI / 2)), so);
  DetectionLoop<LegPipeline, detect::MotionBackgroundRemoval, detect::MapBackgroundRemoval> loop(
      LegPipeline(leg_classifier()), short_dwell(), detect::MotionBackgroundRemoval(), detect::MapBackgroundRemoval(room_map(so)));
  Rng rng(2);
  int by_map = 0, found = 0;
  play(seq, loop, rng, [&](const render::SyntheticFrame& f, const DetectionOutput& out, bool) {
    if (!out.found()) return;
    ++found;
    by_map += out.person->method == detect::DetectionMethod::map;
    CHECK(test::mask_accuracy(f.mask, out.person->mask) > 0.5);
    CHECK_FALSE(out.orientation_rad);  // no estimator plugged in
  });
  CHECK(found >= 6);
  CHECK(by_map >= found - 1);
}

TEST_CASE("detection loop: a walking person found by motion removal is published with the map's mask") {
  // Camera only (no laser target needed), the person walks across the
  // view. Two loops see the same frames: with map_mask_min_iou off the
  // motion blobs are published as they are (the seed's chain); on, each
  // frame's map detection replaces the motion blob it overlaps.
  const auto actor = test::make_actor(1.0, 0.05);
  const auto so = test::robot_view(40, 15.0, 7);
  const render::SyntheticSequence seq(test::as_render(actor, body::placed(mo::walk(actor.mb, 5, 1.0), 2.8, -1.2, 0.0)), so);
  using Loop = DetectionLoop<LegPipeline, detect::MotionBackgroundRemoval, detect::MapBackgroundRemoval>;
  auto make = [&](double min_iou) {
    DetectionLoopOptions o;
    o.camera_needs_target = false;
    o.map_mask_min_iou = min_iou;
    return Loop(LegPipeline(leg_classifier()), o, detect::MotionBackgroundRemoval(), detect::MapBackgroundRemoval(room_map(so)));
  };
  Loop seed_chain = make(0), with_map = make(DetectionLoopOptions{}.map_mask_min_iou);
  int by_motion = 0, replaced = 0;
  double acc_motion = 0, acc_map = 0;
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const auto f = seq.frame(i);
    const DetectionInput in{std::nullopt, CameraInput{f.depth_mm.view(), f.intrinsics, f.world_T_camera.cast<float>(), f.timestamp_s}};
    const auto a = seed_chain(in), b = with_map(in);
    REQUIRE(a.found() == b.found());
    if (!a.found() || a.person->method != detect::DetectionMethod::motion) continue;
    ++by_motion;
    REQUIRE(b.tried.size() >= 2);  // the map ran on this frame too
    CHECK(b.tried[1].first == detect::DetectionMethod::map);
    if (b.person->method != detect::DetectionMethod::map) continue;
    ++replaced;
    acc_motion += test::mask_accuracy(f.mask, a.person->mask);
    acc_map += test::mask_accuracy(f.mask, b.person->mask);
  }
  MESSAGE(by_motion << " frames found by motion, " << replaced << " with the map's mask; mask accuracy " << acc_motion / std::max(1, replaced)
                    << " -> " << acc_map / std::max(1, replaced));
  REQUIRE(by_motion >= 5);
  CHECK(replaced >= by_motion * 3 / 4);
  CHECK(acc_map > acc_motion);
}

TEST_CASE("detection loop: a person walking through never dwells, so the camera stays idle") {
  const auto actor = test::make_actor(1.05, 0.1);
  const auto so = test::robot_view(40, 10.0, 5);
  // walks along +y across the view at 1 m/s
  const render::SyntheticSequence seq(test::as_render(actor, body::placed(mo::walk(actor.mb, 5, 1.0), 3.0, -2.0, 0.0)), so);
  DetectionLoop<> loop(LegPipeline(leg_classifier()), short_dwell());
  Rng rng(3);
  int tracked = 0, camera_frames = 0;
  play(seq, loop, rng, [&](const render::SyntheticFrame&, const DetectionOutput& out, bool camera) {
    tracked += !out.tracks.empty();
    CHECK(out.targets.empty());
    if (camera) {
      ++camera_frames;
      CHECK(out.status == DetectionStatus::no_target);
    }
  });
  CHECK(tracked >= 30);
  CHECK(camera_frames == 20);
}

TEST_CASE("detection loop: camera-only input, bad scans and frames, and the end of the source") {
  const auto actor = test::make_actor(1.0, 0.0);
  const auto so = test::robot_view(6, 10.0, 6);
  const render::SyntheticSequence seq(test::as_render(actor, body::placed(mo::stand(actor.mb, 8), 3.0, 0.0, M_PI / 2)), so);
  DetectionLoopOptions o;
  o.camera_needs_target = false;  // no laser: every frame goes to the camera detectors
  DetectionLoop<> loop(LegPipeline(leg_classifier()), o);
  std::size_t i = 0;
  std::vector<DetectionStatus> seen;
  std::vector<render::SyntheticFrame> keep;
  const std::size_t n = loop.run(
      [&]() -> std::optional<DetectionInput> {
        if (i >= seq.size()) return std::nullopt;
        keep.push_back(seq.frame(i++));
        const auto& f = keep.back();
        return DetectionInput{std::nullopt, CameraInput{f.depth_mm.view(), f.intrinsics, f.world_T_camera.cast<float>(), f.timestamp_s}};
      },
      [&](const DetectionOutput& out) {
        seen.push_back(out.status);
        if (out.found()) {
          CHECK_FALSE(out.on_target);  // there is no target to be on
          CHECK(test::mask_accuracy(keep.back().mask, out.person->mask) > 0.6);
        }
      });
  CHECK(n == 6);
  REQUIRE(seen.size() == 7);
  CHECK(seen.back() == DetectionStatus::end_of_input);
  CHECK(std::count(seen.begin(), seen.end(), DetectionStatus::detected) >= 3);

  // Bad input gives a status, never an exception.
  const auto f = seq.frame(0);
  const CameraInput good{f.depth_mm.view(), f.intrinsics, f.world_T_camera.cast<float>(), 1.0};
  CHECK(loop(DetectionInput{}).status == DetectionStatus::no_input);
  CameraInput c = good;
  c.depth_mm = {};
  auto out = loop({std::nullopt, c});
  CHECK(out.status == DetectionStatus::bad_frame);
  CHECK(out.message.find("empty") != std::string::npos);
  const DepthImageMm zeros(f.depth_mm.width(), f.depth_mm.height(), 0);
  c = good;
  c.depth_mm = zeros.view();
  CHECK(loop({std::nullopt, c}).status == DetectionStatus::bad_frame);
  c = good;
  c.intrinsics = Intrinsics::kinect_vga();
  CHECK(loop({std::nullopt, c}).message.find("intrinsics") != std::string::npos);
  c = good;
  c.world_T_camera.translation.x() = std::numeric_limits<float>::quiet_NaN();
  CHECK(loop({std::nullopt, c}).status == DetectionStatus::bad_frame);
  c = good;
  c.timestamp_s = std::numeric_limits<double>::quiet_NaN();
  CHECK(loop({std::nullopt, c}).status == DetectionStatus::bad_frame);

  Rng rng(4);
  LaserInput l{test::laser_scan({}, 5.0, rng), {}};
  CHECK(loop({l, std::nullopt}).status == DetectionStatus::tracking);
  LaserInput bad = l;
  bad.scan.angle_increment = 0;
  bad.scan.stamp_s = 5.1;
  CHECK(loop({bad, std::nullopt}).status == DetectionStatus::bad_scan);
  bad = l;
  bad.scan.stamp_s = 4.0;  // time went backwards
  out = loop({bad, std::nullopt});
  CHECK(out.status == DetectionStatus::bad_scan);
  CHECK(out.message.find("backwards") != std::string::npos);
  bad = l;
  bad.scan.stamp_s = 5.2;
  bad.world_T_laser.yaw = std::numeric_limits<double>::infinity();
  CHECK(loop({bad, std::nullopt}).status == DetectionStatus::bad_scan);
  // NaN ranges are invalid readings, not an error
  bad = l;
  bad.scan.stamp_s = 5.3;
  std::fill(bad.scan.ranges.begin(), bad.scan.ranges.begin() + 100, std::numeric_limits<float>::quiet_NaN());
  CHECK(loop({bad, std::nullopt}).status == DetectionStatus::tracking);

  DetectionLoopOptions wrong;
  wrong.dwell_radius_m = 0;
  CHECK_THROWS_AS(DetectionLoop<>(LegPipeline(leg_classifier()), wrong), ConfigError);
}

namespace {
// A detection whose mask is a box of the frame (columns u0..u1).
detect::PersonDetection box_person(int W, int H, int u0, int u1, detect::DetectionMethod m) {
  detect::PersonDetection p;
  p.mask = Mask(W, H, 0);
  for (int v = H / 4; v < 3 * H / 4; ++v)
    for (int u = u0; u <= u1; ++u) p.mask(u, v) = 255;
  p.method = m;
  return p;
}
// Scripted chain components: each returns the people it is given.
struct ScriptedMotion {
  std::vector<detect::PersonDetection>* people;
  detect::DetectResult update(DepthViewMm, const Intrinsics&, const detect::GroundPlane&) { return {detect::DetectStatus::ok, *people}; }
};
struct ScriptedSingle {
  std::vector<detect::PersonDetection>* people;
  detect::DetectResult operator()(DepthViewMm, const Intrinsics&, const detect::GroundPlane&) const {
    return {detect::DetectStatus::ok, *people};
  }
};
struct ScriptedMap {
  std::vector<detect::PersonDetection>* people;
  int* calls;
  detect::DetectResult operator()(DepthViewMm, const Intrinsics&, const Transformf&) const {
    ++*calls;
    return {detect::DetectStatus::ok, *people};
  }
};
// One rendered frame (a person standing 3 m ahead) for the scripted chains.
render::SyntheticFrame scripted_chain_frame() {
  const auto actor = test::make_actor(1.0, 0.0);
  const auto so = test::robot_view(1, 10.0, 6);
  const render::SyntheticSequence seq(test::as_render(actor, body::placed(mo::stand(actor.mb, 2), 3.0, 0.0, M_PI / 2)), so);
  return seq.frame(0);
}
struct AcceptAll {
  detect::HeadVerdict operator()(DepthViewMm, const Intrinsics&, const detect::GroundPlane&, MaskView, const detect::HeadCandidate&) const {
    return {true, 1.f};
  }
};
}  // namespace

TEST_CASE("detection loop: a person found by motion removal gets the map's mask when the map sees them too") {
  const auto f = scripted_chain_frame();
  const int W = f.depth_mm.width(), H = f.depth_mm.height();
  std::vector<detect::PersonDetection> motion, map, single;
  int map_calls = 0;
  auto run = [&](double min_iou) {
    DetectionLoopOptions o;
    o.camera_needs_target = false;
    o.map_mask_min_iou = min_iou;
    DetectionLoop<LegPipeline, ScriptedMotion, ScriptedMap, ScriptedSingle, NoOrientation, AcceptAll> loop(
        LegPipeline(leg_classifier()), o, ScriptedMotion{&motion}, ScriptedMap{&map, &map_calls}, ScriptedSingle{&single});
    map_calls = 0;
    return loop(DetectionInput{std::nullopt, CameraInput{f.depth_mm.view(), f.intrinsics, f.world_T_camera.cast<float>(), 0.0}});
  };
  // Motion's blob (columns 100-140) and the map's (105-140) are the same person: IoU 36/41.
  motion = {box_person(W, H, 100, 140, detect::DetectionMethod::motion)};
  map = {box_person(W, H, 200, 220, detect::DetectionMethod::map), box_person(W, H, 105, 140, detect::DetectionMethod::map)};
  auto out = run(0.3);
  REQUIRE(out.found());
  CHECK(out.person->method == detect::DetectionMethod::map);
  CHECK(detect::mask_iou(out.person->mask.view(), map[1].mask.view()) == 1.f);
  CHECK(out.others.empty());  // the map's other person is not motion's: not added
  CHECK(map_calls == 1);
  REQUIRE(out.tried.size() == 2);
  CHECK(out.tried[1].first == detect::DetectionMethod::map);

  out = run(0.95);  // too little overlap for this threshold: motion's own mask
  REQUIRE(out.found());
  CHECK(out.person->method == detect::DetectionMethod::motion);
  CHECK(map_calls == 1);

  out = run(0);  // off: the seed's chain, the map is not run when motion finds someone
  REQUIRE(out.found());
  CHECK(out.person->method == detect::DetectionMethod::motion);
  CHECK(map_calls == 0);
  CHECK(out.tried.size() == 1);

  // Motion finds nobody: the map runs once, as before, and its people are published.
  motion = {};
  out = run(0.3);
  REQUIRE(out.found());
  CHECK(out.person->method == detect::DetectionMethod::map);
  CHECK(map_calls == 1);
  CHECK(out.others.size() == 1);

  // The map sees nobody: motion's person stays.
  motion = {box_person(W, H, 100, 140, detect::DetectionMethod::motion)};
  map = {};
  out = run(0.3);
  REQUIRE(out.found());
  CHECK(out.person->method == detect::DetectionMethod::motion);
  CHECK(map_calls == 1);

  CHECK_THROWS_AS(([] {
                    DetectionLoopOptions o;
                    o.map_mask_min_iou = 1.5;
                    o.validate();
                  })(),
                  ConfigError);
}

TEST_CASE("adopt_overlapping and mask_iou") {
  const int W = 64, H = 48;
  detect::DetectResult a{detect::DetectStatus::ok,
                         {box_person(W, H, 0, 9, detect::DetectionMethod::motion), box_person(W, H, 30, 39, detect::DetectionMethod::motion)}};
  const detect::DetectResult b{detect::DetectStatus::ok,
                               {box_person(W, H, 31, 40, detect::DetectionMethod::map), box_person(W, H, 32, 39, detect::DetectionMethod::map)}};
  CHECK(detect::mask_iou(a.people[1].mask.view(), b.people[0].mask.view()) == doctest::Approx(9.0 / 11.0));
  CHECK(detect::mask_iou(a.people[0].mask.view(), b.people[0].mask.view()) == 0.f);
  CHECK(detect::mask_iou(Mask(W, H, 0).view(), Mask(W, H, 0).view()) == 0.f);
  CHECK(detect::mask_iou(a.people[0].mask.view(), Mask(W + 1, H, 255).view()) == 0.f);  // sizes differ
  auto c = a;
  CHECK(detect::adopt_overlapping(c, b, 0.5f) == 1);  // person 1 takes b's best overlap (9/11 against 8/10)
  CHECK(c.people[0].method == detect::DetectionMethod::motion);
  CHECK(c.people[1].method == detect::DetectionMethod::map);
  CHECK(detect::mask_iou(c.people[1].mask.view(), b.people[0].mask.view()) == 1.f);
  c = a;
  CHECK(detect::adopt_overlapping(c, b, 0.9f) == 0);
  CHECK(detect::adopt_overlapping(c, detect::DetectResult{detect::DetectStatus::alignment_failed, b.people}, 0.1f) == 0);
  // One partner replaces at most one person.
  detect::DetectResult twins{detect::DetectStatus::ok,
                             {box_person(W, H, 31, 40, detect::DetectionMethod::motion), box_person(W, H, 31, 40, detect::DetectionMethod::motion)}};
  const detect::DetectResult one{detect::DetectStatus::ok, {box_person(W, H, 31, 40, detect::DetectionMethod::map)}};
  CHECK(detect::adopt_overlapping(twins, one, 0.3f) == 1);
  CHECK(twins.people[1].method == detect::DetectionMethod::motion);
}

TEST_CASE("detection loop: a person cut by the image border is published only when no method finds a whole one") {
  // eval-pipeline's scene 0: the cupboard door, opened at the right border,
  // passed the motion test with the border rule and hid the user whom the
  // single-image detector found whole.
  const auto f = scripted_chain_frame();
  const int W = f.depth_mm.width(), H = f.depth_mm.height();
  const auto cut = box_person(W, H, W - 30, W - 1, detect::DetectionMethod::motion);
  const auto whole_motion = box_person(W, H, W / 2 - 40, W / 2 - 10, detect::DetectionMethod::motion);
  const auto whole_single = box_person(W, H, W / 2, W / 2 + 30, detect::DetectionMethod::single_image);
  std::vector<detect::PersonDetection> motion, single;
  auto run = [&](int border_px) {
    DetectionLoopOptions o;
    o.camera_needs_target = false;
    o.cut_border_px = border_px;
    DetectionLoop<LegPipeline, ScriptedMotion, NoMapRemoval, ScriptedSingle, NoOrientation, AcceptAll> loop(
        LegPipeline(leg_classifier()), o, ScriptedMotion{&motion}, NoMapRemoval(), ScriptedSingle{&single});
    return loop(DetectionInput{std::nullopt, CameraInput{f.depth_mm.view(), f.intrinsics, f.world_T_camera.cast<float>(), 0.0}});
  };
  const auto first_column = [](const DetectionOutput& out) {
    for (int u = 0; u < out.person->mask.width(); ++u)
      for (int v = 0; v < out.person->mask.height(); ++v)
        if (out.person->mask(u, v)) return u;
    return -1;
  };

  motion = {cut}, single = {whole_single};
  auto out = run(2);
  REQUIRE(out.found());
  CHECK(out.person->method == detect::DetectionMethod::single_image);  // the whole person, from the later method
  CHECK(out.tried.size() == 3);
  out = run(0);  // no preference: the first method that finds anyone wins
  REQUIRE(out.found());
  CHECK(out.person->method == detect::DetectionMethod::motion);

  motion = {cut}, single = {};  // nobody whole: the cut one is published
  out = run(2);
  REQUIRE(out.found());
  CHECK(out.person->method == detect::DetectionMethod::motion);
  CHECK(first_column(out) == W - 30);

  motion = {cut, whole_motion}, single = {whole_single};  // within a method, the whole one goes first
  out = run(2);
  REQUIRE(out.found());
  CHECK(out.person->method == detect::DetectionMethod::motion);
  CHECK(first_column(out) == W / 2 - 40);
  REQUIRE(out.others.size() == 1);
  CHECK(out.tried.size() == 1);  // a whole person ends the chain

  motion = {}, single = {};
  CHECK(run(2).status == DetectionStatus::not_found);
  CHECK_THROWS_AS(([] {
                    DetectionLoopOptions o;
                    o.cut_border_px = -1;
                    o.validate();
                  }()),
                  ConfigError);
}

TEST_CASE("mask_near_border: left and right, or every side") {
  Mask m(10, 8, 0);
  CHECK_FALSE(mask_near_border(m.view(), 2, true));
  m(5, 0) = 255;  // top row
  CHECK_FALSE(mask_near_border(m.view(), 2));
  CHECK(mask_near_border(m.view(), 1, true));
  CHECK_FALSE(mask_near_border(m.view(), 0, true));
  m(5, 0) = 0;
  m(8, 4) = 255;  // second column from the right
  CHECK_FALSE(mask_near_border(m.view(), 1));
  CHECK(mask_near_border(m.view(), 2));
  CHECK(mask_near_border(m.view(), 50));  // wider than the image
}
