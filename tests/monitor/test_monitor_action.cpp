// Seed 6.2.1 + 7.2: object events found by the monitor's key-frame tracker
// start action segments in action::ActionStream. The skeletons come from the
// body module's procedural motions (a person standing, then drinking from a
// cup taken from the table), the classifier is trained on other body shapes.
#include <doctest/doctest.h>

#include <hamon/action/action_stream.hpp>
#include <hamon/action/eigen_joints_classifier.hpp>
#include <hamon/body.hpp>
#include <hamon/monitor/keyframe_tracker.hpp>
#include <hamon/monitor/to_action_event.hpp>

#include "test_support.hpp"

using namespace hamon;

namespace {

action::JointSequence sample(const body::MotionBody& mb, const body::Motion& m, double fps, int label) {
  auto seq = action::from_skeletons(body::sample_skeletons(mb, m, fps));
  seq.label = label;
  seq.name = "train";
  return seq;
}

}  // namespace

TEST_CASE("a cup picked up from the table (key-frame tracker) starts a drink segment in the action stream") {
  static const body::Human10 human;
  const body::BodyRig<body::Human10> rig(human);
  constexpr double fps = 30;
  // classifier: drink / reach forward / wave of three other body shapes
  std::vector<action::JointSequence> train;
  for (double g : {0.92, 1.0, 1.08}) {
    const auto mb = body::MotionBody::of(rig, g);
    train.push_back(sample(mb, body::motions::drink(mb, 3.0 + g), fps, 0));
    train.push_back(sample(mb, body::motions::reach_forward(mb, 3.0 + g), fps, 1));
    train.push_back(sample(mb, body::motions::wave(mb, 3.0 + g), fps, 2));
  }
  action::EigenJointsClassifierOptions co;
  co.layout = action::JointLayout::nite15();
  co.features.sampling = action::TemporalSampling::uniform;
  co.features.frames = 20;
  const auto clf = action::EigenJointsClassifier<>::fit(train, 3, co);

  action::ActionStreamOptions so;
  so.layout = action::JointLayout::nite15();
  so.class_names = {"drink", "reach", "wave"};
  so.train_fps = fps;
  so.object_rules = {{action::ObjectKind::cup, action::ObjectEventType::picked_up, {}, "", true}};
  action::ActionStream stream(clf, so);

  // the user (another shape): stands 2 s, drinks for 4 s, stands 2 s
  const auto mb = body::MotionBody::of(rig, 1.03);
  body::MotionSequence q;
  q.then(body::motions::stand(mb, 2)).then(body::motions::drink(mb, 4), 0.0).then(body::motions::stand(mb, 2));
  const body::Motion m = q.motion();
  const double pick_s = 2.2;  // the cup leaves the table as the hand starts to rise

  monitor::KeyFrameOptions ko;
  ko.missing_time_s = 1.0;
  monitor::KeyFrameTracker tracker(ko);
  monitor::ClusterShape cup, pillbox;
  cup.centroid_m << 0.0f, 0.0f, 1.0f, cup.extent_m << 0.08f, 0.08f, 0.10f, cup.points = 200, cup.label = "cup";
  pillbox.centroid_m << 0.3f, 0.0f, 1.0f, pillbox.extent_m << 0.08f, 0.05f, 0.03f, pillbox.points = 150, pillbox.label = "pillbox";

  std::vector<action::StreamDetection> detections;
  std::vector<monitor::WorkspaceEvent> events;
  for (int i = 0; double(i) / fps <= m.duration; ++i) {
    const double t = double(i) / fps;
    if (i % 3 == 0) {  // the workspace is observed at 10 Hz
      std::vector<monitor::ClusterShape> seen = {pillbox};
      if (t < pick_s) seen.push_back(cup);
      for (const auto& e : tracker.update(t, seen)) {
        events.push_back(e);
        if (const auto ae = monitor::to_action_event(e)) stream.push_event(*ae);
      }
    }
    for (auto& d : stream.push(body::skeleton_at(mb, m(t)), t)) detections.push_back(d);
  }
  for (auto& d : stream.finish()) detections.push_back(d);

  REQUIRE(events.size() == 1);
  CHECK(events[0].kind == monitor::EventKind::picked_up);
  const action::StreamDetection* drink = nullptr;
  for (const auto& d : detections)
    if (d.trigger == action::SegmentTrigger::hand_near_face || d.trigger == action::SegmentTrigger::object_event)
      drink = &d;
  REQUIRE(drink != nullptr);
  MESSAGE("object-started segment: " << drink->action << " " << drink->start_s << "-" << drink->end_s << " s");
  CHECK(drink->action == "drink");
  CHECK(drink->object_id == events[0].object_id);
  CHECK(drink->start_s >= pick_s - 0.5);
  CHECK(drink->start_s < pick_s + 2.0);
}
