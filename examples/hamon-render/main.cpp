// hamon-render: writes a synthetic RGB-D sequence with ground truth, of a
// body template (procedural Human10 or the MakeHuman template) playing one of
// the procedural motions of module body in the living room.
//   hamon-render                          # 60 frames of Human10 walking across the living room
//   hamon-render --motion drink --frames 150 --g 0.95 --s 0.2 --out my-seq
//   hamon-render --body makehuman --motion wave --picture mh.png
//   hamon-render --second-person --occluder --picture docs/img/render/hamon-render.png
// Output folder:
//   frames/frame_NNNNN_depth.png  16-bit depth (mm, sensor model), frame_NNNNN_rgb.png colour,
//   intrinsics.json               (so `hamon-frames --frames OUT/frames` reads it back)
//   pictures/frame_NNNNN_{range,labels,color,mask}.png   for people to look at
//   gt.jsonl                      one JSON object per frame: time, camera pose, floor plane, joints
//   sequence.json                 body, shape (g, s), motion, fps, frames, seed
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <hamon/body.hpp>
#include <hamon/body/makehuman.hpp>
#include <hamon/io.hpp>
#include <hamon/render.hpp>
#include <hamon/render/seated.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>

namespace fs = std::filesystem;
using namespace hamon;

namespace {

constexpr double kPi = 3.14159265358979323846;
const char* const kMotions =
    "walk (across the room and back), walk-towards (towards the camera), stand, turn-around, wave, drink (seated), "
    "reach, bend, sit-down, stand-up, sit-idle, leg-crossing, fall, daily (walk in, turn, sit down, drink, stand up)";

struct Options {
  std::string out = "hamon-render-out", motion = "walk", picture, body = "human10";
  fs::path data = fs::path(HAMON_DATA_DIR) / "makehuman";
  int frames = 60, picture_frame = -1;
  double fps = 30, height = 1.3, tilt_deg = 15, gain = 1.0, g = 1.0, s = 0.0;
  std::uint64_t seed = 1;
  bool no_noise = false, second = false, occluder = false;
};

// The yaw (radians, body::placed) that makes a body at (x, y) face the camera at the origin:
// a body faces +y at yaw 0, so it faces direction (-sin yaw, cos yaw).
double facing_camera(double x, double y) { return std::atan2(x, -y); }

// A motion placed in the room and, for seated motions, the time at which the
// body sits (a chair is put under it then).
struct Clip {
  body::Motion motion;
  std::optional<double> seated_at;
};

Clip make_clip(const std::string& name, const body::MotionBody& mb) {
  namespace m = body::motions;
  // Most motions face the camera from 2.4 m, turned 0.5 rad so that arms and legs are seen in depth.
  const double x = 2.4, y = 0.0, yaw = facing_camera(x, y) + 0.5;
  auto here = [&](body::Motion mo) { return body::placed(std::move(mo), x, y, yaw); };
  auto sequence = [](const body::MotionSequence& s) { return body::Motion{s.duration(), [s](double t) { return s(t); }}; };
  if (name == "walk") {
    body::MotionSequence s;
    s.then(m::walk(mb, 3, 0.9)).then(m::turn_around(mb)).then(m::walk(mb, 3, 0.9)).then(m::turn_around(mb));
    return {body::placed(sequence(s), 2.6, -1.3, 0.0), {}};
  }
  if (name == "walk-towards") return {body::placed(m::walk(mb, 4, 0.8), 4.2, 0.2, facing_camera(4.2, 0.2)), {}};
  if (name == "stand") return {here(m::stand(mb)), {}};
  if (name == "turn-around") return {here(m::turn_around(mb, 3)), {}};
  if (name == "wave") return {here(m::wave(mb)), {}};
  if (name == "drink") return {here(m::drink(mb, 5, true)), 2.5};
  if (name == "reach") return {here(m::reach_forward(mb)), {}};
  if (name == "bend") return {here(m::bend(mb)), {}};
  if (name == "sit-down") return {here(m::sit_down(mb)), 2.5};
  if (name == "stand-up") return {here(m::stand_up(mb)), 0.0};
  if (name == "sit-idle") return {here(m::sit_idle(mb)), 3.0};
  if (name == "leg-crossing") return {here(m::leg_crossing(mb)), 0.0};
  if (name == "fall") return {body::placed(m::fall_and_lie(mb), 3.0, -0.5, facing_camera(3.0, -0.5) - kPi / 2), {}};  // falls sideways to the camera
  if (name == "daily") {
    body::MotionSequence s;
    s.then(m::walk(mb, 2.5, 0.8)).then(m::turn_around(mb)).then(m::sit_down(mb)).then(m::drink(mb, 5, true)).then(m::stand_up(mb));
    return {body::placed(sequence(s), 3.0, -1.2, 0.0), 2.5 + 2.0 + 2.5 + 2.5};
  }
  throw ConfigError("--motion", std::string("one of ") + kMotions);
}


ColorImage montage(const std::vector<ColorImage>& tiles) {
  std::vector<cv::Mat> mats;
  for (const auto& t : tiles) mats.push_back(io::mat_of(t.view()).clone());
  cv::Mat out;
  cv::hconcat(mats, out);
  return io::image_from<Rgb8>(out);
}

nlohmann::json pose_json(const Transformd& T) {
  const auto& q = T.rotation;
  return {{"t", {T.translation.x(), T.translation.y(), T.translation.z()}}, {"q_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

// Everything after choosing the template: any 10-part body goes through the
// same BodyRig, MotionBody, motions and pose_body.
template <class B>
void run(const B& tmpl, const Options& o) {
  auto rig = std::make_shared<const body::BodyRig<B>>(tmpl, body::RigOptions{float(o.s)});
  const auto mb = body::MotionBody::of(*rig, o.g);
  auto as_render = [rig](body::Motion m) -> render::Motion { return [rig, m](double t) { return body::pose_body(*rig, m(t)); }; };
  const Clip clip = make_clip(o.motion, mb);

  render::SequenceOptions opt;
  opt.frames = o.frames;
  opt.fps = o.fps;
  opt.seed = o.seed;
  opt.sensor_noise = !o.no_noise;
  opt.camera.height_m = o.height;
  opt.camera.tilt_rad = o.tilt_deg * kPi / 180.0;
  opt.render.lighting.gain = float(o.gain);
  if (clip.seated_at) opt.scene.add(render::chair_under(mb, clip.motion(*clip.seated_at)));
  if (o.second) {
    // a second person (Human10 at its default shape) waving at the back of the room
    static const body::Human10 other;
    auto rig2 = std::make_shared<const body::BodyRig<body::Human10>>(other);
    const auto mb2 = body::MotionBody::of(*rig2, 0.95);
    const body::Motion w = body::placed(body::motions::wave(mb2, 1e6), 3.3, -0.9, facing_camera(3.3, -0.9));
    render::PersonSpec p;
    p.motion = [rig2, w](double t) { return body::pose_body(*rig2, w(t)); };
    opt.second_person = p;
  }
  if (o.occluder)
    opt.moving_objects = [frames = o.frames, fps = o.fps](double t) {
      const double dur = std::max(1.0, frames / fps);
      render::Scene s;
      s.add(render::make_box({0.05f, 0.5f, 1.0f}, {160, 140, 120}, render::label_of(render::SceneClass::occluder))
                .place(1.3f, float(1.2 - 2.4 * t / dur), 0.0f, 0.3f));
      return s;
    };
  // The clothing roles follow the seed's 10-part order, which is Human10Layout's (both templates).
  render::SyntheticSequence seq(as_render(clip.motion), opt);

  const fs::path root(o.out), fdir = root / "frames", pdir = root / "pictures";
  fs::create_directories(fdir);
  fs::create_directories(pdir);
  auto write_json = [](const fs::path& file, const nlohmann::json& j) {
    std::ofstream k(file);
    k << j.dump(2) << '\n';
    if (!k) throw FileError(file, "cannot write");
  };
  write_json(fdir / "intrinsics.json", io::to_json(opt.render.intrinsics));
  write_json(root / "sequence.json", {{"body", o.body}, {"g", o.g}, {"s", o.s}, {"motion", o.motion},
                                      {"motion_duration_s", clip.motion.duration}, {"fps", o.fps}, {"frames", o.frames},
                                      {"seed", o.seed}, {"vertices", rig->rest_vertices().cols()}});
  io::JsonLinesWriter gt(root / "gt.jsonl");
  const int picture_frame = o.picture_frame < 0 ? o.frames / 2 : o.picture_frame;
  TerminalProgressBar bar;
  while (const auto next = seq.next()) {  // seq.frame(i) gives the same frame in any order
    const render::SyntheticFrame& f = *next;
    const auto i = std::size_t(f.index);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05zu", i);
    const std::string n(name);
    io::write_image(fdir / (n + "_depth.png"), f.depth_mm);
    io::write_image(fdir / (n + "_rgb.png"), f.color);
    const ColorImage range = io::depth_colormap(f.depth_mm.view(), 500, 6000);
    ColorImage labels = render::colorize_labels(f.labels.view());
    io::draw_skeleton(labels.view(), f.joints_cam, f.intrinsics, {255, 255, 255}, 1);
    ColorImage mask(f.mask.width(), f.mask.height());
    for (std::size_t p = 0; p < mask.size(); ++p) {
      const std::uint8_t m = f.mask.data()[p];
      mask.data()[p] = {m, m, m};
    }
    io::write_image(pdir / (n + "_range.png"), range);
    io::write_image(pdir / (n + "_labels.png"), labels);
    io::write_image(pdir / (n + "_color.png"), f.color);
    io::write_image(pdir / (n + "_mask.png"), mask);
    if (!o.picture.empty() && int(i) == picture_frame) io::write_image(o.picture, montage({range, labels, f.color, mask}));

    nlohmann::json rec;
    rec["frame"] = f.index;
    rec["time_s"] = f.timestamp_s;
    rec["world_T_camera"] = pose_json(f.world_T_camera);
    rec["floor_plane_cam"] = {f.floor_plane_cam[0], f.floor_plane_cam[1], f.floor_plane_cam[2], f.floor_plane_cam[3]};
    rec["joints_cam"] = io::to_json(f.joints_cam);
    if (f.second_joints_cam) rec["second_joints_cam"] = io::to_json(*f.second_joints_cam);
    rec["subject_pixels"] = std::count_if(f.mask.pixels().begin(), f.mask.pixels().end(), [](auto m) { return m != 0; });
    gt.write(rec);
    bar(i + 1, seq.size(), "rendering");
  }
  std::printf("wrote %zu frames of %s (%ld vertices, g %.2f, s %.2f) doing '%s' to %s/ (frames/*_depth.png, *_rgb.png, "
              "pictures/*.png, gt.jsonl, sequence.json)\n",
              seq.size(), o.body.c_str(), long(rig->rest_vertices().cols()), o.g, o.s, o.motion.c_str(), o.out.c_str());
  if (!o.picture.empty()) std::printf("montage of frame %d: %s\n", picture_frame, o.picture.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hamon-render: write a synthetic RGB-D sequence (depth, labels, colour, mask) of a body template with ground truth"};
  Options o;
  app.add_option("-o,--out", o.out, "output folder");
  app.add_option("--frames", o.frames, "number of frames")->check(CLI::NonNegativeNumber);
  app.add_option("--fps", o.fps, "frames per second")->check(CLI::PositiveNumber);
  app.add_option("--body", o.body, "body template: human10 (procedural) or makehuman (MakeHuman files in --data)");
  app.add_option("--data", o.data, "MakeHuman folder (base.obj, default.mhskel, default_weights.mhw) for --body makehuman");
  app.add_option("--motion", o.motion, std::string("procedural motion: ") + kMotions);
  app.add_option("--g", o.g, "global scale g of the body (seed Figure 8; 1 = a 1.77 m Human10)")->check(CLI::Range(0.5, 1.5));
  app.add_option("--s", o.s, "width s of the body (seed Figure 8; 0 = the template's, 0.5 = 50 % wider)")->check(CLI::Range(-0.5, 2.0));
  app.add_option("--camera-height", o.height, "camera height above the floor, metres (robot: 1.2-1.4)");
  app.add_option("--tilt-deg", o.tilt_deg, "camera tilt down, degrees");
  app.add_option("--gain", o.gain, "lighting gain (1 = normal; lower is darker)");
  app.add_option("--seed", o.seed, "seed of the sensor noise and the clothing");
  app.add_flag("--no-noise", o.no_noise, "write the ideal depth instead of the sensor model's");
  app.add_flag("--second-person", o.second, "add a second person waving at the back of the room");
  app.add_flag("--occluder", o.occluder, "add a panel that moves across in front of the camera");
  app.add_option("--picture", o.picture, "also write a montage (range | labels | colour | mask) of one frame here");
  app.add_option("--picture-frame", o.picture_frame, "frame of the montage (default: the middle one)");
  CLI11_PARSE(app, argc, argv);

  try {
    if (o.body == "human10") {
      run(body::Human10{}, o);
    } else if (o.body == "makehuman") {
      run(body::MakeHuman10::load(o.data), o);
    } else {
      throw ConfigError("--body", "human10 or makehuman");
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "hamon-render: %s\n", e.what());
    return 1;
  }
  return 0;
}
