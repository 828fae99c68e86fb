// hamon-track: the articulated tracker (seed 5.3) initialised by the
// body-part forest (5.2), on a rendered motion or on depth frames.
//
//   hamon-track                              # a rendered person walking, turning and waving
//   hamon-track --motion drink --s 0.2       # another motion, another body width
//   hamon-track --frames DIR                 # depth frames (hamon-render / hamon-frames layout)
//
// Rendered input uses the renderer's person mask (the tracker alone is
// shown); --frames runs the camera detection chain for the mask. Writes
// contact_sheet.png (every --every-th frame: depth, mask, skeleton) and
// joints.jsonl (status and 15 joints per frame), and prints the joint error
// against the rendered ground truth.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <optional>

#include <hamon/body.hpp>
#include <hamon/forest/body_parts.hpp>
#include <hamon/io/image_sequence.hpp>
#include <hamon/io/json_lines.hpp>
#include <hamon/io/pictures.hpp>
#include <hamon/pipeline/activity_monitor.hpp>
#include <hamon/pipeline/forest_input.hpp>
#include <hamon/render.hpp>
#include <hamon/track.hpp>

namespace fs = std::filesystem;
using namespace hamon;

namespace {

body::Motion make_motion(const std::string& name, const body::MotionBody& mb) {
  namespace mo = body::motions;
  body::MotionSequence q;
  if (name == "walk") q.then(mo::walk(mb, 3.0, 0.8), 0).then(mo::turn_around(mb, 1.5, -3.14159 / 2)).then(mo::wave(mb, 3.0));
  else if (name == "drink") q.then(mo::stand(mb, 0.5), 0).then(mo::drink(mb, 5.0));
  else if (name == "reach") q.then(mo::stand(mb, 0.5), 0).then(mo::reach_forward(mb, 4.0));
  else if (name == "wave") q.then(mo::stand(mb, 0.5), 0).then(mo::wave(mb, 4.0));
  else throw ConfigError("--motion", "walk, drink, reach or wave");
  // the camera is at the world origin looking along +x: "walk" crosses the
  // view 3.2 m away (facing -y), then turns to the camera; the others face it
  if (name == "walk") return body::placed(q.motion(), 3.2, 1.2, 3.14159);
  return body::placed(q.motion(), 3.0, 0.0, 3.14159 / 2);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hamon-track: the articulated tracker with forest initialisation"};
  std::string out_dir = "hamon-track-out", frames_dir, motion = "walk", model_path = HAMON_MODEL_DIR "/body_parts.hbp";
  double fps = 15, s = 0.1, g = 1.0;
  int every = 8, forest_width = pipeline::ActivityMonitorOptions{}.forest_width;
  app.add_option("-o,--out", out_dir, "output folder");
  app.add_option("--frames", frames_dir, "depth (+colour) frames instead of a rendered motion");
  app.add_option("--motion", motion, "rendered motion: walk, drink, reach, wave");
  app.add_option("--s", s, "body width of the rendered person (seed Figure 8)")->check(CLI::Range(-0.3, 0.6));
  app.add_option("--g", g, "size of the rendered person")->check(CLI::Range(0.8, 1.2));
  app.add_option("--fps", fps, "frame rate")->check(CLI::Range(5.0, 30.0));
  app.add_option("--every", every, "a contact-sheet tile every this many frames")->check(CLI::PositiveNumber);
  app.add_option("--model", model_path, "body-part forest (hamon-train-parts)");
  app.add_option("--forest-width", forest_width, "image width the forest was trained at (0: frames as they are)")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    fs::create_directories(out_dir);
    const auto parts = forest::BodyPartClassifier::load(model_path);
    static const body::Human10 human;
    const auto model_rig = std::make_shared<const body::BodyRig<body::Human10>>(human, body::RigOptions{0.1f});
    const track::TrackerModel<body::Human10> model(model_rig, {}, fs::path(out_dir) / "sdf-cache");
    auto skeletons = [&](const Frame& f, MaskView mask, const track::Observation&) -> std::optional<Skeleton> {
      // The forest runs at its training width (QVGA by default): a VGA frame is subsampled.
      const auto small = pipeline::forest_input(f.depth_mm.view(), mask, f.intrinsics, forest_width);
      const auto in = pipeline::forest_view(small, f.depth_mm.view(), mask, f.intrinsics);
      const auto est = parts.estimate_joints(in.depth, in.mask, in.intrinsics);
      if (!est) return std::nullopt;
      return est->skeleton;
    };

    // the input and its masks
    std::optional<render::SyntheticSequence> seq;
    std::optional<io::ImageSequenceSource> images;
    std::optional<render::SyntheticFrame> current;
    auto detection = pipeline::camera_detection();
    render::CameraPlacement cam;
    const Transformf world_T_camera = cam.world_T_camera().cast<float>();
    if (frames_dir.empty()) {
      const auto rig = std::make_shared<const body::BodyRig<body::Human10>>(human, body::RigOptions{float(s)});
      const auto mb = body::MotionBody::of(*rig, g);
      const body::Motion m = make_motion(motion, mb);
      render::SequenceOptions so;
      so.camera = cam;
      so.fps = fps;
      so.frames = int(m.duration * fps);
      seq.emplace([rig, m](double t) { return body::pose_body(*rig, m(t)); }, so);
    } else {
      images.emplace(frames_dir);
    }
    auto detector = [&](const Frame& f) -> std::optional<Mask> {
      if (current) return current->mask;  // rendered: the renderer's person mask
      pipeline::DetectionInput in;
      in.camera = pipeline::CameraInput{f.depth_mm.view(), f.intrinsics, world_T_camera, f.timestamp_s};
      const auto d = detection(in);
      if (!d.found() || !d.person) return std::nullopt;
      return d.person->mask;
    };
    struct Source {
      render::SyntheticSequence* seq;
      io::ImageSequenceSource* images;
      std::optional<render::SyntheticFrame>* current;
      std::optional<Frame> last;
      std::optional<Frame> next() {
        if (seq) {
          *current = seq->next();
          last = *current ? std::optional<Frame>((*current)->to_frame()) : std::nullopt;
        } else {
          last = images->next();
        }
        return last;
      }
    } source{seq ? &*seq : nullptr, images ? &*images : nullptr, &current, {}};
    pipeline::TrackingLoop loop(model, detector, skeletons);

    io::JsonLinesWriter log(fs::path(out_dir) / "joints.jsonl");
    std::vector<ColorImage> tiles;
    double err_sum = 0;
    int err_n = 0, index = 0;
    const auto summary = loop.run(source, [&](const pipeline::TrackingFrame& out) {
      const Frame& f = *source.last;
      nlohmann::json rec{{"frame", f.index}, {"time_s", f.timestamp_s}, {"outcome", pipeline::to_string(out.outcome)},
                         {"tracker", track::to_string(out.track_status)}, {"overlap", out.overlap}};
      if (out.skeleton) rec["joints_cam"] = io::to_json(*out.skeleton);
      if (out.skeleton && current) {
        double e = 0;
        for (std::size_t j = 0; j < kJointCount; ++j) e += (out.skeleton->positions[j] - current->joints_cam.positions[j]).norm() / kJointCount;
        err_sum += e, ++err_n;
        rec["joint_err_m"] = e;
      }
      log.write(rec);
      if (index++ % every == 0) {
        char line[80];
        std::snprintf(line, sizeof line, "%lld %s", static_cast<long long>(f.index), track::to_string(out.track_status));
        tiles.push_back(io::annotated_frame(f.depth_mm.view(), f.intrinsics, out.mask ? out.mask->view() : MaskView{},
                                            out.skeleton ? &*out.skeleton : nullptr, {line}));
      }
      if (index % int(5 * fps) == 0) std::printf("  frame %d: %s\n", index, pipeline::to_string(out.outcome)), std::fflush(stdout);
    });
    std::printf("hamon-track: %lld frames, %lld tracked, %lld initialisations, %.1f fps on one thread (%s)\n",
                static_cast<long long>(summary.frames), static_cast<long long>(summary.tracked),
                static_cast<long long>(summary.initialisations), double(summary.frames) / std::max(1e-9, summary.seconds),
                pipeline::to_string(summary.end));
    if (err_n) std::printf("  mean joint error %.3f m over %d tracked frames\n", err_sum / err_n, err_n);
    const auto sheet = io::contact_sheet(tiles, 6);
    if (!sheet.empty()) io::write_image(fs::path(out_dir) / "contact_sheet.png", sheet);
    std::printf("wrote %s/contact_sheet.png and joints.jsonl\n", out_dir.c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "hamon-track: %s\n", e.what());
    return 1;
  }
  return 0;
}
