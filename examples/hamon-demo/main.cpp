// hamon-demo: the whole system on one stream (seed 3.7, 4.4, 5.4, 6.2.1, 7.2).
//
//   hamon-demo                       # the embedded apartment scene, generated on the fly
//   hamon-demo --frames DIR          # depth (+ colour) frames as written by hamon-render / hamon-frames
//   hamon-demo --oni FILE.oni        # an OpenNI2 recording   (--device URI: a live sensor)
//
// One pipeline::ActivityMonitor does the work: detection, identification
// against the enrolled user (anyone else raises the stranger signal), the
// body-part forest's skeleton to initialise the articulated tracker,
// tracking with re-initialisation, actions from the tracked skeletons, and
// object events from the side table (PCL builds) and the cupboard's door.
//
// The embedded scene (pipeline::HomeScenario): the user walks into the
// living room, sits down, drinks from the cup, takes a pill, stands up and
// opens the cupboard; then a stranger walks in. Nothing in the loop reads
// the ground truth; it is used only for the scores in the summary.
//
// Outputs (in --out): contact_sheet.png (a tile every 2 s: depth, mask,
// skeleton, name, action), frames.jsonl (one record per frame),
// summary.json, and the summary on the terminal.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

#include <hamon/forest/body_parts.hpp>
#include <hamon/io/image_sequence.hpp>
#include <hamon/io/json_lines.hpp>
#include <hamon/io/pictures.hpp>
#include <hamon/monitor/door_monitor.hpp>
#include <hamon/pipeline/activity_monitor.hpp>
#include <hamon/pipeline/home_scenario.hpp>
#include <hamon/pipeline/side_view_detection.hpp>
#include <nlohmann/json.hpp>
#if defined(HAMON_HAVE_PCL)
#include <hamon/monitor/table_top_watcher.hpp>
#endif
#if defined(HAMON_HAVE_OPENNI2)
#include <hamon/io/openni2_source.hpp>
#endif

namespace fs = std::filesystem;
using namespace hamon;

namespace {

ColorImage tile(const Frame& f, const pipeline::ActivityFrame& out, const std::string& who, const std::string& action) {
  const auto& t = out.tracking;
  char line[96];
  std::snprintf(line, sizeof line, "t=%5.1fs %s", f.timestamp_s, who.c_str());
  std::vector<std::string> lines{line};
  if (!action.empty()) lines.push_back(action);
  return io::annotated_frame(f.depth_mm.view(), f.intrinsics, t.mask ? t.mask->view() : MaskView{}, t.skeleton ? &*t.skeleton : nullptr, lines);
}

// The frames of the embedded scene, an image folder or an OpenNI2 source;
// keeps the ground truth of the synthetic frame for the scores.
struct Source {
  render::SyntheticSequence* seq = nullptr;
  io::ImageSequenceSource* images = nullptr;
#if defined(HAMON_HAVE_OPENNI2)
  io::OpenNI2Source* ni = nullptr;
#endif
  std::optional<Frame> current;
  std::optional<Skeleton> truth;
  std::optional<Frame> next() {
    current.reset();
    if (seq) {
      if (auto s = seq->next()) current = s->to_frame(), truth = s->joints_cam;
    } else if (images) {
      current = images->next();
#if defined(HAMON_HAVE_OPENNI2)
    } else if (ni) {
      Frame fr;
      for (int tries = 0; tries < 30; ++tries) {  // a stalled device ends the stream
        const auto st = ni->next(fr);
        if (st == FrameStatus::ok) {
          current = std::move(fr);
          break;
        }
        if (st == FrameStatus::end_of_stream) break;
      }
#endif
    }
    return current;
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hamon-demo: detection, identification, tracking, actions and object events on one stream"};
  std::string out_dir = "hamon-demo-out", frames_dir, oni, device;
  std::string model_path = HAMON_MODEL_DIR "/body_parts.hbp";
  double fps = 15, camera_height = 1.3, tilt_deg = 15;
  std::uint64_t seed = 1;
  app.add_option("-o,--out", out_dir, "output folder");
  app.add_option("--frames", frames_dir, "run on depth (+colour) frames in this folder instead of the embedded scene");
  app.add_option("--oni", oni, "run on an OpenNI2 recording");
  app.add_option("--device", device, "run on a live OpenNI2 device (URI; \"\" = the first)");
  app.add_option("--model", model_path, "body-part forest (hamon-train-parts)");
  app.add_option("--fps", fps, "frame rate of the embedded scene")->check(CLI::Range(5.0, 30.0));
  app.add_option("--camera-height", camera_height, "camera height for real input, metres");
  app.add_option("--tilt-deg", tilt_deg, "camera tilt down for real input, degrees");
  app.add_option("--seed", seed, "seed of the embedded scene's sensor noise");
  bool side_view = true;
  std::string templates_path;
  app.add_flag("--side-view,!--no-side-view", side_view,
               "LINEMOD templates judge the people seen from the side (pipeline/side_view_detection.hpp; default on)");
  app.add_option("--templates", templates_path, "template cache for --side-view (default: OUT/linemod-templates.yml.gz; built when missing)");
  bool fixed_size = false;
  app.add_flag("--fixed-size", fixed_size, "the tracker keeps the model's size g = 1 instead of learning each person's");
  CLI11_PARSE(app, argc, argv);

  try {
    const auto t_start = std::chrono::steady_clock::now();
    fs::create_directories(out_dir);
    const bool embedded = frames_dir.empty() && oni.empty() && device.empty();
    std::printf("hamon-demo: loading the body-part forest %s\n", model_path.c_str());
    const auto parts = forest::BodyPartClassifier::load(model_path);
    pipeline::HomeScenarioOptions so;
    so.fps = fps;
    so.seed = seed;
    const pipeline::HomeScenario scene(so);
    std::printf("hamon-demo: building the tracker's body model and training the action classifier\n");
    const track::TrackerModel<body::Human10> model(scene.user_rig(), {}, fs::path(out_dir) / "sdf-cache");
    pipeline::ActivityMonitorOptions mo;
    mo.actions = pipeline::home_stream_options(fps);
    if (fixed_size) mo.tracking.tracker = track::TrackerOptions{};
    const auto actions_clf = pipeline::home_action_classifier(*scene.user_rig(), fps);
    std::optional<detect::LinemodVerifier> templates;
    if (side_view) {
      cv::setNumThreads(1);  // the whole loop runs on one core
      if (templates_path.empty()) templates_path = (fs::path(out_dir) / "linemod-templates.yml.gz").string();
      bool rebuilt = false;
      TerminalProgressBar bar;
      templates = pipeline::side_view_templates(templates_path, [&](std::size_t d, std::size_t n, std::string_view w) { bar(d, n, w); },
                                                &rebuilt);
      std::printf("hamon-demo: %d head-and-shoulders templates for side views %s %s\n", templates->size(),
                  rebuilt ? "rendered and cached to" : "read from", templates_path.c_str());
    }
    // The rest runs over either detection chain (their loop types differ).
    const auto run_demo = [&](auto detection) {
      pipeline::ActivityMonitor<body::Human10, decltype(detection)> system(model, parts, actions_clf, mo, std::move(detection));

      // ---- the input ----
      Source source;
      std::optional<render::SyntheticSequence> seq;
      std::unique_ptr<io::ImageSequenceSource> images;
      Transformf world_T_camera;
      if (embedded) {
        seq.emplace(scene.sequence());
        source.seq = &*seq;
        world_T_camera = scene.world_T_camera().cast<float>();
        std::printf("hamon-demo: embedded scene, %zu frames at %.0f fps (%.0f s): the user walks in, sits down, drinks, "
                    "takes a pill, opens the cupboard; a stranger walks in at %.0f s\n",
                    seq->size(), fps, scene.truth().duration_s, scene.truth().stranger_from_s);
      } else {
        render::CameraPlacement real;
        real.height_m = camera_height;
        real.tilt_rad = tilt_deg * 3.14159265358979 / 180;
        world_T_camera = real.world_T_camera().cast<float>();
        if (!frames_dir.empty()) images = std::make_unique<io::ImageSequenceSource>(frames_dir), source.images = images.get();
      }
#if defined(HAMON_HAVE_OPENNI2)
      std::unique_ptr<io::OpenNI2Source> ni;
      if (!oni.empty() || !device.empty()) ni = std::make_unique<io::OpenNI2Source>(oni.empty() ? device : oni), source.ni = ni.get();
#else
      if (!oni.empty() || !device.empty()) throw ConfigError("--oni/--device", "a build with OpenNI2 (libopenni2-dev)");
#endif

      // ---- enrolment and the map's objects (the embedded scene only: real input has no map) ----
      std::optional<monitor::DoorWatcher> door;
#if defined(HAMON_HAVE_PCL)
      std::optional<monitor::TableTopWatcher> table;
#endif
      if (embedded) {
        const auto e = scene.enrolment_frame();
        system.enrol("user", e.to_frame(), e.mask.view());
        std::printf("hamon-demo: enrolled \"user\" from one frame (body shape and clothing colour)\n");
        door.emplace(scene.cupboard());
        system.watch(*door);
#if defined(HAMON_HAVE_PCL)
        table.emplace(scene.side_table());
        system.watch(*table);
#endif
      }

      // ---- run ----
      io::JsonLinesWriter log(fs::path(out_dir) / "frames.jsonl");
      std::vector<ColorImage> tiles;
      std::vector<action::StreamDetection> actions;
      std::vector<monitor::WorkspaceEvent> events;
      double next_tile_s = 0, next_report_s = 1.0, first_stranger_s = -1, err_sum = 0, current_until = -1;
      std::int64_t stranger_frames = 0, fallen_frames = 0, err_n = 0;
      std::string current_action;
      auto on_frame = [&](const pipeline::ActivityFrame& out) {
        const Frame& f = *source.current;
        const auto& t = out.tracking;
        if (out.stranger()) {
          ++stranger_frames;
          if (first_stranger_s < 0) first_stranger_s = f.timestamp_s;
        }
        fallen_frames += out.fallen();
        for (const auto& d : out.actions) actions.push_back(d), current_action = d.action, current_until = f.timestamp_s + 2.0;
        for (const auto& e : out.object_events) events.push_back(e);
        if (f.timestamp_s > current_until) current_action.clear();
        std::string who = t.identity && !t.identity->name.empty() ? t.identity->name : t.outcome == pipeline::FrameOutcome::tracked ? "user" : "";
        if (out.stranger()) who = "STRANGER";
        if (t.outcome == pipeline::FrameOutcome::no_person) who = "nobody";
        if (t.outcome == pipeline::FrameOutcome::identifying) who = "someone";
        if (source.truth && t.skeleton) {
          double e = 0;
          for (std::size_t j = 0; j < kJointCount; ++j) e += (t.skeleton->positions[j] - source.truth->positions[j]).norm() / kJointCount;
          err_sum += e, ++err_n;
        }
        if (f.timestamp_s >= next_tile_s) {
          tiles.push_back(tile(f, out, who + " (" + pipeline::to_string(t.outcome) + ")", current_action));
          next_tile_s += 2.0;
        }
        nlohmann::json rec;
        rec["frame"] = f.index;
        rec["time_s"] = f.timestamp_s;
        rec["outcome"] = pipeline::to_string(t.outcome);
        rec["tracker"] = track::to_string(t.track_status);
        rec["overlap"] = t.overlap;
        if (t.identity) rec["identity"] = t.identity->name;
        if (out.identification && std::isfinite(out.identification->body_rms)) rec["identity_rms"] = out.identification->body_rms;
        if (t.skeleton) rec["joints_cam"] = io::to_json(*t.skeleton);
        if (!current_action.empty()) rec["action"] = current_action;
        for (const auto& e : out.object_events) rec["object_events"].push_back({{"kind", monitor::to_string(e.kind)}, {"label", e.label}});
        log.write(rec);
        if (f.timestamp_s >= next_report_s) {
          const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
          std::printf("  t=%5.1f s  %-9s %-12s %zu actions, %zu object events, %.1f s elapsed\n", f.timestamp_s, who.c_str(),
                      pipeline::to_string(t.outcome), actions.size(), events.size(), wall);
          std::fflush(stdout);
          next_report_s += 1.0;
        }
      };
      const auto summary = system.run(source, world_T_camera, on_frame);
      for (auto& d : system.finish()) actions.push_back(d);

      // ---- summary ----
      const double proc_fps = double(summary.frames) / std::max(1e-9, summary.seconds);
      std::printf("\nhamon-demo summary (%s, %lld frames, %s)\n", embedded ? "embedded scene" : "real input",
                  static_cast<long long>(summary.frames), pipeline::to_string(summary.end));
      std::printf("  people: user tracked in %lld frames (%lld initialisations), nobody in %lld, stranger alerts in %lld frames",
                  static_cast<long long>(summary.tracked), static_cast<long long>(summary.initialisations),
                  static_cast<long long>(summary.no_person), static_cast<long long>(stranger_frames));
      if (first_stranger_s >= 0) std::printf(" (first at %.1f s)", first_stranger_s);
      const auto size = system.size_of(embedded ? "user" : pipeline::kUnenrolledName);
      if (size.frames > 0) std::printf("\n  size learned by the tracker: g = %.3f over %d frames", size.g, size.frames);
      if (size.frames > 0 && embedded) std::printf(" (the user's true size: %.3f)", so.user_scale);
      std::printf("\n  actions:\n");
      nlohmann::json js;
      js["frames"] = summary.frames;
      js["tracked"] = summary.tracked;
      js["stranger_frames"] = stranger_frames;
      js["first_stranger_s"] = first_stranger_s;
      js["end"] = pipeline::to_string(summary.end);
      if (size.frames > 0) js["size_g"] = size.g;
      for (const auto& d : actions) {
        std::printf("    %5.1f-%5.1f s  %-14s (%s)\n", d.start_s, d.end_s, d.action.c_str(), std::string(action::to_string(d.trigger)).c_str());
        js["actions"].push_back({{"action", d.action}, {"start_s", d.start_s}, {"end_s", d.end_s}, {"trigger", std::string(action::to_string(d.trigger))}});
      }
      std::printf("  object events:%s\n", events.empty() ? " none" : "");
      for (const auto& e : events) {
        std::printf("    %5.1f s  %-14s %s\n", e.time_s, monitor::to_string(e.kind), e.label.c_str());
        js["object_events"].push_back({{"time_s", e.time_s}, {"kind", monitor::to_string(e.kind)}, {"label", e.label}});
      }
#if !defined(HAMON_HAVE_PCL)
      std::printf("    (the table top needs a build with PCL)\n");
#endif
      std::printf("  falls: %lld frames with a fallen person\n", static_cast<long long>(fallen_frames));
      if (embedded) {
        std::printf("  ground truth (for scoring only):");
        for (const auto& a : scene.truth().actions) std::printf(" %s %.1f-%.1f s;", a.name.c_str(), a.start_s, a.end_s);
        std::printf(" stranger from %.1f s\n  mean joint error while tracked %.3f m\n", scene.truth().stranger_from_s,
                    err_n ? err_sum / double(err_n) : 0.0);
        js["joint_err_m"] = err_n ? err_sum / double(err_n) : 0.0;
      }
      std::printf("  speed: %.1f frames per second on one thread (%.1f s of stream in %.1f s)\n", proc_fps,
                  double(summary.frames) / fps, summary.seconds);
      js["fps"] = proc_fps;
      std::ofstream(fs::path(out_dir) / "summary.json") << js.dump(2) << '\n';
      const auto sheet = io::contact_sheet(tiles, 5);
      if (!sheet.empty()) io::write_image(fs::path(out_dir) / "contact_sheet.png", sheet);
      std::printf("wrote %s/contact_sheet.png, frames.jsonl, summary.json\n", out_dir.c_str());
    };
    if (templates)
      run_demo(pipeline::side_view_camera_detection(*templates));
    else
      run_demo(pipeline::camera_detection());
  } catch (const Error& e) {
    std::fprintf(stderr, "hamon-demo: %s\n", e.what());
    return 1;
  }
  return 0;
}
