// pipeline::TrackingLoop (seed 5.4): detection -> identification ->
// single-shot initialisation -> tracking with failure detection -> sink, on
// a rendered sequence, with strangers, a person leaving and bad sources.
#include <doctest/doctest.h>

#include <hamon/body.hpp>
#include <hamon/pipeline/tracking_loop.hpp>
#include <hamon/render.hpp>
#include <memory>
#include <optional>
#include <vector>

#include "test_support.hpp"

using namespace hamon;

namespace {

struct World {
  std::shared_ptr<const body::BodyRig<body::Human10>> rig;
  std::unique_ptr<track::TrackerModel<body::Human10>> model;
  std::unique_ptr<render::SyntheticSequence> seq;
  // Each frame is rendered once: the cases run the sequence many times, and
  // the source, the detector and the skeletons all look at the same frame.
  std::vector<std::optional<render::SyntheticFrame>> frames;  // one slot per frame of seq
  const render::SyntheticFrame& frame(std::size_t i) {
    auto& f = frames.at(i);
    if (!f) f = seq->frame(i);
    return *f;
  }
};

World& world() {
  static World w = [] {
    World x;
    static const body::Human10 human;
    x.rig = std::make_shared<const body::BodyRig<body::Human10>>(human);
    x.model = std::make_unique<track::TrackerModel<body::Human10>>(x.rig, track::ModelOptions{}, test::sdf_cache());
    const auto mb = body::MotionBody::of(*x.rig, 1.0);
    // walks in from the side, stands, walks out of view
    body::MotionSequence q;
    q.then(body::motions::walk(mb, 2.5, 0.8)).then(body::motions::stand(mb, 1.0)).then(body::motions::walk(mb, 3.0, 1.0));
    const body::Motion m = body::placed(q.motion(), 2.8, -1.9, 0.0);
    render::SequenceOptions so;
    so.camera.tilt_rad = 0.25;
    so.frames = 200;
    so.fps = 30;
    auto rig = x.rig;
    x.seq = std::make_unique<render::SyntheticSequence>([rig, m](double t) { return body::pose_body(*rig, m(t)); }, so);
    x.frames.resize(x.seq->size());
    return x;
  }();
  return w;
}

// Frames of the rendered sequence, every `step`-th, as a plain frame source.
struct SequenceSource {
  std::size_t i = 0, step = 4;
  std::optional<Frame> next() {
    if (i >= world().seq->size()) return std::nullopt;
    auto f = world().frame(i).to_frame();
    i += step;
    return f;
  }
};

// The detector of this test: the rendered person mask when enough of the person is in view.
std::optional<Mask> detect_person(const Frame& f) {
  auto m = world().frame(std::size_t(f.index)).mask;
  std::size_t n = 0;
  for (auto p : m.pixels()) n += p != 0;
  if (n < 300) return std::nullopt;
  return m;
}

}  // namespace

TEST_CASE("the tracking loop detects, initialises, tracks and hands skeletons to the sink") {
  auto& w = world();
  Rng rng(3);
  int asked = 0;
  auto skeletons = [&](const Frame& f, MaskView, const track::Observation&) -> std::optional<Skeleton> {
    ++asked;
    Skeleton s = w.frame(std::size_t(f.index)).joints_cam;
    for (auto& p : s.positions) p += Eigen::Vector3f(float(rng.normal(0, 0.02)), float(rng.normal(0, 0.02)), float(rng.normal(0, 0.02)));
    return s;
  };
  int sunk = 0;
  double err = 0;
  auto sink = [&](const Skeleton&, double) { ++sunk; };
  pipeline::TrackingLoop loop(*w.model, detect_person, skeletons, pipeline::EveryoneIsTheUser{}, sink);
  SequenceSource src;
  int tracked = 0;
  const auto summary = loop.run(src, [&](const pipeline::TrackingFrame& out) {
    if (out.outcome == pipeline::FrameOutcome::tracked) {
      ++tracked;
      const auto gt = w.frame(std::size_t(out.index)).joints_cam;
      for (std::size_t j = 0; j < kJointCount; ++j) err += (out.skeleton->positions[j] - gt.positions[j]).norm() / kJointCount;
    }
  });
  MESSAGE("frames " << summary.frames << " tracked " << summary.tracked << " no person " << summary.no_person
                    << " inits " << summary.initialisations << " mean err " << err / std::max(tracked, 1));
  CHECK(summary.end == pipeline::LoopEnd::end_of_stream);
  CHECK(summary.frames == 50);
  CHECK(summary.tracked >= 25);
  CHECK(summary.no_person >= 1);  // walks out of view at the end
  CHECK(sunk == summary.tracked);
  CHECK(asked >= 1);
  CHECK(summary.initialisations >= 1);
  CHECK(summary.jumps == 0);  // walking across at 7.5 fps keeps only 19-46 % of the last mask, but moves 0.13 m
  CHECK(err / tracked < 0.05);
}

TEST_CASE("a stranger raises the signal and is not tracked") {
  auto& w = world();
  auto skeletons = [&](const Frame& f, MaskView, const track::Observation&) {
    return std::optional<Skeleton>(w.frame(std::size_t(f.index)).joints_cam);
  };
  auto stranger = [](const Frame&, MaskView) { return pipeline::Identity{"", false}; };
  pipeline::TrackingLoop loop(*w.model, detect_person, skeletons, stranger);
  SequenceSource src;
  const auto s = loop.run(src, [](const pipeline::TrackingFrame& out) { CHECK_FALSE(out.skeleton.has_value()); });
  CHECK(s.tracked == 0);
  CHECK(s.strangers >= 25);
  // an identifier that cannot decide until frame 60: identifying, then tracked
  auto later = [](const Frame& f, MaskView) { return pipeline::Identity{"user", true, f.index >= 60}; };
  pipeline::TrackingLoop l2(*w.model, detect_person, skeletons, later);
  SequenceSource src2;
  const auto s2 = l2.run(src2, [](const pipeline::TrackingFrame& out) {
    if (out.index < 60 && out.outcome != pipeline::FrameOutcome::no_person) CHECK(out.outcome == pipeline::FrameOutcome::identifying);
  });
  CHECK(s2.identifying >= 5);
  CHECK(s2.tracked >= 20);
  CHECK(s2.strangers == 0);
}

TEST_CASE("mask_overlap (shared pixels over the smaller mask) and mask_centre (the median point)") {
  Mask a(8, 6, 0), b(8, 6, 0);
  CHECK(pipeline::mask_overlap(a.view(), b.view()) == 0);  // empty
  for (int u = 0; u < 4; ++u) a(u, 2) = 255;
  CHECK(pipeline::mask_overlap(a.view(), a.view()) == doctest::Approx(1));
  for (int u = 4; u < 8; ++u) b(u, 2) = 255;
  CHECK(pipeline::mask_overlap(a.view(), b.view()) == 0);  // disjoint
  b(1, 2) = 255;  // 1 of a's 4, 1 of b's 5
  CHECK(pipeline::mask_overlap(a.view(), b.view()) == doctest::Approx(0.25));
  Mask big(8, 6, 255);
  CHECK(pipeline::mask_overlap(a.view(), big.view()) == doctest::Approx(1));  // a grew: still the same blob
  CHECK(pipeline::mask_overlap(a.view(), Mask(4, 6, 255).view()) == 0);    // another image size

  // mask_centre: the median point under the mask; nothing without depth.
  const Intrinsics K = Intrinsics::kinect_qvga();
  DepthImageMm depth(K.width, K.height, 2000);
  Mask m(K.width, K.height, 0);
  CHECK_FALSE(pipeline::mask_centre(depth.view(), m.view(), K));
  for (int v = 100; v < 140; ++v)
    for (int u = 150; u < 170; ++u) m(u, v) = 255;
  const auto c = pipeline::mask_centre(depth.view(), m.view(), K);
  REQUIRE(c);
  const Eigen::Vector3f expect = K.back_project<float>(160.f, 120.f, 2.0f);
  CHECK((*c - expect).norm() < 0.02f);
  DepthImageMm none(K.width, K.height, 0);
  CHECK_FALSE(pipeline::mask_centre(none.view(), m.view(), K));
}

TEST_CASE("a detection that jumps away from the identified person is identified again") {
  // eval-pipeline: a cupboard door opened beside the user was detected for a
  // few frames instead of the user, and the tracker followed it as the user.
  auto& w = world();
  auto skeletons = [&](const Frame& f, MaskView, const track::Observation&) {
    return std::optional<Skeleton>(w.frame(std::size_t(f.index)).joints_cam);
  };
  // Frames 100-111: the detector returns the person's mask moved a third of the image away.
  auto moved = [](const Mask& m) {
    double su = 0, n = 0;
    for (int v = 0; v < m.height(); ++v)
      for (int u = 0; u < m.width(); ++u)
        if (m(u, v)) su += u, ++n;
    const int dx = su / std::max(n, 1.0) < m.width() / 2 ? m.width() / 3 : -m.width() / 3;
    Mask out(m.width(), m.height(), 0);
    for (int v = 0; v < m.height(); ++v)
      for (int u = 0; u < m.width(); ++u)
        if (m(u, v) && u + dx >= 0 && u + dx < m.width()) out(u + dx, v) = 255;
    return out;
  };
  auto detector = [&](const Frame& f) -> std::optional<Mask> {
    auto m = detect_person(f);
    if (m && f.index >= 100 && f.index < 112) return moved(*m);
    return m;
  };
  int asked_elsewhere = 0;
  // The person is the user; anything else cannot be told (as a blob cut by the border).
  auto identifier = [&](const Frame& f, MaskView mask) {
    const bool person = pipeline::mask_overlap(mask, w.frame(std::size_t(f.index)).mask.view()) > 0.5;
    asked_elsewhere += !person;
    return person ? pipeline::Identity{"user", true} : pipeline::Identity{"", false, false};
  };
  auto run = [&](double overlap, std::vector<pipeline::FrameOutcome>& moved_outcomes) {
    pipeline::TrackingLoopOptions o;
    o.new_person_overlap = overlap;
    pipeline::TrackingLoop loop(*w.model, detector, skeletons, identifier, pipeline::NoSink{}, o);
    SequenceSource src;
    bool tracked_after = false;
    const auto s = loop.run(src, [&](const pipeline::TrackingFrame& out) {
      if (out.index >= 100 && out.index < 112) moved_outcomes.push_back(out.outcome);
      if (out.index >= 112 && out.index < 130) tracked_after |= out.outcome == pipeline::FrameOutcome::tracked;
    });
    CHECK(tracked_after);
    return s;
  };
  REQUIRE(detect_person(w.frame(100).to_frame()));
  REQUIRE(pipeline::mask_overlap(moved(*detect_person(w.frame(100).to_frame())).view(), w.frame(100).mask.view()) < 0.2);
  std::vector<pipeline::FrameOutcome> with_rule, without;
  const auto s = run(0.2, with_rule);
  CHECK(s.jumps == 1);  // away from the user; coming back needs no jump: nobody was identified
  CHECK(asked_elsewhere == 3);
  REQUIRE(with_rule.size() == 3);  // frames 100, 104, 108
  for (auto o : with_rule) CHECK(o == pipeline::FrameOutcome::identifying);
  asked_elsewhere = 0;
  const auto off = run(0, without);
  CHECK(off.jumps == 0);
  CHECK(asked_elsewhere == 0);  // the moved blob was taken for the user
  REQUIRE(without.size() == 3);
  CHECK(std::count(without.begin(), without.end(), pipeline::FrameOutcome::identifying) == 0);
  pipeline::TrackingLoopOptions bad;
  bad.new_person_overlap = 1.5;
  CHECK_THROWS_AS(bad.validate(), ConfigError);
}

TEST_CASE("bad sources end the loop with a status, bad frames are skipped") {
  auto& w = world();
  auto none = [](const Frame&, MaskView, const track::Observation&) { return std::optional<Skeleton>(); };
  pipeline::TrackingLoopOptions opt;
  opt.max_consecutive_failures = 5;
  // a source that throws on every frame (a folder of truncated files)
  struct Throwing {
    int calls = 0;
    std::optional<Frame> next() {
      ++calls;
      throw FileError("frame.png", "truncated");
    }
  } throwing;
  pipeline::TrackingLoop a(*w.model, detect_person, none, pipeline::EveryoneIsTheUser{}, pipeline::NoSink{}, opt);
  const auto sa = a.run(throwing, [](const pipeline::TrackingFrame&) {});
  CHECK(sa.end == pipeline::LoopEnd::source_failed);
  CHECK(throwing.calls == 5);
  CHECK(sa.last_error.find("truncated") != std::string::npos);
  // a device that times out twice, then delivers an empty frame, then ends
  struct Device {
    int n = 0;
    FrameStatus next(Frame& f) {
      ++n;
      if (n <= 2) return FrameStatus::timeout;
      if (n == 3) {
        f = Frame{};
        f.intrinsics = Intrinsics::kinect_qvga();
        return FrameStatus::ok;
      }
      return FrameStatus::end_of_stream;
    }
  } device;
  pipeline::TrackingLoop b(*w.model, detect_person, none, pipeline::EveryoneIsTheUser{}, pipeline::NoSink{}, opt);
  int outs = 0;
  const auto sb = b.run(device, [&](const pipeline::TrackingFrame& out) {
    ++outs;
    CHECK(out.outcome == pipeline::FrameOutcome::bad_frame);
  });
  CHECK(sb.end == pipeline::LoopEnd::end_of_stream);
  CHECK(sb.bad_frames == 3);
  CHECK(outs == 1);
  // nobody to initialise from: no_skeleton, never tracked
  pipeline::TrackingLoop c(*w.model, detect_person, none);
  SequenceSource src;
  const auto sc = c.run(src, [](const pipeline::TrackingFrame& out) { return out.index < 100; });
  CHECK(sc.end == pipeline::LoopEnd::stopped_by_callback);
  CHECK(sc.tracked == 0);
  CHECK(sc.no_skeleton >= 1);
  pipeline::TrackingLoopOptions bad;
  bad.max_consecutive_failures = 0;
  CHECK_THROWS_AS(pipeline::TrackingLoop(*w.model, detect_person, none, pipeline::EveryoneIsTheUser{}, pipeline::NoSink{}, bad),
                  ConfigError);
}

TEST_CASE("each identified person keeps the body size the tracker learned on them") {
  auto& w = world();
  auto skeletons = [&](const Frame& f, MaskView, const track::Observation&) {
    return std::optional<Skeleton>(w.frame(std::size_t(f.index)).joints_cam);
  };
  std::string who = "ann";
  auto identifier = [&](const Frame&, MaskView) { return pipeline::Identity{who, true}; };
  pipeline::TrackingLoopOptions o;
  o.tracker.energy.optimise_scale = true;
  o.tracker.scale_learning_frames = 20;
  pipeline::TrackingLoop loop(*w.model, detect_person, skeletons, identifier, pipeline::NoSink{}, o);
  loop.tracker().set_scale(0.85);  // a wrong first guess: the rendered person is the template at g = 1
  CHECK(loop.size_of("ann").g == 0.85);
  // the first tracked frame of a pass: the tracker's learned size then
  std::optional<track::ScaleEstimate> first;
  auto pass = [&] {
    first.reset();
    SequenceSource src;
    return loop.run(src, [&](const pipeline::TrackingFrame& out) {
      if (out.outcome == pipeline::FrameOutcome::tracked && !first) first = loop.tracker().scale_estimate();
    });
  };
  const auto s1 = pass();
  REQUIRE(s1.tracked > 20);
  const auto ann = loop.size_of("ann");
  MESSAGE("ann: g " << ann.g << " after " << s1.tracked << " tracked frames (started at 0.85)");
  CHECK(ann.frames == 20);
  CHECK(ann.g == doctest::Approx(1.0).epsilon(0.04));
  REQUIRE(first);
  CHECK(first->frames <= 1);  // 0 when the first frame does not see every part

  who = "bob";  // somebody else: starts from the unknown person's size, ann's is kept
  pass();
  REQUIRE(first);
  CHECK(first->frames <= 1);  // 0 when the first frame does not see every part
  CHECK(loop.size_of("ann").g == ann.g);
  CHECK(loop.size_of("ann").frames == ann.frames);
  CHECK(loop.size_of("bob").frames == 20);
  CHECK(loop.size_of("carl").g == 0.85);  // nobody seen: the starting guess

  who = "ann";  // ann again: her size comes back
  pass();
  REQUIRE(first);
  CHECK(first->frames == 20);
}

TEST_CASE("a person with their own body (measure_person, set_body) is tracked with their model; others with the loop's") {
  auto& w = world();
  static const body::Human10 human;
  // The loop's model is 25 % too wide for the rendered person (the template at s = 0, g = 1).
  auto wide = std::make_shared<const body::BodyRig<body::Human10>>(human, body::RigOptions{0.25f});
  const track::TrackerModel<body::Human10> wide_model(wide, {}, test::sdf_cache());
  // ann is measured on one frame that sees all of her, from her true skeleton
  std::size_t whole = 0;
  for (std::size_t i = 0; i < w.seq->size() && !whole; ++i) {
    const auto& fr = w.frame(i);
    std::size_t n = 0;
    for (auto p : fr.mask.pixels()) n += p != 0;
    const auto& K = fr.intrinsics;
    bool inside = n > 2000;
    for (const auto& p : fr.joints_cam.positions) {
      const Eigen::Vector2f uv = K.project(p);
      inside = inside && uv.x() > 10 && uv.x() < float(K.width - 10) && uv.y() > 5 && uv.y() < float(K.height - 5);
    }
    if (inside) whole = i;
  }
  REQUIRE(whole > 0);
  const auto& f0 = w.frame(whole);
  const auto obs = track::Observation::from_depth(f0.depth_mm.view(), f0.mask.view(), f0.intrinsics);
  track::PersonBodyOptions po;
  po.shape.widths = {0.0, 0.25};
  po.sdf_cache = test::sdf_cache();
  auto ann_body = track::measure_person(human, std::span<const track::Observation>(&obs, 1), f0.joints_cam, po);
  CHECK(ann_body.width == 0.0);
  CHECK(ann_body.size.g == doctest::Approx(1.0).epsilon(0.03));
  CHECK(ann_body.size.frames == po.scale_frames);

  auto skeletons = [&](const Frame& f, MaskView, const track::Observation&) {
    return std::optional<Skeleton>(w.frame(std::size_t(f.index)).joints_cam);
  };
  std::string who = "ann";
  auto identifier = [&](const Frame&, MaskView) { return pipeline::Identity{who, true}; };
  pipeline::TrackingLoop loop(wide_model, detect_person, skeletons, identifier);  // the default: size learning
  const track::TrackerModel<body::Human10>* ann_model = ann_body.model.get();
  loop.set_body("ann", ann_body);
  REQUIRE(loop.body_of("ann") != nullptr);
  CHECK(loop.body_of("bob") == nullptr);
  CHECK(loop.size_of("ann").g == ann_body.size.g);
  pipeline::TrackingLoop<body::Human10, decltype(&detect_person), decltype(skeletons), decltype(identifier)> bad(
      wide_model, detect_person, skeletons, identifier);
  CHECK_THROWS_AS(bad.set_body("x", track::PersonBody<body::Human10>{}), ConfigError);  // no model

  // one pass each (every 4th frame: every 2nd gave errors within 0.001 m of
  // these); the mean joint error and the model tracked
  auto pass = [&](const track::TrackerModel<body::Human10>* expected) {
    double err = 0;
    int n = 0;
    SequenceSource src;
    loop.run(src, [&](const pipeline::TrackingFrame& out) {
      if (out.outcome != pipeline::FrameOutcome::tracked) return;
      CHECK(&loop.tracker().model() == expected);
      const auto gt = w.frame(std::size_t(out.index)).joints_cam;
      for (std::size_t j = 0; j < kJointCount; ++j) err += (out.skeleton->positions[j] - gt.positions[j]).norm() / kJointCount;
      ++n;
    });
    REQUIRE(n > 20);
    return err / n;
  };
  const double ann_err = pass(ann_model);
  CHECK(loop.size_of("ann").frames == 30);  // measured, then learned over the rest of the 30 frames
  CHECK(loop.size_of("ann").g == doctest::Approx(1.0).epsilon(0.04));
  who = "bob";
  const double bob_err = pass(&wide_model);
  who = "ann";
  const double ann_again = pass(ann_model);
  MESSAGE("mean joint error: ann with her own model " << ann_err << " m (again " << ann_again << "), bob with the 25 % wider model "
                                                     << bob_err << " m");
  CHECK(ann_err < 0.05);
  CHECK(ann_again < 0.05);  // with the g learned on the first pass
  CHECK(ann_err < bob_err);
  // a body set for the person tracked now is used at once
  who = "bob";
  (void)pass(&wide_model);
  loop.set_body("bob", ann_body);
  CHECK(&loop.tracker().model() == ann_model);
  CHECK(loop.size_of("bob").g == ann_body.size.g);
  CHECK(pass(ann_model) < bob_err);
}
