// pipeline::HomeScenario and pipeline::ActivityMonitor: the scripted home
// scene is consistent and renders its moving furniture; the door and table
// watchers report the script's events on rendered frames; the whole system
// identifies the user, tracks them, recognises sitting down and ends cleanly
// on bad sources.
#include <doctest/doctest.h>

#include <hamon/monitor/door_monitor.hpp>
#include <hamon/pipeline/activity_monitor.hpp>
#include <hamon/pipeline/home_scenario.hpp>
#include <hamon/pipeline/side_view_detection.hpp>
#if defined(HAMON_HAVE_PCL)
#include <hamon/monitor/table_top_watcher.hpp>
#endif
#include <cstdlib>
#include <filesystem>
#include <random>

#include "test_support.hpp"

using namespace hamon;

namespace {

const pipeline::HomeScenario& scenario() {
  static const pipeline::HomeScenario s = [] {
    pipeline::HomeScenarioOptions o;
    o.fps = 10;
    return pipeline::HomeScenario(o);
  }();
  return s;
}

Eigen::Isometry3d cloud_T_world(const render::SyntheticFrame& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = f.world_T_camera.rotation.toRotationMatrix();
  T.translation() = f.world_T_camera.translation;
  return T.inverse();
}

std::size_t frame_at(double t) { return std::size_t(std::lround(t * scenario().options().fps)); }

// What the home-scene monitors hold by reference: the body-part forest, the
// user's tracker model and the action classifier, with the scenario's stream options.
struct HomeSystem {
  forest::BodyPartClassifier parts = forest::BodyPartClassifier::load(std::filesystem::path(HAMON_MODEL_DIR) / "body_parts.hbp");
  track::TrackerModel<body::Human10> model{scenario().user_rig(), {}, test::sdf_cache()};
  decltype(pipeline::home_action_classifier(*scenario().user_rig(), 10)) clf = pipeline::home_action_classifier(*scenario().user_rig(), 10);
  pipeline::ActivityMonitorOptions options = [] {
    pipeline::ActivityMonitorOptions o;
    o.actions = pipeline::home_stream_options(10);
    return o;
  }();
  /// A monitor with the geometric camera detection (nobody enrolled).
  [[nodiscard]] auto monitor() const { return pipeline::ActivityMonitor(model, parts, clf, options, pipeline::camera_detection()); }
};

}  // namespace

TEST_CASE("home scenario: the script is consistent and its furniture is in view") {
  const auto& s = scenario();
  const auto& gt = s.truth();
  REQUIRE(gt.actions.size() == 5);
  REQUIRE(gt.events.size() == 5);
  for (std::size_t i = 0; i < gt.actions.size(); ++i) {
    CHECK(gt.actions[i].start_s < gt.actions[i].end_s);
    CHECK(gt.actions[i].start_s >= gt.user_from_s);
    CHECK(gt.actions[i].end_s <= gt.duration_s);
    if (i) CHECK(gt.actions[i - 1].start_s <= gt.actions[i].start_s);
  }
  CHECK(gt.stranger_from_s > gt.user_to_s);  // the user has left
  CHECK(s.frames() == std::size_t(std::floor(gt.duration_s * 10)));
  // the side table's top and the cupboard project into the image
  const Transformd T = s.world_T_camera();
  const Intrinsics K = Intrinsics::kinect_qvga();
  auto in_view = [&](const Eigen::Vector3d& w) {
    const Eigen::Vector3d c = T.inverse() * w;
    const double u = K.fx * c.x() / c.z() + K.cx, v = K.fy * c.y() / c.z() + K.cy;
    return c.z() > 0.5 && u > 0 && v > 0 && u < K.width && v < K.height;
  };
  CHECK(in_view(s.side_table().world_T_object * s.side_table().surface->center_m));
  CHECK(in_view(s.cupboard().world_T_object * (0.5 * s.cupboard().size_m)));
  // deterministic: the same options give the same script
  pipeline::HomeScenarioOptions o;
  o.fps = 10;
  const pipeline::HomeScenario again(o);
  CHECK(again.truth().actions[2].start_s == gt.actions[2].start_s);
  pipeline::HomeScenarioOptions bad;
  bad.fps = 1;
  CHECK_THROWS_AS(pipeline::HomeScenario{bad}, ConfigError);
}

TEST_CASE("home scenario: the door watcher sees the cupboard opened and left open") {
  const auto& s = scenario();
  const auto seq = s.sequence();
  double door_t = -1;
  for (const auto& e : s.truth().events)
    if (e.kind == monitor::EventKind::door_opened) door_t = e.time_s;
  REQUIRE(door_t > 0);
  monitor::DoorWatcherOptions wo;
  wo.monitor.left_open_s = 2.0;
  monitor::DoorWatcher door(s.cupboard(), wo);
  std::vector<monitor::WorkspaceEvent> events;
  for (double t = door_t - 1.5; t < door_t + 4.5 && frame_at(t) < seq.size(); t += 0.5) {
    const auto f = seq.frame(frame_at(t));
    const auto pts = organised_cloud(f.depth_mm.view(), f.intrinsics);
    for (auto& e : door.update(f.timestamp_s, pts, f.mask.view(), cloud_T_world(f))) events.push_back(e);
    if (t < door_t - 0.5) CHECK(door.doors().at(0).state != monitor::DoorState::open);
  }
  REQUIRE(!events.empty());
  CHECK(events[0].kind == monitor::EventKind::door_opened);
  CHECK(events[0].label == "cupboard");
  CHECK(std::abs(events[0].time_s - door_t) < 1.6);
  CHECK(door.doors().at(0).state == monitor::DoorState::open);
  CHECK(door.doors().at(0).angle_deg > 45);
  CHECK(std::any_of(events.begin(), events.end(), [](const auto& e) { return e.kind == monitor::EventKind::door_left_open; }));
  // a mask of the wrong size is an error, not garbage
  const auto f = seq.frame(0);
  const auto pts = organised_cloud(f.depth_mm.view(), f.intrinsics);
  const Mask small(10, 10, 0);
  CHECK_THROWS_AS(door.update(f.timestamp_s, pts, small.view(), cloud_T_world(f)), InputError);
}

#if defined(HAMON_HAVE_PCL)
TEST_CASE("home scenario: the table-top watcher reports the cup picked up and put back") {
  const auto& s = scenario();
  const auto seq = s.sequence();
  double picked = -1, put = -1;
  for (const auto& e : s.truth().events)
    if (e.object == "cup") (e.kind == monitor::EventKind::picked_up ? picked : put) = e.time_s;
  REQUIRE(picked > 0);
  REQUIRE(put > picked);
  monitor::TableTopWatcher table(s.side_table());
  std::vector<monitor::WorkspaceEvent> events;
  for (double t = picked - 1.0; t < put + 1.6; t += 0.2) {
    const auto f = seq.frame(frame_at(t));
    const auto pts = organised_cloud(f.depth_mm.view(), f.intrinsics);
    for (auto& e : table.update(f.timestamp_s, pts, f.mask.view(), cloud_T_world(f))) events.push_back(e);
  }
  CHECK(table.workspace().status == monitor::WorkspaceStatus::ok);
  auto find = [&](monitor::EventKind k) {
    return std::find_if(events.begin(), events.end(), [&](const auto& e) { return e.kind == k && e.label == "cup"; });
  };
  const auto a = find(monitor::EventKind::picked_up), b = find(monitor::EventKind::put_back);
  REQUIRE(a != events.end());
  REQUIRE(b != events.end());
  CHECK(std::abs(a->time_s - picked) < 0.6);
  CHECK(std::abs(b->time_s - put) < 0.6);
}
#endif

TEST_CASE("activity monitor: enrols the user, tracks them, recognises sitting down, alerts on the stranger") {
  const auto& s = scenario();
  const HomeSystem home;
  auto system = home.monitor();
  const auto e = s.enrolment_frame();
  system.enrol("user", e.to_frame(), e.mask.view());
  const Frame nothing;
  CHECK_THROWS_AS(system.enrol("nobody", nothing, e.mask.view()), InputError);

  const auto seq = s.sequence();
  const auto& gt = s.truth();
  const Transformf pose = s.world_T_camera().cast<float>();
  // the walk in and sitting down (the first action), every frame
  double sit_end = 0;
  for (const auto& a : gt.actions)
    if (a.name == "stand_to_sit") sit_end = a.end_s;
  int tracked = 0, named_user = 0, alerts = 0;
  std::vector<std::string> actions;
  double err = 0;
  for (std::size_t i = 0; i < frame_at(sit_end + 2.5); ++i) {
    const auto sf = seq.frame(i);
    const auto out = system(sf.to_frame(), pose);
    if (out.tracking.outcome == pipeline::FrameOutcome::tracked) {
      ++tracked;
      REQUIRE(out.skeleton_world);
      double e = 0;
      for (std::size_t j = 0; j < kJointCount; ++j) e += (out.tracking.skeleton->positions[j] - sf.joints_cam.positions[j]).norm() / kJointCount;
      err += e;
      CHECK(out.skeleton_world->positions[index(Joint::head)].z() > 0.8f);  // world frame, z up
    }
    if (out.tracking.identity && out.tracking.identity->name == "user") ++named_user;
    alerts += out.stranger();
    for (const auto& d : out.actions) actions.push_back(d.action);
  }
  for (const auto& d : system.finish()) actions.push_back(d.action);
  MESSAGE("tracked " << tracked << " frames, mean joint error " << (tracked ? err / tracked : 0) << " m");
  CHECK(tracked > 30);
  CHECK(err / std::max(1, tracked) < 0.2);
  CHECK(named_user >= 1);
  CHECK(alerts == 0);
  CHECK(std::find(actions.begin(), actions.end(), "stand_to_sit") != actions.end());

  // the stranger, alone after the user has left: the alert
  int stranger_alerts = 0;
  for (double t = gt.stranger_from_s + 1.0; t < gt.duration_s && frame_at(t) < seq.size(); t += 0.1)
    stranger_alerts += system(seq.frame(frame_at(t)).to_frame(), pose).stranger();
  CHECK(stranger_alerts > 0);
}

TEST_CASE("activity monitor: enrolment with the body template measures the user's width and size") {
  pipeline::HomeScenarioOptions so;
  so.fps = 10;
  so.user_width = 0.2f;  // wider and taller than the tracker's model (the template at s = 0, g = 1)
  so.user_scale = 1.05;
  const pipeline::HomeScenario s(so);
  const auto parts = forest::BodyPartClassifier::load(std::filesystem::path(HAMON_MODEL_DIR) / "body_parts.hbp");
  static const body::Human10 human;
  const track::TrackerModel<body::Human10> model(std::make_shared<const body::BodyRig<body::Human10>>(human), {},
                                                 test::sdf_cache());
  pipeline::ActivityMonitorOptions mo;
  mo.actions = pipeline::home_stream_options(10);
  mo.person_body.shape.widths = {0.0, 0.1, 0.2, 0.3};
  mo.person_body.sdf_cache = test::sdf_cache();
  const auto clf = pipeline::home_action_classifier(*s.user_rig(), 10);
  pipeline::ActivityMonitor system(model, parts, clf, mo, pipeline::camera_detection());
  const auto e = s.enrolment_frame();
  system.enrol("user", e.to_frame(), e.mask.view(), human);
  const auto* b = system.body_of("user");
  REQUIRE(b != nullptr);
  MESSAGE("measured s = " << b->width << ", g = " << b->size.g << " (true 0.2, 1.05)");
  CHECK(std::abs(b->width - 0.2) <= 0.1 + 1e-9);
  CHECK(b->size.g == doctest::Approx(1.05).epsilon(0.03));
  CHECK(system.size_of("user").g == b->size.g);
  // a frame without a person's depth enrols nobody
  const Frame nothing;
  CHECK_THROWS_AS(system.enrol("nobody", nothing, e.mask.view(), human), InputError);
  CHECK(system.body_of("nobody") == nullptr);
  // the user is tracked with the measured model as they walk in
  const auto seq = s.sequence();
  const Transformf pose = s.world_T_camera().cast<float>();
  int tracked = 0;
  double err = 0;
  for (std::size_t i = 0; i < std::min<std::size_t>(seq.size(), 100); ++i) {
    const auto sf = seq.frame(i);
    const auto out = system(sf.to_frame(), pose);
    if (out.tracking.outcome != pipeline::FrameOutcome::tracked) continue;
    ++tracked;
    CHECK(&system.tracker().model() == b->model.get());
    for (std::size_t j = 0; j < kJointCount; ++j) err += (out.tracking.skeleton->positions[j] - sf.joints_cam.positions[j]).norm() / kJointCount;
  }
  MESSAGE("tracked " << tracked << " of the first 100 frames, mean joint error " << (tracked ? err / tracked : 0) << " m");
  CHECK(tracked > 30);
  CHECK(err / std::max(1, tracked) < 0.1);
}

TEST_CASE("activity monitor: bad frames and failing sources end the run with a status") {
  const auto& s = scenario();
  const auto parts = forest::BodyPartClassifier::load(std::filesystem::path(HAMON_MODEL_DIR) / "body_parts.hbp");
  const track::TrackerModel<body::Human10> model(s.user_rig(), {}, test::sdf_cache());
  pipeline::ActivityMonitorOptions mo;
  mo.actions = pipeline::home_stream_options(10);
  mo.tracking.max_consecutive_failures = 4;
  const auto clf = pipeline::home_action_classifier(*s.user_rig(), 10);
  pipeline::ActivityMonitor system(model, parts, clf, mo, pipeline::camera_detection());
  const Transformf pose = s.world_T_camera().cast<float>();
  struct Empty {  // a device that delivers frames without depth
    int n = 0;
    FrameStatus next(Frame& f) {
      ++n;
      f = Frame{};
      f.intrinsics = Intrinsics::kinect_qvga();
      return FrameStatus::ok;
    }
  } empty;
  int outs = 0;
  const auto sum = system.run(empty, pose, [&](const pipeline::ActivityFrame&) { ++outs; });
  CHECK(sum.end == pipeline::LoopEnd::source_failed);
  CHECK(empty.n == 4);
  CHECK(outs == 3);
  Transformf bad = pose;
  bad.translation.x() = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(system(s.enrolment_frame().to_frame(), bad), InputError);
  // nobody enrolled: everybody is tracked as "unknown"
  const auto f = s.enrolment_frame();
  const auto sig = system.signature(f.to_frame(), f.mask.view());
  CHECK(sig.has_value());
  pipeline::ActivityMonitorOptions bad_opt;
  bad_opt.border_px = -1;
  CHECK_THROWS_AS(bad_opt.validate(), ConfigError);
}

TEST_CASE("activity monitor: frames of garbage never crash it, and real frames are tracked again after them") {
  const auto& s = scenario();
  const HomeSystem home;
  auto system = home.monitor();
  const auto e = s.enrolment_frame();
  system.enrol("user", e.to_frame(), e.mask.view());
  const Transformf pose = s.world_T_camera().cast<float>();
  const auto seq = s.sequence();
  const Frame real = seq.frame(frame_at(3.0)).to_frame();
  const int W = real.intrinsics.width, H = real.intrinsics.height;
  std::mt19937 rng(17);
  const auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  double t = 0;
  int frames = 0;
  // Six kinds of junk: per-pixel noise, random boxes in the air, every pixel
  // at the sensor's maximum, 1 % of the pixels valid, stripes, and a real
  // frame with 40 % of its pixels dropped. Random colour throughout.
  const int per_kind = std::getenv("HAMON_SANITIZED") ? 3 : 6;  // fewer under ASan, where the suite is slowest
  for (int kind = 0; kind < 6; ++kind)
    for (int k = 0; k < per_kind; ++k) {
      Frame f = kind == 5 ? real : Frame{};
      f.intrinsics = real.intrinsics;
      if (kind != 5) f.depth_mm = DepthImageMm(W, H, 0);
      for (int v = 0; v < H; ++v)
        for (int u = 0; u < W; ++u) {
          auto& d = f.depth_mm(u, v);
          switch (kind) {
            case 0: d = std::uint16_t(uniform(0, 8000)); break;
            case 2: d = 65535; break;
            case 3: d = uniform(0, 99) == 0 ? std::uint16_t(uniform(400, 6000)) : std::uint16_t(0); break;
            case 4: d = (v / 3) % 2 ? std::uint16_t(1500 + 10 * k) : std::uint16_t(0); break;
            case 5: if (uniform(0, 9) < 4) d = 0; break;
            default: break;
          }
        }
      if (kind == 1)
        for (int b = 0; b < 8; ++b) {
          const int u0 = uniform(0, W - 20), v0 = uniform(0, H - 20), w = uniform(5, W / 3), h = uniform(5, H / 2);
          const auto z = std::uint16_t(uniform(500, 6000));
          for (int v = v0; v < std::min(H, v0 + h); ++v)
            for (int u = u0; u < std::min(W, u0 + w); ++u) f.depth_mm(u, v) = z;
        }
      ColorImage c(W, H);
      for (auto& p : c.pixels()) p = {std::uint8_t(uniform(0, 255)), std::uint8_t(uniform(0, 255)), std::uint8_t(uniform(0, 255))};
      f.color = std::move(c);
      f.timestamp_s = t, f.index = frames++;
      t += 0.1;
      CAPTURE(kind);
      const auto out = system(f, pose);
      if (out.skeleton_world) CHECK(out.skeleton_world->positions[index(Joint::head)].allFinite());
      CHECK_FALSE(out.stranger());  // junk is nobody, not a stranger
    }
  // The real walk in afterwards: the monitor tracks the user as well as a
  // monitor that never saw the junk.
  const std::size_t from = frame_at(2.0), to = frame_at(7.0);
  int tracked = 0, fresh_tracked = 0;
  for (std::size_t i = from; i < to; ++i) {
    Frame f = seq.frame(i).to_frame();
    f.timestamp_s = t, f.index = frames++;
    t += 0.1;
    tracked += system(f, pose).tracking.outcome == pipeline::FrameOutcome::tracked;
  }
  auto fresh = home.monitor();
  fresh.enrol("user", e.to_frame(), e.mask.view());
  for (std::size_t i = from; i < to; ++i) fresh_tracked += fresh(seq.frame(i).to_frame(), pose).tracking.outcome == pipeline::FrameOutcome::tracked;
  MESSAGE("tracked " << tracked << " of " << to - from << " real frames after the junk, " << fresh_tracked << " without it");
  CHECK(fresh_tracked > int(to - from) / 3);  // the user walks in during this window
  CHECK(tracked >= fresh_tracked - 3);
}

TEST_CASE("camera_detection: whole people only (no border rule), unlike the detectors' own default") {
  const auto d = pipeline::camera_detection();
  CHECK_FALSE(d.options().camera_needs_target);
  CHECK(d.single_image().verifier().options.border_px == 0);
  CHECK(d.motion_verifier().options.border_px == 0);
  // Everything else is the detectors' default.
  const detect::HeadShoulderOptions dflt;
  CHECK(d.single_image().verifier().options.min_head_w_m == dflt.min_head_w_m);
  CHECK(d.motion_verifier().options.min_widening == dflt.min_widening);
  CHECK(detect::SingleImageDetector{}.verifier().options.border_px == dflt.border_px);
  CHECK(dflt.border_px > 0);
  // The rule on request; the loop's own options pass through.
  pipeline::DetectionLoopOptions o;
  o.cut_border_px = 5;
  const auto with_rule = pipeline::camera_detection(o, 3);
  CHECK(with_rule.single_image().verifier().options.border_px == 3);
  CHECK(with_rule.motion_verifier().options.border_px == 3);
  CHECK(with_rule.options().cut_border_px == 5);
  CHECK_FALSE(with_rule.options().camera_needs_target);
  CHECK_THROWS_AS((void)pipeline::camera_detection({}, -1), ConfigError);
}

TEST_CASE("StrangerCount: alerts count until someone is named; frames that decide nothing neither count nor break the run") {
  using pipeline::IdentificationOutput;
  using pipeline::IdentificationStatus;
  const auto frame = [](IdentificationStatus s) {
    IdentificationOutput r;
    r.status = s;
    if (s == IdentificationStatus::by_body) r.name = "user";
    return r;
  };
  const auto alert = frame(IdentificationStatus::unknown_person), named = frame(IdentificationStatus::by_body),
             unsure = frame(IdentificationStatus::undetermined), bad = frame(IdentificationStatus::bad_input);
  pipeline::StrangerCount count(3);
  CHECK_FALSE(count(alert));
  CHECK_FALSE(count(unsure));  // a cut mask or an uninformative profile between two alerts
  CHECK_FALSE(count(alert));
  CHECK_FALSE(count(bad));
  CHECK(count.alerts() == 2);
  CHECK(count(alert));  // the third alert
  CHECK(count(alert));  // and every one after it
  CHECK_FALSE(count(unsure));
  CHECK_FALSE(count(named));  // the user named: start again
  CHECK(count.alerts() == 0);
  CHECK_FALSE(count(alert));
  CHECK_FALSE(count(alert));
  CHECK_FALSE(count(named));
  CHECK_FALSE(count(alert));
  CHECK(count.alerts() == 1);
  CHECK_THROWS_AS(pipeline::StrangerCount(0), ConfigError);
}

TEST_CASE("side_view_camera_detection: finds the user walking across the view, whom the geometric test rejects") {
  // eval-pipeline's first scene: the user walks in from the right and across
  // the room in profile (2.9-4.4 s) before turning to the camera.
  pipeline::HomeScenarioOptions o;
  o.fps = 15;
  o.seed = 101;
  o.user_width = 0.10f;
  o.camera_yaw_rad = 0.25;
  const pipeline::HomeScenario scene(o);
  const auto seq = scene.sequence();
  // A small template set keeps the test fast: 2 poses x 8 yaws x 2 elevations.
  detect::LinemodTemplateOptions to;
  to.yaw_steps = 8;
  to.elevations_deg = {0, 15};
  to.rolls_deg = {0};
  to.poses = {detect::TemplatePose::stand, detect::TemplatePose::walk};
  const auto templates = detect::LinemodVerifier::build(to, pipeline::side_view_match_options());
  auto plain = pipeline::camera_detection();
  auto side = pipeline::side_view_camera_detection(templates);
  const Transformf pose = scene.world_T_camera().cast<float>();
  int frames = 0, plain_user = 0, side_user = 0, side_other = 0;
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const auto sf = seq.frame(i);
    if (sf.timestamp_s > 4.4) break;
    pipeline::DetectionInput in;
    in.camera = pipeline::CameraInput{sf.depth_mm.view(), sf.intrinsics, pose, sf.timestamp_s};
    const auto a = plain(in), b = side(in);  // both learn their motion background from every frame
    if (sf.timestamp_s < 2.9) continue;
    ++frames;
    // the published person is the user when most of its mask is the user's pixels
    const auto is_user = [&](const pipeline::DetectionOutput& d) {
      if (!d.found() || !d.person) return false;
      std::size_t n = 0, user = 0;
      for (int v = 0; v < d.person->mask.height(); ++v)
        for (int u = 0; u < d.person->mask.width(); ++u)
          if (d.person->mask(u, v)) ++n, user += sf.person(u, v) == 1;
      return n > 0 && 2 * user > n;
    };
    plain_user += is_user(a);
    side_user += is_user(b);
    side_other += b.found() && !is_user(b);
  }
  MESSAGE("user walking across, " << frames << " frames: geometric chain " << plain_user << ", side-view chain " << side_user
                                  << " (+" << side_other << " other)");
  REQUIRE(frames >= 20);
  CHECK(plain_user <= frames / 5);
  CHECK(side_user >= frames * 7 / 10);
  CHECK(side_other <= frames / 10);
  // The options pass through as in camera_detection(); bad ones are refused.
  pipeline::DetectionLoopOptions lo;
  lo.cut_border_px = 4;
  const auto with = pipeline::side_view_camera_detection(templates, lo, 3, 2.0f);
  CHECK(with.options().cut_border_px == 4);
  CHECK_FALSE(with.options().camera_needs_target);
  CHECK(with.single_image().verifier().options.border_px == 3);
  CHECK(with.motion_verifier().sure_widening == 2.0f);
  CHECK_THROWS_AS((void)pipeline::side_view_camera_detection(templates, {}, -1), ConfigError);
  CHECK_THROWS_AS((void)pipeline::side_view_camera_detection(templates, {}, 0, 1.0f), ConfigError);
  CHECK_THROWS_AS((void)pipeline::side_view_camera_detection(detect::LinemodVerifier{}, {}), ConfigError);
}
