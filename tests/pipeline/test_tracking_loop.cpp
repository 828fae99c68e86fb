// pipeline::TrackingLoop (seed 5.4): detection -> identification ->
// single-shot initialisation -> tracking with failure detection -> sink, on
// a rendered sequence, with strangers, a person leaving and bad sources.
#include <doctest/doctest.h>

#include <hamon/body.hpp>
#include <hamon/pipeline/tracking_loop.hpp>
#include <hamon/render.hpp>
#include <memory>

#include "test_support.hpp"

using namespace hamon;

namespace {

struct World {
  std::shared_ptr<const body::BodyRig<body::Human10>> rig;
  std::unique_ptr<track::TrackerModel<body::Human10>> model;
  std::unique_ptr<render::SyntheticSequence> seq;
};

World& world() {
  static World w = [] {
    World x;
    static const body::Human10 human;
    x.rig = std::make_shared<const body::BodyRig<body::Human10>>(human);
    x.model = std::make_unique<track::TrackerModel<body::Human10>>(x.rig);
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
    return x;
  }();
  return w;
}

// Frames of the rendered sequence, every `step`-th, as a plain frame source.
struct SequenceSource {
  std::size_t i = 0, step = 4;
  std::optional<Frame> next() {
    if (i >= world().seq->size()) return std::nullopt;
    auto f = world().seq->frame(i).to_frame();
    i += step;
    return f;
  }
};

// The detector of this test: the rendered person mask when enough of the person is in view.
std::optional<Mask> detect_person(const Frame& f) {
  auto m = world().seq->frame(std::size_t(f.index)).mask;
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
    Skeleton s = w.seq->frame(std::size_t(f.index)).joints_cam;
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
      const auto gt = w.seq->frame(std::size_t(out.index)).joints_cam;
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
  CHECK(err / tracked < 0.05);
}

TEST_CASE("a stranger raises the signal and is not tracked") {
  auto& w = world();
  auto skeletons = [&](const Frame& f, MaskView, const track::Observation&) {
    return std::optional<Skeleton>(w.seq->frame(std::size_t(f.index)).joints_cam);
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
