#include "hamon/action/action_stream.hpp"
#include "hamon/action/eigen_joints_classifier.hpp"
#include "hamon/action/msr_action3d.hpp"
#include "synthetic.hpp"
#include "test_support.hpp"

namespace ha = hamon::action;
using ha::test::Motion;

namespace {

constexpr double kFps = 30;

// A classifier of drink (hand to mouth), reach and wave, trained at 30 fps.
const ha::EigenJointsClassifier<>& synthetic_classifier() {
  static const auto clf = [] {
    hamon::Rng rng(21);
    std::vector<ha::JointSequence> train;
    const Motion ms[3] = {Motion::hand_to_mouth, Motion::reach, Motion::wave};
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 5; ++k) train.push_back(ha::test::labelled(ha::test::motion(ms[c], 26 + 2 * k, rng, 0.005f), c, "t"));
    ha::EigenJointsClassifierOptions o;
    o.layout = ha::JointLayout::nite15();
    o.features.sampling = ha::TemporalSampling::uniform;
    o.features.frames = 20;
    return ha::EigenJointsClassifier<>::fit(train, 3, o);
  }();
  return clf;
}

ha::ActionStreamOptions options() {
  ha::ActionStreamOptions o;
  o.layout = ha::JointLayout::nite15();
  o.class_names = {"drink", "reach", "wave"};
  o.train_fps = kFps;
  o.object_rules = {{ha::ObjectKind::cup, ha::ObjectEventType::picked_up, {}, "", true},
                    {ha::ObjectKind::pillbox, ha::ObjectEventType::picked_up, {0, 1}, "take_pill", true},
                    {ha::ObjectKind::cupboard, ha::ObjectEventType::opened, {1, 2}, "", false}};
  return o;
}

struct Script {
  std::vector<hamon::Skeleton> frames;
  void add(const std::vector<hamon::Skeleton>& s) { frames.insert(frames.end(), s.begin(), s.end()); }
  double now() const { return double(frames.size()) / kFps; }
};

template <class Stream>
std::vector<ha::StreamDetection> play(Stream& st, const Script& sc, const std::vector<ha::ObjectEvent>& events) {
  std::vector<ha::StreamDetection> out;
  std::size_t e = 0;
  for (std::size_t i = 0; i < sc.frames.size(); ++i) {
    const double t = double(i) / kFps;
    while (e < events.size() && events[e].time_s <= t) st.push_event(events[e++]);
    for (auto& d : st.push(sc.frames[i], t)) out.push_back(d);
  }
  for (auto& d : st.finish()) out.push_back(d);
  return out;
}

const ha::StreamDetection* find(const std::vector<ha::StreamDetection>& ds, const std::string& action) {
  for (const auto& d : ds)
    if (d.action == action) return &d;
  return nullptr;
}

int count(const std::vector<ha::StreamDetection>& ds, const std::string& action) {
  int n = 0;
  for (const auto& d : ds) n += d.action == action;
  return n;
}

}  // namespace

TEST_CASE("stream motion rules: idle, stand-to-sit, sit-to-stand on a synthetic stream") {
  hamon::Rng rng(1);
  Script sc;
  sc.add(ha::test::motion(Motion::idle, 90, rng, 0.004f));  // 0-3 s still
  const double sit_at = sc.now();
  sc.add(ha::test::motion(Motion::sit_down, 45, rng, 0.004f));  // 3-4.5 s
  auto seated = ha::test::motion(Motion::idle, 75, rng, 0.004f);
  for (auto& s : seated) s = ha::test::noisy(ha::test::pose(1.f), rng, 0.004f);
  sc.add(seated);
  const double stand_at = sc.now();
  sc.add(ha::test::motion(Motion::stand_up, 45, rng, 0.004f));
  sc.add(ha::test::motion(Motion::idle, 30, rng, 0.004f));
  ha::ActionStream st(synthetic_classifier(), options());
  const auto ds = play(st, sc, {});
  CHECK(count(ds, "idle") >= 2);
  const auto* s2 = find(ds, "stand_to_sit");
  REQUIRE(s2);
  CHECK(s2->trigger == ha::SegmentTrigger::height_change);
  CHECK(std::abs(s2->start_s - sit_at) < 0.6);
  const auto* s3 = find(ds, "sit_to_stand");
  REQUIRE(s3);
  CHECK(std::abs(s3->start_s - stand_at) < 0.6);
  CHECK(s3->start_s > s2->start_s);
  // Only one detection per change.
  CHECK(count(ds, "stand_to_sit") == 1);
}

TEST_CASE("stream idle rule: still under tracker jitter, a moving person, and an object interaction") {
  // 2 cm jitter per coordinate: single frames 0.5 s apart show about 0.09 m/s
  // of "speed" for a still joint, above the 0.08 m/s threshold; positions
  // averaged over motion_smoothing_s show a third of that.
  hamon::Rng rng(5);
  Script still;
  still.add(ha::test::motion(Motion::idle, 120, rng, 0.02f));  // 4 s
  {
    ha::ActionStream st(synthetic_classifier(), options());
    const auto found = play(st, still, {});
    const auto* d = find(found, "idle");
    REQUIRE(d);
    CHECK(d->start_s < 1.0);
    auto single = options();
    single.motion_smoothing_s = 0;  // the single-frame estimate misses it
    ha::ActionStream st0(synthetic_classifier(), single);
    CHECK(count(play(st0, still, {}), "idle") == 0);
  }
  // A person drifting sideways at 0.15 m/s with the same jitter is not idle.
  Script drift;
  for (int t = 0; t < 120; ++t) {
    auto s = ha::test::noisy(ha::test::pose(), rng, 0.02f);
    for (auto& p : s.positions) p.x() += 0.15f * float(t) / float(kFps);
    drift.frames.push_back(s);
  }
  {
    ha::ActionStream st(synthetic_classifier(), options());
    CHECK(count(play(st, drift, {}), "idle") == 0);
  }
  // Still for 5 s, with a cupboard opened at 0.5 s: the interaction's segment
  // (0.5 s + the mean training length) is not idle, the stillness after it is.
  Script hold;
  hold.add(ha::test::motion(Motion::idle, 150, rng, 0.004f));
  const ha::ObjectEvent ev{0.5, ha::ObjectKind::cupboard, ha::ObjectEventType::opened, 3};
  ha::ActionStream st(synthetic_classifier(), options());
  const auto ds = play(st, hold, {ev});
  const auto* open = find(ds, "reach");
  if (!open) open = find(ds, "wave");
  REQUIRE(open);
  CHECK(open->trigger == ha::SegmentTrigger::object_event);
  const auto* idle = find(ds, "idle");
  REQUIRE(idle);
  CHECK(idle->start_s >= open->end_s - 1e-6);
  CHECK(count(ds, "idle") == 1);
}

TEST_CASE("stream idle rule: a hand waving at 1.6 Hz is not idle, though the mean joint speed is low") {
  // The right hand swings 13 cm at 1.6 Hz for 4 s, every other joint still:
  // the mean over 15 joints of the 0.5 s displacement stays under the idle
  // threshold; the fastest joint over one smoothing step does not.
  hamon::Rng rng(13);
  Script sc;
  for (int t = 0; t < 120; ++t) {
    const float w = 0.7f + 0.15f * std::sin(2 * float(M_PI) * 1.6f * float(t) / float(kFps));
    sc.frames.push_back(ha::test::noisy(ha::test::pose(0, 0, 0, w), rng, 0.004f));
  }
  ha::ActionStream st(synthetic_classifier(), options());
  CHECK(count(play(st, sc, {}), "idle") == 0);
  auto mean_only = options();
  mean_only.idle_joint_speed_mps = 0;  // the mean alone calls it idle
  ha::ActionStream st0(synthetic_classifier(), mean_only);
  CHECK(count(play(st0, sc, {}), "idle") == 1);
  auto bad = options();
  bad.idle_joint_speed_mps = -1;
  CHECK_THROWS_AS(ha::ActionStream(synthetic_classifier(), bad), hamon::ConfigError);
}

TEST_CASE("stream height rule: a drop of twice the threshold in one movement is one stand_to_sit") {
  // A tall person: the torso falls 0.68 m over 1.5 s, holds, and rises again.
  hamon::Rng rng(9);
  Script sc;
  sc.add(ha::test::motion(Motion::idle, 30, rng, 0.004f));
  const double sit_at = sc.now();
  for (int t = 0; t < 45; ++t) {
    const float u = float(t) / 44.f, ramp = 0.5f * (1 - std::cos(float(M_PI) * u));
    sc.frames.push_back(ha::test::noisy(ha::test::pose(1.5f * ramp), rng, 0.004f));
  }
  for (int t = 0; t < 90; ++t) sc.frames.push_back(ha::test::noisy(ha::test::pose(1.5f), rng, 0.004f));
  const double stand_at = sc.now();
  for (int t = 0; t < 45; ++t) {
    const float u = float(t) / 44.f, ramp = 0.5f * (1 - std::cos(float(M_PI) * u));
    sc.frames.push_back(ha::test::noisy(ha::test::pose(1.5f * (1 - ramp)), rng, 0.004f));
  }
  sc.add(ha::test::motion(Motion::idle, 60, rng, 0.004f));
  ha::ActionStream st(synthetic_classifier(), options());
  const auto ds = play(st, sc, {});
  CHECK(count(ds, "stand_to_sit") == 1);
  CHECK(count(ds, "sit_to_stand") == 1);
  const auto* s2 = find(ds, "stand_to_sit");
  REQUIRE(s2);
  CHECK(std::abs(s2->start_s - sit_at) < 0.6);
  const auto* s3 = find(ds, "sit_to_stand");
  REQUIRE(s3);
  CHECK(std::abs(s3->start_s - stand_at) < 0.6);
}

TEST_CASE("stream: cup and pill-box events with the hand near the face") {
  hamon::Rng rng(2);
  for (const auto kind : {ha::ObjectKind::cup, ha::ObjectKind::pillbox}) {
    Script sc;
    sc.add(ha::test::motion(Motion::idle, 30, rng, 0.004f));
    const double event_at = sc.now();
    sc.add(ha::test::motion(Motion::idle, 15, rng, 0.004f));  // the hand goes to the object
    const double drink_at = sc.now();
    sc.add(ha::test::motion(Motion::hand_to_mouth, 30, rng, 0.004f));
    sc.add(ha::test::motion(Motion::idle, 40, rng, 0.004f));
    ha::ActionStream st(synthetic_classifier(), options());
    const auto ds = play(st, sc, {{event_at, kind, ha::ObjectEventType::picked_up, 7}});
    const auto* d = find(ds, kind == ha::ObjectKind::cup ? "drink" : "take_pill");
    REQUIRE(d);
    CHECK(d->label == 0);
    CHECK(d->object_id == 7);
    CHECK(d->hand_near_face);
    CHECK(d->trigger == ha::SegmentTrigger::hand_near_face);
    CHECK(std::abs(d->start_s - drink_at) < 0.6);
  }
}

TEST_CASE("stream: a cupboard event classifies among its classes; sliding window finds the wave") {
  hamon::Rng rng(3);
  Script sc;
  sc.add(ha::test::motion(Motion::idle, 20, rng, 0.004f));
  const double at = sc.now();
  sc.add(ha::test::motion(Motion::reach, 30, rng, 0.004f));
  const double wave_at = sc.now();
  sc.add(ha::test::motion(Motion::wave, 30, rng, 0.004f));
  const double wave_end = sc.now();
  sc.add(ha::test::motion(Motion::idle, 10, rng, 0.004f));
  ha::ActionStream st(synthetic_classifier(), options());
  const auto ds = play(st, sc, {{at, ha::ObjectKind::cupboard, ha::ObjectEventType::opened, 3}});
  const auto* r = find(ds, "reach");
  REQUIRE(r);
  CHECK(r->trigger == ha::SegmentTrigger::object_event);
  CHECK(r->start_s == doctest::Approx(at));
  auto so = options();
  so.sliding_window = true;
  so.hop_s = 0.1;
  ha::ActionStream sl(synthetic_classifier(), so);
  const auto dw = play(sl, sc, {});
  // Windows lying (almost) within the wave: most say "wave".
  int inside = 0, waves = 0;
  for (const auto& d : dw)
    if (d.trigger == ha::SegmentTrigger::sliding_window && d.start_s >= wave_at - 0.25 && d.end_s <= wave_end + 0.25) {
      ++inside;
      waves += d.action == "wave";
    }
  CHECK(inside >= 2);
  CHECK(2 * waves >= inside);
}

TEST_CASE("stream: bad input (short, missing joints, NaN, time order, joint count)") {
  hamon::Rng rng(4);
  auto opt = options();
  {
    // Stream shorter than the segment: classified with what there is, or dropped.
    ha::ActionStream st(synthetic_classifier(), opt);
    st.push_event({0.0, ha::ObjectKind::cupboard, ha::ObjectEventType::opened, 1});
    const auto f = ha::test::motion(Motion::reach, 2, rng);
    (void)st.push(f[0], 0.0);
    (void)st.push(f[1], 1.0 / kFps);
    CHECK(st.finish().empty());
    CHECK(st.dropped() == 1);
  }
  {
    // Frames without any known joint, and NaN joints, inside an event segment.
    ha::ActionStream st(synthetic_classifier(), opt);
    st.push_event({0.0, ha::ObjectKind::cupboard, ha::ObjectEventType::opened, 1});
    auto f = ha::test::motion(Motion::reach, 30, rng);
    for (int i = 5; i < 12; ++i) f[std::size_t(i)] = hamon::Skeleton{};  // tracking lost: confidence 0
    for (int i = 14; i < 16; ++i) f[std::size_t(i)][hamon::Joint::right_hand] = Eigen::Vector3f::Constant(NAN);
    std::vector<ha::StreamDetection> ds;
    for (int i = 0; i < 30; ++i)
      for (auto& d : st.push(f[std::size_t(i)], i / kFps)) ds.push_back(d);
    for (auto& d : st.finish()) ds.push_back(d);
    REQUIRE(ds.size() == 1);
    CHECK(ds[0].label >= 0);
    ha::ActionStream lost(synthetic_classifier(), opt);
    lost.push_event({0.0, ha::ObjectKind::cupboard, ha::ObjectEventType::opened, 1});
    for (int i = 0; i < 10; ++i) (void)lost.push(hamon::Skeleton{}, i / kFps);
    CHECK(lost.finish().empty());
    CHECK(lost.dropped() == 1);
  }
  ha::ActionStream st(synthetic_classifier(), opt);
  (void)st.push(ha::test::pose(), 1.0);
  CHECK_THROWS_AS((void)st.push(ha::test::pose(), 1.0), hamon::InputError);
  CHECK_THROWS_AS((void)st.push(Eigen::Matrix3Xf::Zero(3, 20), Eigen::VectorXf::Ones(20), 2.0), hamon::InputError);
  auto bad = opt;
  bad.class_names = {"one"};
  CHECK_THROWS_AS(ha::ActionStream(synthetic_classifier(), bad), hamon::ConfigError);
}

TEST_CASE("stream over concatenated MSR Action3D sequences with events at their starts") {
  HAMON_REQUIRE_DATA(dir, "msr-action3d");
  const int actions[3] = {11, 14, 16};  // two hand wave, forward kick, jogging
  std::vector<ha::JointSequence> train, test;
  for (int c = 0; c < 3; ++c)
    for (int subj : {1, 2, 3, 5, 7}) {
      char name[64];
      std::snprintf(name, sizeof name, "a%02d_s%02d_e01_skeleton3D.txt", actions[c], subj);
      if (!std::filesystem::exists(dir / "skeleton-real3d" / name)) continue;
      auto s = ha::read_msr_real3d(dir / "skeleton-real3d" / name);
      ha::repair(s, {.min_confidence = -1.f});
      s.label = c;
      (subj == 2 ? test : train).push_back(std::move(s));
    }
  REQUIRE(test.size() == 3);
  const auto clf = ha::EigenJointsClassifier<>::fit(train, 3, {});
  ha::ActionStreamOptions o;
  o.layout = ha::JointLayout::msr20();
  o.class_names = {"two_hand_wave", "forward_kick", "jogging"};
  o.train_fps = 15;
  o.idle_speed_mps = 0;  // MSR clips have no still periods to detect
  o.height_change_m = 10;
  o.object_rules = {{ha::ObjectKind::other, ha::ObjectEventType::moved, {}, "", false}};
  ha::ActionStream st(clf, o);
  // Stream: test[1], test[0], test[2], each started by an event.
  std::vector<ha::StreamDetection> ds;
  double t = 0;
  for (int k : {1, 0, 2}) {
    st.push_event({t, ha::ObjectKind::other, ha::ObjectEventType::moved, k});
    const auto& s = test[std::size_t(k)];
    for (Eigen::Index f = 0; f < s.frames(); ++f) {
      for (auto& d : st.push(s.frame(f), s.confidence.col(f), t)) ds.push_back(d);
      t += 1.0 / 15.0;
    }
  }
  for (auto& d : st.finish()) ds.push_back(d);
  REQUIRE(ds.size() == 3);
  int ok = 0;
  for (const auto& d : ds) ok += d.label == d.object_id;
  CHECK(ok >= 2);
}
