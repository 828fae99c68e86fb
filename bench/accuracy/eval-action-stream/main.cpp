// eval-action-stream: action recognition in continuous streams (seed section
// 6.2.1; hamon issue #6). Generates continuous skeleton streams from the
// body module's procedural motions - walk in, turn, sit down, sit still,
// drink (cup picked up), sit still, take a pill (pill box picked up), maybe
// wave (a distractor without event), stand up, turn, walk, open the cupboard
// (reach forward; cupboard opened), stand still - for TEST bodies whose size
// and limb proportions differ from the TRAINING bodies, at random headings,
// with skeleton jitter, missing joints (confidence 0), NaN joints and short
// tracking drop-outs. Object events come at the scripted action starts plus
// a random delay. action::ActionStream segments and classifies the stream;
// every detection is matched to the ground truth (same action, start within
// --tolerance s, each ground-truth action once) and the program reports
// per-action precision, recall and start-time error.
//
// Joints only: the streams use body::MotionBody joints (the ground truth that
// render::SyntheticSequence also reports as joints_cam) without rendering
// depth, which would cost ~100x more and is not read by the action module.
//
// Ends with: RESULT precision_pct=... recall_pct=... start_err_s=... (and per action)
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include <hamon/action.hpp>
#include <hamon/body/human10.hpp>
#include <hamon/body/motion.hpp>
#include <hamon/body/procedural_motion.hpp>
#include <hamon/core/random.hpp>

namespace ha = hamon::action;
namespace hb = hamon::body;
namespace mo = hamon::body::motions;
using hamon::Joint;
using hamon::kJointCount;

namespace {

constexpr double kPi = std::numbers::pi;

// A body of other proportions: limb lengths (upper arm + forearm, thigh +
// shin) and shoulder width scaled on top of the overall size g.
hb::MotionBody reshaped(hb::MotionBody mb, double arm, double leg, double shoulder) {
  auto off = mb.tree.offsets();
  for (int p : {3, 5}) off[std::size_t(p)] *= arm;       // elbows: upper-arm length
  for (int p : {7, 9}) off[std::size_t(p)] *= leg;       // knees: thigh length
  for (int p : {2, 4}) off[std::size_t(p)] *= shoulder;  // shoulder joints on the torso
  mb.tree = hb::HumanTree(off);
  for (Joint j : {Joint::left_hand, Joint::right_hand}) mb.joint_local[hamon::index(j)] *= arm;  // forearm
  for (Joint j : {Joint::left_foot, Joint::right_foot}) mb.joint_local[hamon::index(j)] *= leg;  // shin
  return mb;
}

struct Truth {
  std::string action;
  double start_s, end_s;
};
struct Stream {
  hb::Motion motion;
  std::vector<Truth> truth;
  std::vector<ha::ObjectEvent> events;
  hb::MotionBody body;
};

// One stream's script. Durations, order of drink / pill, the distractor and
// the event delays are drawn from rng.
Stream make_stream(const hb::MotionBody& mb, hamon::Rng& rng, double event_delay_s) {
  Stream s;
  s.body = mb;
  hb::MotionSequence q;
  double t = 0;
  auto add = [&](const hb::Motion& m, const char* action = nullptr, double blend = 0.3) {
    q.then(m, t == 0 ? 0 : blend);
    const double start = t;
    t += m.duration;
    if (action) s.truth.push_back({action, start, t});
    return start;
  };
  auto u = [&](double a, double b) { return rng.uniform(a, b); };
  auto event = [&](double at, ha::ObjectKind k, ha::ObjectEventType ty, int id) {
    s.events.push_back({at + u(0.0, event_delay_s), k, ty, id});
  };
  add(mo::walk(mb, u(2.0, 3.0), u(0.6, 0.9)));
  add(mo::turn_around(mb, 1.2, kPi / 2));
  add(mo::sit_down(mb, u(2.0, 3.0)), "sit_down");
  add(mo::sit_idle(mb, u(3.0, 5.0)), "idle");
  const bool pill_first = rng.uniform() < 0.5;
  for (int k = 0; k < 2; ++k) {
    const bool pill = (k == 0) == pill_first;
    const double at = add(mo::drink(mb, u(3.5, 5.5), true), pill ? "take_pill" : "drink");
    event(at, pill ? ha::ObjectKind::pillbox : ha::ObjectKind::cup, ha::ObjectEventType::picked_up, pill ? 2 : 1);
    add(mo::sit_idle(mb, u(3.0, 4.5)), "idle");
  }
  if (rng.uniform() < 0.5) add(mo::wave(mb, u(3.0, 4.0), true));  // a distractor: no event, no label
  add(mo::stand_up(mb, u(2.0, 3.0)), "stand_up");
  add(mo::turn_around(mb, 1.5, kPi));
  add(mo::walk(mb, u(2.0, 3.0), u(0.6, 0.9)));
  const double at = add(mo::reach_forward(mb, u(3.0, 4.5), u(1.1, 1.3)), "open_cupboard");
  event(at, ha::ObjectKind::cupboard, ha::ObjectEventType::opened, 3);
  add(mo::stand(mb, u(3.0, 5.0)), "idle");
  s.motion = hb::placed(q.motion(), u(-1, 1), u(-1, 1), u(-kPi, kPi));
  return s;
}

// Training sequences of the classifier's classes, from bodies other than the test ones.
std::vector<ha::JointSequence> training_set(const hb::MotionBody& base, double fps) {
  std::vector<ha::JointSequence> train;
  auto sample = [&](const hb::MotionBody& mb, const hb::Motion& m, int label) {
    auto seq = ha::from_skeletons(hb::sample_skeletons(mb, m, fps));
    seq.label = label;
    seq.name = "train";
    train.push_back(std::move(seq));
  };
  for (double g : {0.92, 1.0, 1.08})
    for (double yaw : {-0.6, 0.0, 0.6}) {
      auto mb = base;
      mb.scale = g;
      for (double dur : {3.5, 4.5}) {
        sample(mb, hb::placed(mo::drink(mb, dur + 0.5, true), 0, 0, yaw), 0);
        sample(mb, hb::placed(mo::reach_forward(mb, dur, 1.2), 0, 0, yaw), 1);
        sample(mb, hb::placed(mo::wave(mb, dur, yaw > 0), 0, 0, yaw), 2);
      }
    }
  return train;
}

struct Noise {
  double sigma_m = 0.015;     // per-joint jitter
  double missing = 0.03;      // probability a joint is unobserved (confidence 0, position 0)
  double nan = 0.005;         // probability a joint is NaN
  double dropout = 0.01;      // probability a frame starts a 3-frame tracking loss
};

struct Score {
  int truth = 0, detected = 0, matched_truth = 0, matched_det = 0;
  std::vector<double> start_err;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / double(v.size());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"eval-action-stream: action detection in continuous synthetic skeleton streams (seed 6.2.1): "
               "per-action precision, recall and start-time error"};
  int streams = 12;
  double fps = 15, tolerance_s = 2.0, event_delay_s = 0.6;
  std::uint64_t seed = 7;
  Noise noise;
  bool verbose = false, calibrate = true;
  int calib_streams = 6;
  app.add_option("--streams", streams, "test streams (spread over 4 test bodies)")->check(CLI::Range(1, 1000));
  app.add_option("--fps", fps, "stream and training frame rate")->check(CLI::Range(5.0, 60.0));
  app.add_option("--tolerance", tolerance_s, "a detection matches when its start is within this many seconds")->capture_default_str();
  app.add_option("--event-delay", event_delay_s, "object events come up to this late after the action start (uniform)")->capture_default_str();
  app.add_option("--sigma", noise.sigma_m, "joint jitter, metres")->capture_default_str();
  app.add_option("--missing", noise.missing, "fraction of joints unobserved (confidence 0)")->capture_default_str();
  app.add_option("--nan", noise.nan, "fraction of joints NaN")->capture_default_str();
  app.add_option("--dropout", noise.dropout, "per-frame probability of a 3-frame tracking loss")->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  app.add_flag("-v,--verbose", verbose, "print every detection and ground-truth action");
  app.add_flag("!--no-calibrate", calibrate, "keep ActionStream's default thresholds instead of calibrating them on training-body streams");
  app.add_option("--calib-streams", calib_streams, "training-body streams for the calibration")->check(CLI::Range(1, 1000));
  CLI11_PARSE(app, argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);

  try {
    const auto t0 = std::chrono::steady_clock::now();
    static const hb::Human10 human;
    const hb::BodyRig<hb::Human10> rig(human, hb::RigOptions{0.1f});
    const auto base = hb::MotionBody::of(rig, 1.0);

    // ---- the classifier: trained on 3 sizes x 3 headings of the template's proportions ----
    const auto train = training_set(base, fps);
    ha::EigenJointsClassifierOptions co;
    co.layout = ha::JointLayout::nite15();
    co.layout.up = {0.f, 0.f, 1.f};  // world frame, z up
    auto& f = co.features;
    f.sampling = ha::TemporalSampling::uniform;
    f.frames = 20;
    f.scale_from = co.layout.torso, f.scale_to = co.layout.neck;
    f.align_from = co.layout.left_hip, f.align_to = co.layout.right_hip;
    f.up = co.layout.up;
    const auto clf = ha::EigenJointsClassifier<>::fit(train, 3, co);
    const std::vector<std::string> class_names = {"drink", "reach", "wave"};

    // Segmented accuracy on clean sequences of the TEST bodies (the classifier alone).
    struct Shape { double g, arm, leg, shoulder; const char* name; };
    const Shape shapes[4] = {{0.86, 0.94, 1.0, 0.95, "small, short arms"},
                             {0.96, 1.06, 0.94, 1.05, "long arms, short legs"},
                             {1.04, 0.97, 1.08, 1.0, "long legs"},
                             {1.14, 1.03, 1.03, 1.1, "tall, broad"}};
    int seg_ok = 0, seg_n = 0;
    for (const auto& sh : shapes) {
      auto mb = reshaped(base, sh.arm, sh.leg, sh.shoulder);
      mb.scale = sh.g;
      const auto test = training_set(mb, fps);
      for (const auto& s : test) {
        const auto p = clf(s);
        seg_ok += p.label == s.label;
        ++seg_n;
        if (verbose && p.label != s.label)
          std::printf("segmented: %s body %s classified as %s (d %.3g %.3g %.3g)\n", class_names[std::size_t(s.label)].c_str(), sh.name,
                      class_names[std::size_t(p.label)].c_str(), p.distances[0], p.distances[1], p.distances[2]);
      }
    }
    std::printf("classifier alone: %d/%d clean segmented sequences of the test bodies correct\n", seg_ok, seg_n);

    // ---- the stream options: all three object rules classify among every class ----
    ha::ActionStreamOptions so;  // calibrated below
    so.layout = co.layout;
    so.class_names = class_names;
    so.train_fps = fps;
    so.object_rules = {{ha::ObjectKind::cup, ha::ObjectEventType::picked_up, {}, "", true},
                       {ha::ObjectKind::pillbox, ha::ObjectEventType::picked_up, {}, "", true},
                       {ha::ObjectKind::cupboard, ha::ObjectEventType::opened, {}, "", false}};
    // What an (event object, recognised class) pair means; anything else is a false detection.
    auto action_of = [&](const ha::StreamDetection& d) -> std::string {
      if (d.trigger == ha::SegmentTrigger::idle) return "idle";
      if (d.action == "stand_to_sit") return "sit_down";
      if (d.action == "sit_to_stand") return "stand_up";
      if (d.object_id == 1 && d.action == "drink") return "drink";
      if (d.object_id == 2 && d.action == "drink") return "take_pill";
      if (d.object_id == 3 && d.action == "reach") return "open_cupboard";
      return "wrong:" + d.action;
    };

    const std::vector<std::string> actions = {"drink", "take_pill", "open_cupboard", "sit_down", "stand_up", "idle"};
    struct Run {
      std::map<std::string, Score> score;
      std::size_t frames_total = 0, dropped = 0, wrong = 0;
      double stream_seconds = 0, process_s = 0;
      std::vector<double> ms_per_frame;
      // Overall F1 over the six actions (the calibration criterion).
      [[nodiscard]] double f1(const std::vector<std::string>& acts) const {
        int t = 0, d = 0, m = 0;
        for (const auto& [a, sc] : score) {
          d += sc.detected;
          if (std::find(acts.begin(), acts.end(), a) != acts.end()) t += sc.truth, m += sc.matched_truth;
        }
        const double P = d ? double(m) / d : 0, R = t ? double(m) / t : 0;
        return P + R > 0 ? 2 * P * R / (P + R) : 0;
      }
    };
    struct Body { hb::MotionBody mb; std::string name; };
    auto run_streams = [&](const std::vector<Body>& bodies, int streams, std::uint64_t seed, const ha::ActionStreamOptions& so,
                           bool verbose) {
    Run run;
    auto& score = run.score;
    auto& frames_total = run.frames_total;
    auto& dropped = run.dropped;
    auto& wrong = run.wrong;
    auto& stream_seconds = run.stream_seconds;
    auto& process_s = run.process_s;
    auto& ms_per_frame = run.ms_per_frame;
    hamon::Rng rng(seed);
    for (int k = 0; k < streams; ++k) {
      const auto& mb = bodies[std::size_t(k) % bodies.size()].mb;
      auto srng = rng.split();
      const auto st = make_stream(mb, srng, event_delay_s);
      ha::ActionStream stream(clf, so);
      std::vector<ha::StreamDetection> det;
      auto events = st.events;
      std::sort(events.begin(), events.end(), [](const auto& a, const auto& b) { return a.time_s < b.time_s; });
      std::size_t e = 0;
      int lost = 0;
      const auto tp = std::chrono::steady_clock::now();
      for (double t = 0; t <= st.motion.duration; t += 1.0 / fps) {
        while (e < events.size() && events[e].time_s <= t) stream.push_event(events[e++]);
        hamon::Skeleton s;
        if (lost == 0 && srng.uniform() < noise.dropout) lost = 3;
        if (lost > 0) {
          --lost;  // tracking lost: every joint confidence 0
        } else {
          const auto j = mb.joints(st.motion(t));
          for (std::size_t i = 0; i < kJointCount; ++i) {
            const double r = srng.uniform();
            if (r < noise.missing) continue;  // unobserved joint: (0,0,0), confidence 0
            Eigen::Vector3f p = j[i].cast<float>();
            for (int c = 0; c < 3; ++c) p[c] += float(srng.normal(0, noise.sigma_m));
            if (r < noise.missing + noise.nan) p.x() = std::numeric_limits<float>::quiet_NaN();
            s.positions[i] = p;
            s.confidence[i] = 1;
          }
        }
        const auto t1 = std::chrono::steady_clock::now();
        for (auto& d : stream.push(s, t)) det.push_back(d);
        ms_per_frame.push_back(1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
        ++frames_total;
      }
      for (auto& d : stream.finish()) det.push_back(d);
      process_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
      stream_seconds += st.motion.duration;
      dropped += stream.dropped();
      // ---- matching: greedy by start error, same action, within the tolerance ----
      std::vector<bool> used(st.truth.size(), false);
      std::vector<std::pair<double, std::pair<std::size_t, std::size_t>>> pairs;  // error, (det, truth)
      std::vector<std::string> dact(det.size());
      for (std::size_t i = 0; i < det.size(); ++i) {
        dact[i] = action_of(det[i]);
        for (std::size_t g = 0; g < st.truth.size(); ++g)
          if (st.truth[g].action == dact[i] && std::abs(det[i].start_s - st.truth[g].start_s) <= tolerance_s)
            pairs.push_back({std::abs(det[i].start_s - st.truth[g].start_s), {i, g}});
      }
      std::sort(pairs.begin(), pairs.end());
      std::vector<bool> dused(det.size(), false);
      for (const auto& [err, ig] : pairs) {
        if (dused[ig.first] || used[ig.second]) continue;
        dused[ig.first] = used[ig.second] = true;
        auto& sc = score[dact[ig.first]];
        ++sc.matched_det, ++sc.matched_truth;
        sc.start_err.push_back(det[ig.first].start_s - st.truth[ig.second].start_s);
      }
      for (const auto& g : st.truth) ++score[g.action].truth;
      for (std::size_t i = 0; i < det.size(); ++i) {
        if (dact[i].rfind("wrong:", 0) == 0) ++wrong;
        ++score[dact[i]].detected;
      }
      if (verbose) {
        std::printf("stream %d (%s): %.1f s\n", k, bodies[std::size_t(k) % bodies.size()].name.c_str(), st.motion.duration);
        for (std::size_t g = 0; g < st.truth.size(); ++g)
          std::printf("  truth %-14s %6.2f-%6.2f %s\n", st.truth[g].action.c_str(), st.truth[g].start_s, st.truth[g].end_s,
                      used[g] ? "found" : "MISSED");
        for (std::size_t i = 0; i < det.size(); ++i)
          std::printf("  det   %-14s %6.2f-%6.2f (%s, ratio %.2f) %s\n", dact[i].c_str(), det[i].start_s, det[i].end_s,
                      std::string(ha::to_string(det[i].trigger)).c_str(), det[i].ratio, dused[i] ? "" : "FALSE");
      }
    }
    return run;
    };

    // ---- calibration of the stream's motion-rule thresholds on TRAINING-body streams ----
    std::vector<Body> train_bodies, test_bodies;
    for (double g : {0.92, 1.0, 1.08}) {
      auto mb = base;
      mb.scale = g;
      char name[64];
      std::snprintf(name, sizeof name, "training body g %.2f", g);
      train_bodies.push_back({mb, name});
    }
    for (const auto& sh : shapes) {
      auto mb = reshaped(base, sh.arm, sh.leg, sh.shoulder);
      mb.scale = sh.g;
      char name[96];
      std::snprintf(name, sizeof name, "%s, g %.2f", sh.name, sh.g);
      test_bodies.push_back({mb, name});
    }
    if (calibrate) {
      // The idle thresholds (mean and fastest joint speed) and the
      // hand-near-face lead, chosen by overall F1 on streams of the training
      // bodies (another seed, the same sensor noise): never on the test
      // streams. The defaults come first, so they win ties.
      double best_f1 = -1;
      const auto base_so = so;
      std::printf("calibration on %d training-body streams (seed %llu):\n", calib_streams, (unsigned long long)(seed + 1000));
      for (float idle : {0.08f, 0.05f, 0.12f, 0.16f, 0.20f})
        for (float joint : {0.4f, 0.6f, 0.8f, 0.f})
          for (double lead : {0.7, 1.0, 1.4}) {
            auto c = base_so;
            c.idle_speed_mps = idle;
            c.idle_joint_speed_mps = joint;
            c.hand_face_lead_s = lead;
            const double f1 = run_streams(train_bodies, calib_streams, seed + 1000, c, false).f1(actions);
            if (verbose)
              std::printf("  idle_speed_mps %.2f idle_joint_speed_mps %.1f hand_face_lead_s %.1f: F1 %.3f\n", idle, joint, lead, f1);
            if (f1 > best_f1 + 1e-12) best_f1 = f1, so = c;
          }
      std::printf("chosen: idle_speed_mps %.2f idle_joint_speed_mps %.1f hand_face_lead_s %.1f (F1 %.3f)\n", so.idle_speed_mps,
                  so.idle_joint_speed_mps, so.hand_face_lead_s, best_f1);
    }
    const auto run = run_streams(test_bodies, streams, seed, so, verbose);
    const auto& score = run.score;
    const auto& frames_total = run.frames_total;
    const auto& dropped = run.dropped;
    const auto& wrong = run.wrong;
    const auto& stream_seconds = run.stream_seconds;
    const auto& process_s = run.process_s;
    const auto& ms_per_frame = run.ms_per_frame;

    // ---- report ----
    std::printf("eval-action-stream: %d streams (%.0f s, %zu frames at %.0f fps), 4 test bodies, %zu training sequences "
                "(3 sizes x 3 headings, template proportions); jitter %.3f m, %.1f %% joints missing, %.1f %% NaN, "
                "%.1f %% frames start a 3-frame loss; events up to %.1f s late; tolerance %.1f s\n",
                streams, stream_seconds, frames_total, fps, train.size(), noise.sigma_m, 100 * noise.missing,
                100 * noise.nan, 100 * noise.dropout, event_delay_s, tolerance_s);
    std::printf("\n| action | ground truth | detected | precision %% | recall %% | start error median s | mean |s| |\n"
                "|---|---|---|---|---|---|---|\n");
    int all_truth = 0, all_det = 0, all_mt = 0, all_md = 0;
    std::vector<double> all_err;
    std::string result;
    for (const auto& a : actions) {
      const auto it = score.find(a);
      const Score sc = it == score.end() ? Score{} : it->second;
      std::vector<double> abs_err;
      for (double x : sc.start_err) abs_err.push_back(std::abs(x));
      const double p = sc.detected ? 100.0 * sc.matched_det / sc.detected : 0, r = sc.truth ? 100.0 * sc.matched_truth / sc.truth : 0;
      std::printf("| %s | %d | %d | %.1f | %.1f | %+.2f | %.2f |\n", a.c_str(), sc.truth, sc.detected, p, r,
                  median(sc.start_err), mean(abs_err));
      all_truth += sc.truth, all_det += sc.detected, all_mt += sc.matched_truth, all_md += sc.matched_det;
      all_err.insert(all_err.end(), abs_err.begin(), abs_err.end());
      char buf[160];
      std::snprintf(buf, sizeof buf, " %s_p=%.1f %s_r=%.1f %s_err_s=%.2f", a.c_str(), p, a.c_str(), r, a.c_str(), mean(abs_err));
      result += buf;
    }
    for (const auto& [a, sc] : score)
      if (std::find(actions.begin(), actions.end(), a) == actions.end()) all_det += sc.detected;
    const double P = all_det ? 100.0 * all_md / all_det : 0, R = all_truth ? 100.0 * all_mt / all_truth : 0;
    std::printf("| all | %d | %d | %.1f | %.1f | | %.2f |\n", all_truth, all_det, P, R, mean(all_err));
    std::printf("misclassified event segments (counted as false detections): %zu; segments dropped: %zu\n", wrong, dropped);
    const double max_ms = ms_per_frame.empty() ? 0 : *std::max_element(ms_per_frame.begin(), ms_per_frame.end());
    std::printf("stream processing: mean %.3f ms / frame (max %.2f ms, a segment classified), %.0f x real time; total %.1f s\n",
                mean(ms_per_frame), max_ms,
                stream_seconds / std::max(process_s, 1e-9),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    std::printf("RESULT precision_pct=%.1f recall_pct=%.1f start_err_s=%.2f%s ms_per_frame=%.4f\n", P, R, mean(all_err),
                result.c_str(), mean(ms_per_frame));
  } catch (const hamon::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
