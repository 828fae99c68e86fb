// eval-pipeline: the integrated system (pipeline::ActivityMonitor) on
// several generated home scenes with ground truth (pipeline::HomeScenario),
// seed 3.7 + 4.4 + 5.4 + 6.2.1 + 7.2 end to end on one core.
//
// Scenes differ in the user's body (width s, size g), clothing, the order
// of drinking and pill intake, the camera heading and the sensor noise; the
// tracker's body model and the action classifier are built from a reference
// body, not the user's. Scores:
//   identified_pct  identification decisions that are right: the user named
//                   "user", the stranger raising the alert (the detected
//                   person's identity is read from the rendered person image);
//   user_tracked_pct frames with the user in view (whole body inside the
//                   image) that are tracked;
//   joint_err_m     mean joint error of the tracked user's skeleton;
//   user_acc10_pct  frames with the user in view whose tracked skeleton is
//                   within 0.1 m (mean joint error), lost frames counting
//                   as misses: unlike joint_err_m, tracking more of the hard
//                   frames cannot make it worse;
//   action_*        detected actions against the script's: same name, and
//                   the detected start within --tol-s of the true start or
//                   the intervals overlapping ("idle" is not scored);
//   event_*         object events (cup, pill box, cupboard door) by kind,
//                   object and time (within --tol-s);
//   fps             frames per second of the whole monitor, one thread;
//   stranger_signal_delay_s  median over scenes of the time from the stranger
//                   being in view (1500+ pixels) to the monitor's stranger
//                   signal (ActivityMonitorOptions::stranger_frames alerts);
//   user_stranger_frames  frames on which the user was signalled a stranger.
// Ends with `RESULT identified_pct=... joint_err_m=... action_f1_pct=... fps=...`.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include <hamon/forest/body_parts.hpp>
#include <hamon/io/image_file.hpp>
#include <hamon/io/opencv_image.hpp>
#include <hamon/io/pictures.hpp>
#include <hamon/monitor/door_monitor.hpp>
#include <hamon/pipeline/activity_monitor.hpp>
#include <hamon/pipeline/home_scenario.hpp>
#include <hamon/pipeline/side_view_detection.hpp>
#include <opencv2/imgproc.hpp>
#if defined(HAMON_HAVE_PCL)
#include <hamon/monitor/table_top_watcher.hpp>
#endif

namespace fs = std::filesystem;
using namespace hamon;

namespace {

struct Counts {
  int tp = 0, fp = 0, fn = 0;
  double dt_sum = 0;
  void add(const Counts& o) { tp += o.tp, fp += o.fp, fn += o.fn, dt_sum += o.dt_sum; }
  [[nodiscard]] double precision() const { return tp + fp ? 100.0 * tp / (tp + fp) : 100.0; }
  [[nodiscard]] double recall() const { return tp + fn ? 100.0 * tp / (tp + fn) : 100.0; }
  [[nodiscard]] double f1() const {
    const double p = precision(), r = recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
};

struct SceneScore {
  std::string name;
  int id_right = 0, id_decisions = 0, user_view = 0, user_tracked = 0, user_acc10 = 0, frames = 0;
  int user_alerts = 0, stranger_named = 0;  ///< the two kinds of wrong identification decision
  bool stranger_alert = false;
  double stranger_in_view_s = -1, stranger_signal_s = -1;  ///< first frame 1500+ stranger pixels; first stranger signal
  int user_stranger_frames = 0;                            ///< frames that signal "stranger" on the user
  std::map<std::string, int> untracked;  ///< frames with the user in view but not tracked, by outcome
  double err_sum = 0, seconds = 0;
  int err_n = 0;
  Counts actions, events;
  std::vector<std::string> log;
};

Counts score_actions(const std::vector<pipeline::ScriptedAction>& truth, const std::vector<action::StreamDetection>& found,
                     double tol_s, std::vector<std::string>& log) {
  Counts c;
  std::vector<bool> used(truth.size(), false);
  for (const auto& d : found) {
    if (d.action == "idle") continue;
    int best = -1;
    double bdt = 1e9;
    for (std::size_t g = 0; g < truth.size(); ++g) {
      const auto& t = truth[g];
      if (used[g] || t.name != d.action) continue;
      const double dt = std::abs(d.start_s - t.start_s);
      const bool overlap = d.start_s < t.end_s && d.end_s > t.start_s;
      if ((dt <= tol_s || overlap) && dt < bdt) bdt = dt, best = int(g);
    }
    char line[160];
    std::snprintf(line, sizeof line, "    action %-14s %6.1f-%6.1f s  %s", d.action.c_str(), d.start_s, d.end_s,
                  best >= 0 ? "match" : "FALSE");
    log.emplace_back(line);
    if (best >= 0) used[std::size_t(best)] = true, ++c.tp, c.dt_sum += bdt;
    else ++c.fp;
  }
  for (std::size_t g = 0; g < truth.size(); ++g)
    if (!used[g]) {
      ++c.fn;
      log.push_back("    action " + truth[g].name + " MISSED");
    }
  return c;
}

Counts score_events(const std::vector<pipeline::ScriptedObjectEvent>& truth, const std::vector<monitor::WorkspaceEvent>& found,
                    double tol_s, bool have_table, std::vector<std::string>& log) {
  Counts c;
  std::vector<bool> used(truth.size(), false);
  for (const auto& e : found) {
    if (e.kind == monitor::EventKind::door_left_open) continue;  // a consequence of door_opened, not in the script
    int best = -1;
    double bdt = tol_s;
    for (std::size_t g = 0; g < truth.size(); ++g) {
      const auto& t = truth[g];
      if (used[g] || t.kind != e.kind || t.object != e.label) continue;
      const double dt = std::abs(e.time_s - t.time_s);
      if (dt <= bdt) bdt = dt, best = int(g);
    }
    char line[160];
    std::snprintf(line, sizeof line, "    event  %-12s %-9s %6.1f s  %s", monitor::to_string(e.kind), e.label.c_str(), e.time_s,
                  best >= 0 ? "match" : "FALSE");
    log.emplace_back(line);
    if (best >= 0) used[std::size_t(best)] = true, ++c.tp, c.dt_sum += bdt;
    else ++c.fp;
  }
  for (std::size_t g = 0; g < truth.size(); ++g) {
    if (used[g]) continue;
    if (!have_table && truth[g].object != "cupboard") continue;  // no table-top monitor in a build without PCL
    ++c.fn;
    log.push_back(std::string("    event  ") + monitor::to_string(truth[g].kind) + " " + truth[g].object + " MISSED");
  }
  return c;
}

// A timeline of one scene: the script's actions (grey) and the detected ones (colour).
ColorImage timeline(const pipeline::HomeScenarioTruth& truth, const std::vector<action::StreamDetection>& found,
                    const std::vector<monitor::WorkspaceEvent>& events) {
  const std::vector<std::string> names = {"stand_to_sit", "drink", "take_pill", "sit_to_stand", "open_cupboard", "idle"};
  const int left = 120, width = 900, row = 34, H = row * int(names.size() + 1) + 40;
  const double span = truth.duration_s;
  cv::Mat m(H, left + width + 20, CV_8UC3, cv::Scalar(255, 255, 255));
  auto x = [&](double t) { return left + int(width * std::clamp(t / span, 0.0, 1.0)); };
  for (std::size_t r = 0; r < names.size(); ++r) {
    const int y = 20 + int(r) * row;
    cv::putText(m, names[r], {6, y + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    for (const auto& a : truth.actions)
      if (a.name == names[r]) cv::rectangle(m, {x(a.start_s), y + 2}, {x(a.end_s), y + 13}, cv::Scalar(170, 170, 170), cv::FILLED);
    for (const auto& d : found)
      if (d.action == names[r]) cv::rectangle(m, {x(d.start_s), y + 15}, {x(d.end_s), y + 28}, cv::Scalar(40, 120, 230), cv::FILLED);
  }
  const int ye = 20 + int(names.size()) * row;
  cv::putText(m, "objects", {6, ye + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (const auto& e : truth.events) cv::line(m, {x(e.time_s), ye + 2}, {x(e.time_s), ye + 13}, cv::Scalar(120, 120, 120), 2);
  for (const auto& e : events) cv::line(m, {x(e.time_s), ye + 15}, {x(e.time_s), ye + 28}, cv::Scalar(30, 160, 30), 2);
  for (int s = 0; s <= int(span); s += 5) {
    cv::line(m, {x(s), H - 22}, {x(s), H - 16}, cv::Scalar(0, 0, 0), 1);
    cv::putText(m, std::to_string(s) + "s", {x(s) - 8, H - 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::putText(m, "grey: script   blue: detected actions   green: object events", {left, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return io::image_from<Rgb8>(m);
}

// Scene k's variation of the home scenario.
pipeline::HomeScenarioOptions variation(int k, double fps) {
  pipeline::HomeScenarioOptions o;
  o.fps = fps;
  o.seed = std::uint64_t(101 + k);
  const float widths[] = {0.10f, 0.0f, 0.2f, 0.05f, 0.15f, -0.05f};
  const double scales[] = {1.0, 0.95, 1.05, 0.98, 1.02, 0.93};
  const double yaws[] = {0.25, 0.18, 0.30, 0.22, 0.27, 0.20};
  const Rgb8 tops[] = {{200, 40, 40}, {40, 90, 200}, {220, 200, 60}, {120, 40, 160}, {230, 120, 30}, {30, 150, 150}};
  const Rgb8 bottoms[] = {{40, 40, 120}, {60, 60, 60}, {30, 30, 90}, {120, 100, 70}, {50, 50, 50}, {90, 30, 30}};
  const std::size_t i = std::size_t(k) % 6;
  o.user_width = widths[i];
  o.user_scale = scales[i];
  o.camera_yaw_rad = yaws[i];
  o.user_outfit = pipeline::HomeScenarioOptions::outfit(tops[i], bottoms[i]);
  o.pill_first = k % 2 == 1;
  o.drink_s = 5.0 + 0.5 * (k % 3);
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"eval-pipeline: the integrated monitor on generated home scenes with ground truth"};
  int scenes = 4;
  double fps = 15, tol_s = 2.0;
  std::string model_path = HAMON_MODEL_DIR "/body_parts.hbp", out_dir = "eval-pipeline-out";
  bool verbose = false;
  float side_view_deg = pipeline::IdentificationLoopOptions{}.side_view_deg;
  int head_border_px = 0, cut_border_px = pipeline::DetectionLoopOptions{}.cut_border_px;
  double map_mask_iou = pipeline::DetectionLoopOptions{}.map_mask_min_iou;
  std::vector<double> trace;
  std::string frames_csv;
  double overlap_threshold = pipeline::TrackingLoopOptions{}.tracker.overlap_threshold;
  app.add_option("--scenes", scenes, "number of scenes")->check(CLI::Range(1, 12));
  app.add_option("--fps", fps, "frame rate of the scenes")->check(CLI::Range(5.0, 30.0));
  app.add_option("--tol-s", tol_s, "time tolerance of actions and events, seconds");
  app.add_option("--model", model_path, "body-part forest");
  app.add_option("-o,--out", out_dir, "folder for the timeline pictures");
  app.add_flag("-v,--verbose", verbose, "print every detection and its match");
  app.add_option("--side-view-deg", side_view_deg, "IdentificationLoopOptions::side_view_deg (0: profile views judged too)")
      ->check(CLI::Range(0.0, 90.0));
  app.add_option("--head-border-px", head_border_px, "camera_detection's border rule (0: whole people only)")->check(CLI::Range(0, 20));
  app.add_option("--cut-border-px", cut_border_px, "DetectionLoopOptions::cut_border_px (0: the first method that finds anyone wins)")
      ->check(CLI::Range(0, 20));
  app.add_option("--map-mask-iou", map_mask_iou, "DetectionLoopOptions::map_mask_min_iou (0: motion people keep motion's mask)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--frames-csv", frames_csv,
                 "write one row per frame: scene, time, outcome, who, in view, joint error, worst joint and its error, overlap");
  app.add_option("--overlap-threshold", overlap_threshold, "TrackerOptions::overlap_threshold of the tracking loop")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--trace", trace, "scene t0 t1: print every frame of scene's [t0, t1] s")->expected(3);
  bool side_view = true, decisions = false;
  std::string templates_path;
  app.add_flag("--decisions", decisions, "print every identification decision (who, orientation, scores)");
  float sure_widening = 1.5f;
  app.add_flag("--side-view,!--no-side-view", side_view,
               "LINEMOD templates judge the side views of both head tests (pipeline/side_view_detection.hpp; default on)");
  app.add_option("--templates", templates_path, "LINEMOD template cache for --side-view (default: OUT/linemod-templates.yml.gz; built when missing)");
  app.add_option("--sure-widening", sure_widening, "--side-view: below this shoulder/head ratio the templates decide")
      ->check(CLI::Range(1.15, 5.0));
  bool fixed_size = false, enrol_body = false;
  app.add_flag("--fixed-size", fixed_size, "the tracker keeps the reference body's size g = 1 (no size learning: the old loop)");
  app.add_flag("--enrol-body,!--no-enrol-body", enrol_body,
               "enrolment measures the user's own width s and size g, tracked with their own model (default off: "
               "it tracks more frames but not more of them well, docs/pipeline.md)");
  std::vector<double> enrol_widths = track::PersonBodyOptions{}.shape.widths;
  app.add_option("--enrol-widths", enrol_widths, "--enrol-body: the candidate widths s")->check(CLI::Range(-0.85, 4.0));
  int enrol_scale_frames = track::PersonBodyOptions{}.scale_frames;
  app.add_option("--enrol-scale-frames", enrol_scale_frames,
                 "--enrol-body: the measured g counts as this many learned frames (>= 30: fixed)")->check(CLI::Range(1, 1000));
  CLI11_PARSE(app, argc, argv);
  try {
    fs::create_directories(out_dir);
    const auto parts = forest::BodyPartClassifier::load(model_path);
    // The reference body: the tracker's model and the action training data.
    const pipeline::HomeScenario reference{pipeline::HomeScenarioOptions{}};
    const track::TrackerModel<body::Human10> model(reference.user_rig(), {}, fs::path(out_dir) / "sdf-cache");
    const auto classifier = pipeline::home_action_classifier(*reference.user_rig(), fps);
    std::optional<detect::LinemodVerifier> templates;
    if (side_view) {
      cv::setNumThreads(1);  // one core, as the rest of the loop
      if (templates_path.empty()) templates_path = (fs::path(out_dir) / "linemod-templates.yml.gz").string();
      bool rebuilt = false;
      const auto t_lm = std::chrono::steady_clock::now();
      TerminalProgressBar bar;
      templates = pipeline::side_view_templates(templates_path, [&](std::size_t d, std::size_t n, std::string_view w) { bar(d, n, w); },
                                                &rebuilt);
      std::printf("side views: %d LINEMOD templates %s %s in %.1f s\n", templates->size(), rebuilt ? "built and cached to" : "read from",
                  templates_path.c_str(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t_lm).count());
    }
#if defined(HAMON_HAVE_PCL)
    const bool have_table = true;
#else
    const bool have_table = false;
#endif
    std::vector<SceneScore> results;
    double total_frames = 0, total_seconds = 0;
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> csv(nullptr, &std::fclose);
    if (!frames_csv.empty()) {
      csv.reset(std::fopen(frames_csv.c_str(), "w"));
      if (!csv) throw FileError(frames_csv, "cannot open for writing");
      std::fprintf(csv.get(), "scene,t_s,outcome,who,in_view,joint_err_m,worst_joint,worst_err_m,overlap\n");
    }
    for (int k = 0; k < scenes; ++k) {
      const pipeline::HomeScenario scene(variation(k, fps));
      SceneScore sc;
      char nm[64];
      std::snprintf(nm, sizeof nm, "scene%d (s=%.2f g=%.2f%s)", k, scene.options().user_width, scene.options().user_scale,
                    scene.options().pill_first ? ", pill first" : "");
      sc.name = nm;
      pipeline::DetectionLoopOptions detection_options;
      detection_options.cut_border_px = cut_border_px;
      detection_options.map_mask_min_iou = map_mask_iou;
      pipeline::ActivityMonitorOptions mo;
      mo.actions = pipeline::home_stream_options(fps);
      mo.identification.side_view_deg = side_view_deg;
      if (fixed_size) mo.tracking.tracker = track::TrackerOptions{};
      mo.tracking.tracker.overlap_threshold = overlap_threshold;
      mo.person_body.sdf_cache = fs::path(out_dir) / "sdf-cache";
      mo.person_body.scale_frames = enrol_scale_frames;
      mo.person_body.shape.widths = enrol_widths;
      // The per-scene run over either detection chain (their loop types differ).
      const auto run_scene = [&](auto detection) {
        pipeline::ActivityMonitor<body::Human10, decltype(detection)> system(model, parts, classifier, mo, std::move(detection));
        const auto e = scene.enrolment_frame();
        if (enrol_body) {
          static const body::Human10 human;
          const auto t_enrol = std::chrono::steady_clock::now();
          system.enrol("user", e.to_frame(), e.mask.view(), human);
          const auto* b = system.body_of("user");
          std::printf("  enrolment measured the user: s = %.2f, g = %.3f (true %.2f, %.3f) in %.1f s\n", b->width, b->size.g,
                      scene.options().user_width, scene.options().user_scale,
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_enrol).count());
        } else {
          system.enrol("user", e.to_frame(), e.mask.view());
        }
        monitor::DoorWatcher door(scene.cupboard());
        system.watch(door);
#if defined(HAMON_HAVE_PCL)
        monitor::TableTopWatcher table(scene.side_table());
        system.watch(table);
#endif
        auto seq = scene.sequence();
        const Transformf world_T_camera = scene.world_T_camera().cast<float>();
        std::vector<action::StreamDetection> found;
        std::vector<monitor::WorkspaceEvent> events;
        std::printf("%s: %zu frames\n", sc.name.c_str(), seq.size());
        std::fflush(stdout);
        for (std::size_t i = 0; i < seq.size(); ++i) {
          const auto sf = seq.frame(i);
          const Frame f = sf.to_frame();
          const auto t0 = std::chrono::steady_clock::now();
          const auto out = system(f, world_T_camera);
          sc.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          ++sc.frames;
          for (const auto& d : out.actions) found.push_back(d);
          for (const auto& ev : out.object_events) events.push_back(ev);
          const auto& t = out.tracking;
          // who is the detected person: the rendered person index under its mask
          int who = 0;
          if (t.mask) {
            std::size_t n1 = 0, n2 = 0;
            for (int v = 0; v < sf.person.height(); ++v)
              for (int u = 0; u < sf.person.width(); ++u)
                if ((*t.mask)(u, v)) n1 += sf.person(u, v) == 1, n2 += sf.person(u, v) == 2;
            who = n1 >= n2 && n1 > 0 ? 1 : n2 > 0 ? 2 : 0;
          }
          if (decisions && out.identification && who != 0) {
            const auto& r = *out.identification;
            // "-" where the frame gave no value (no body decision: the score is the sentinel -1e30)
            const auto num = [](double v) {
              char b[32] = "-";
              if (std::isfinite(v) && v > -1e29) std::snprintf(b, sizeof b, "%.2f", v);
              return std::string(b);
            };
            std::printf("    decision t=%.2f %s -> %s%s: orientation %.0f deg%s, body score %s rms %s, colour rms %s\n", f.timestamp_s,
                        who == 1 ? "user" : "stranger", pipeline::to_string(r.status), r.identified() ? (" " + r.name).c_str() : "",
                        r.orientation_deg.value_or(std::numeric_limits<float>::quiet_NaN()), r.side_view ? " (profile)" : "",
                        num(r.body.score).c_str(), num(r.body_rms).c_str(), num(r.colour_rms).c_str());
          }
          if (out.identification && who != 0 &&
              (out.identification->identified() || out.identification->alert())) {
            ++sc.id_decisions;
            const bool right = who == 1 ? out.identification->identified() && out.identification->name == "user"
                                        : out.identification->alert();
            sc.id_right += right;
            if (!right) {
              (who == 1 ? sc.user_alerts : sc.stranger_named) += 1;
              char buf[200];
              std::snprintf(buf, sizeof buf,
                            "  wrong identification t=%.2f s: the %s %s (body score %.2f, rms %.2f, orientation %.0f deg, "
                            "colour rms %.2f)",
                            f.timestamp_s, who == 1 ? "user" : "stranger",
                            who == 1 ? "raised the alert" : ("named " + out.identification->name).c_str(),
                            out.identification->body.score, out.identification->body_rms,
                            out.identification->orientation_deg.value_or(std::numeric_limits<float>::quiet_NaN()),
                            out.identification->colour_rms);
              sc.log.push_back(buf);
            }
            if (who == 2 && out.identification->alert()) sc.stranger_alert = true;
          }
          // the user in view: some of the body seen, no joint outside the image
          std::size_t user_px = 0, stranger_px = 0;
          for (int v = 0; v < sf.person.height(); ++v)
            for (int u = 0; u < sf.person.width(); ++u) user_px += sf.person(u, v) == 1, stranger_px += sf.person(u, v) == 2;
          bool inside = user_px > 1500;
          for (const auto& p : sf.joints_cam.positions) {
            const double u = sf.intrinsics.fx * p.x() / p.z() + sf.intrinsics.cx, v = sf.intrinsics.fy * p.y() / p.z() + sf.intrinsics.cy;
            inside = inside && p.z() > 0 && u >= 0 && v >= 0 && u < sf.intrinsics.width && v < sf.intrinsics.height;
          }
          if (sc.stranger_in_view_s < 0 && stranger_px > 1500) sc.stranger_in_view_s = f.timestamp_s;
          if (out.stranger()) {
            if (who == 1) ++sc.user_stranger_frames;
            if (who == 2 && sc.stranger_signal_s < 0) sc.stranger_signal_s = f.timestamp_s;
          }
          if (inside) {
            ++sc.user_view;
            const bool ok = t.outcome == pipeline::FrameOutcome::tracked && who == 1;
            sc.user_tracked += ok;
            if (!ok) ++sc.untracked[t.outcome == pipeline::FrameOutcome::tracked ? "tracked_not_user" : pipeline::to_string(t.outcome)];
          }
          double err = std::numeric_limits<double>::quiet_NaN(), worst_err = err;
          std::size_t worst = 0;
          if (t.skeleton && who == 1) {
            err = 0, worst_err = 0;
            for (std::size_t j = 0; j < kJointCount; ++j) {
              const double e_j = (t.skeleton->positions[j] - sf.joints_cam.positions[j]).norm();
              err += e_j / kJointCount;
              if (e_j > worst_err) worst_err = e_j, worst = j;
            }
            sc.err_sum += err, ++sc.err_n;
            sc.user_acc10 += inside && t.outcome == pipeline::FrameOutcome::tracked && err < 0.1;
          }
          if (csv)
            std::fprintf(csv.get(), "%d,%.3f,%s,%d,%d,%.4f,%s,%.4f,%.3f\n", k, f.timestamp_s, pipeline::to_string(t.outcome), who,
                         int(inside), err, std::isnan(err) ? "-" : std::string(kJointNames[worst]).c_str(), worst_err, t.overlap);
          if (trace.size() == 3 && int(trace[0]) == k && f.timestamp_s >= trace[1] && f.timestamp_s <= trace[2]) {
            const auto& d = out.detection;
            int u0 = 1 << 20, v0 = 1 << 20, u1 = -1, v1 = -1;
            if (t.mask)
              for (int v = 0; v < t.mask->height(); ++v)
                for (int u = 0; u < t.mask->width(); ++u)
                  if ((*t.mask)(u, v)) u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u), v1 = std::max(v1, v);
            char box[96] = "";
            if (u1 >= 0) std::snprintf(box, sizeof box, " box [%d-%d]x[%d-%d]", u0, u1, v0, v1);
            std::printf("    t=%6.2f %-12s who=%d %s det=%s%s id=%s%s\n", f.timestamp_s, pipeline::to_string(t.outcome), who,
                        inside ? "in-view" : (user_px > 0 ? "partial" : "absent"),
                        d ? (d->found() && d->person ? detect::to_string(d->person->method) : "none") : "-", box,
                        t.identity ? (t.identity->decided ? t.identity->name.c_str() : "undecided") : "-",
                        out.identification ? (out.identification->identified() ? " (id ran: named)"
                                              : out.identification->alert() ? " (id ran: alert)" : " (id ran: unsure)")
                                           : "");
          }
          if (i % std::size_t(5 * fps) == 0) {
            std::printf("  t=%5.1f s  %-12s %zu actions %zu events\n", f.timestamp_s, pipeline::to_string(t.outcome), found.size(),
                        events.size());
            std::fflush(stdout);
          }
        }
        for (auto& d : system.finish()) found.push_back(d);
        sc.actions = score_actions(scene.truth().actions, found, tol_s, sc.log);
        sc.events = score_events(scene.truth().events, events, tol_s, have_table, sc.log);
        if (verbose)
          for (const auto& l : sc.log) std::printf("%s\n", l.c_str());
        io::write_image(fs::path(out_dir) / ("timeline_" + std::to_string(k) + ".png"), timeline(scene.truth(), found, events));
        std::printf("  identification %d/%d right (user alerted %d, stranger named %d)%s, stranger in view %.1f s, "
                    "signalled %.1f s, user signalled a stranger on %d frames, user tracked %d/%d frames (%d within 0.1 m), "
                    "joint error %.3f m, actions P %.0f R %.0f, events P %.0f R %.0f, %lld jumps to another detection, %.1f fps\n",
                    sc.id_right, sc.id_decisions, sc.user_alerts, sc.stranger_named,
                    sc.stranger_alert ? " (stranger alert raised)" : "", sc.stranger_in_view_s, sc.stranger_signal_s,
                    sc.user_stranger_frames, sc.user_tracked,
                    sc.user_view, sc.user_acc10, sc.err_n ? sc.err_sum / sc.err_n : 0.0, sc.actions.precision(), sc.actions.recall(),
                    sc.events.precision(), sc.events.recall(), static_cast<long long>(system.summary().jumps),
                    sc.frames / std::max(1e-9, sc.seconds));
        std::printf("  user in view but not tracked:");
        for (const auto& [outcome, n] : sc.untracked) std::printf(" %s %d", outcome.c_str(), n);
        std::printf("\n");
        if (const auto size = system.size_of("user"); size.frames > 0)
          std::printf("  the user's size in the tracker: g = %.3f, %d frames behind it (true %.3f, the model's 1)\n", size.g,
                      size.frames, scene.options().user_scale);
        total_frames += sc.frames, total_seconds += sc.seconds;
        results.push_back(std::move(sc));
      };
      if (templates)
        run_scene(pipeline::side_view_camera_detection(*templates, detection_options, head_border_px, sure_widening));
      else
        run_scene(pipeline::camera_detection(detection_options, head_border_px));
    }

    Counts actions, events;
    int id_right = 0, id_dec = 0, view = 0, tracked = 0, acc10 = 0, err_n = 0, strangers = 0, user_stranger = 0;
    std::vector<double> delays;  // stranger signal after the stranger is in view, per scene that signalled
    double err_sum = 0;
    std::printf("\n| scene | identification | user tracked | within 0.1 m | joint err (m) | actions P / R | events P / R | fps |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    for (const auto& s : results) {
      actions.add(s.actions), events.add(s.events);
      id_right += s.id_right, id_dec += s.id_decisions, view += s.user_view, tracked += s.user_tracked, acc10 += s.user_acc10;
      err_sum += s.err_sum, err_n += s.err_n, strangers += s.stranger_alert, user_stranger += s.user_stranger_frames;
      if (s.stranger_signal_s >= 0 && s.stranger_in_view_s >= 0) delays.push_back(s.stranger_signal_s - s.stranger_in_view_s);
      std::printf("| %s | %d/%d%s | %.1f %% | %.1f %% | %.3f | %.0f / %.0f | %.0f / %.0f | %.1f |\n", s.name.c_str(), s.id_right,
                  s.id_decisions, s.stranger_alert ? ", alert" : "", 100.0 * s.user_tracked / std::max(1, s.user_view),
                  100.0 * s.user_acc10 / std::max(1, s.user_view),
                  s.err_n ? s.err_sum / s.err_n : 0.0, s.actions.precision(), s.actions.recall(), s.events.precision(),
                  s.events.recall(), s.frames / std::max(1e-9, s.seconds));
    }
    const double fps_all = total_frames / std::max(1e-9, total_seconds);
    std::printf("\nstranger alert raised in %d of %d scenes; actions start error %.2f s; events time error %.2f s\n", strangers,
                int(results.size()), actions.tp ? actions.dt_sum / actions.tp : 0.0, events.tp ? events.dt_sum / events.tp : 0.0);
    std::printf("wrote %s/timeline_*.png\n", out_dir.c_str());
    std::sort(delays.begin(), delays.end());
    const double delay = delays.empty() ? -1.0
                                        : delays.size() % 2 ? delays[delays.size() / 2]
                                                            : 0.5 * (delays[delays.size() / 2 - 1] + delays[delays.size() / 2]);
    std::printf("RESULT identified_pct=%.2f joint_err_m=%.4f action_f1_pct=%.2f fps=%.1f action_precision_pct=%.2f "
                "action_recall_pct=%.2f event_precision_pct=%.2f event_recall_pct=%.2f user_tracked_pct=%.2f "
                "stranger_alert_scenes=%d scenes=%d stranger_signal_delay_s=%.2f user_stranger_frames=%d user_acc10_pct=%.2f\n",
                100.0 * id_right / std::max(1, id_dec), err_n ? err_sum / err_n : 0.0, actions.f1(), fps_all, actions.precision(),
                actions.recall(), events.precision(), events.recall(), 100.0 * tracked / std::max(1, view), strangers,
                int(results.size()), delay, user_stranger, 100.0 * acc10 / std::max(1, view));
  } catch (const Error& e) {
    std::fprintf(stderr, "eval-pipeline: %s\n", e.what());
    return 1;
  }
  return 0;
}
