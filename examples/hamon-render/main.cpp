// hamon-render: writes a synthetic RGB-D sequence with ground truth.
//   hamon-render                          # 60 frames of a person walking in a living room
//   hamon-render --motion wave --frames 30 --out my-seq
//   hamon-render --second-person --occluder --picture docs/img/render/hamon-render.png
// Output folder:
//   frames/frame_NNNNN_depth.png  16-bit depth (mm, sensor model), frame_NNNNN_rgb.png colour,
//   intrinsics.json               (so `hamon-frames --frames OUT/frames` reads it back)
//   pictures/frame_NNNNN_{range,labels,color,mask}.png   for people to look at
//   gt.jsonl                      one JSON object per frame: time, camera pose, floor plane, joints
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <hamon/io.hpp>
#include <hamon/render.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace fs = std::filesystem;
using namespace hamon;

namespace {

// The motion is a parameter of the sequence: any `double t -> PosedBody`.
render::Motion make_motion(const std::string& name, const render::StickFigure& fig) {
  if (name == "walk") return render::stick_walk_circle(fig, {2.4, 0.0}, 0.9, 0.8, -M_PI / 2);
  if (name == "walk-line") return render::stick_walk_line(fig, {2.2, 1.2}, -M_PI / 2, 1.0);
  if (name == "wave") return render::stick_wave(fig, {2.3, 0.0}, M_PI);
  throw ConfigError("--motion", "one of walk, walk-line, wave");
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hamon-render: write a synthetic RGB-D sequence (depth, labels, colour, mask) with ground truth"};
  std::string out = "hamon-render-out", motion_name = "walk", picture;
  int frames = 60, picture_frame = -1;
  double fps = 30, height = 1.3, tilt_deg = 15, body_height = 1.75, gain = 1.0;
  std::uint64_t seed = 1;
  bool no_noise = false, second = false, occluder = false;
  app.add_option("-o,--out", out, "output folder");
  app.add_option("--frames", frames, "number of frames")->check(CLI::NonNegativeNumber);
  app.add_option("--fps", fps, "frames per second")->check(CLI::PositiveNumber);
  app.add_option("--motion", motion_name, "walk (a circle, shows every side), walk-line, wave");
  app.add_option("--camera-height", height, "camera height above the floor, metres (robot: 1.2-1.4)");
  app.add_option("--tilt-deg", tilt_deg, "camera tilt down, degrees");
  app.add_option("--body-height", body_height, "height of the person, metres");
  app.add_option("--gain", gain, "lighting gain (1 = normal; lower is darker)");
  app.add_option("--seed", seed, "seed of the sensor noise and the clothing");
  app.add_flag("--no-noise", no_noise, "write the ideal depth instead of the sensor model's");
  app.add_flag("--second-person", second, "add a second person standing in the room");
  app.add_flag("--occluder", occluder, "add a panel that moves across in front of the camera");
  app.add_option("--picture", picture, "also write a montage (range | labels | colour | mask) of one frame here");
  app.add_option("--picture-frame", picture_frame, "frame of the montage (default: the middle one)");
  CLI11_PARSE(app, argc, argv);

  try {
    render::StickFigureOptions fo;
    fo.height_m = body_height;
    const render::StickFigure fig(fo);
    render::SequenceOptions opt;
    opt.frames = frames;
    opt.fps = fps;
    opt.seed = seed;
    opt.sensor_noise = !no_noise;
    opt.camera.height_m = height;
    opt.camera.tilt_rad = tilt_deg * M_PI / 180.0;
    opt.render.lighting.gain = float(gain);
    if (second) {
      render::PersonSpec p;
      p.motion = render::stick_wave(fig, {3.3, -0.9}, 2.6);
      opt.second_person = p;
    }
    if (occluder)
      opt.moving_objects = [frames, fps](double t) {
        const double dur = std::max(1.0, frames / fps);
        render::Scene s;
        s.add(render::make_box({0.05f, 0.5f, 1.0f}, {160, 140, 120}, render::label_of(render::SceneClass::occluder))
                  .place(1.3f, float(1.2 - 2.4 * t / dur), 0.0f, 0.3f));
        return s;
      };
    render::SyntheticSequence seq(make_motion(motion_name, fig), opt);

    const fs::path root(out), fdir = root / "frames", pdir = root / "pictures";
    fs::create_directories(fdir);
    fs::create_directories(pdir);
    {
      std::ofstream k(fdir / "intrinsics.json");
      k << io::to_json(opt.render.intrinsics).dump(2) << '\n';
      if (!k) throw FileError(fdir / "intrinsics.json", "cannot write");
    }
    io::JsonLinesWriter gt(root / "gt.jsonl");
    if (picture_frame < 0) picture_frame = frames / 2;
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
      if (!picture.empty() && int(i) == picture_frame) io::write_image(picture, montage({range, labels, f.color, mask}));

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
    std::printf("wrote %zu frames to %s/ (frames/*_depth.png, *_rgb.png, pictures/*.png, gt.jsonl)\n", seq.size(),
                out.c_str());
    if (!picture.empty()) std::printf("montage of frame %d: %s\n", picture_frame, picture.c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "hamon-render: %s\n", e.what());
    return 1;
  }
  return 0;
}
