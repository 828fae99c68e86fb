// hamon-detect: the integrated detection loop of seed 3.7.
//   hamon-detect --bag BAG [--topic T] --model legs-forest.hrf [--dwell 15] [--png tracks.png]
//       laser only: leg tracks and the people who dwell long enough to
//       become camera targets, drawn on a top-down picture
//   hamon-detect --frames DIR [--camera-height 1.3 --tilt-deg 15] [-o OUT]
//   hamon-detect --render [--frames-count 40] [-o OUT]
//       depth frames (a folder as written by hamon-render, or a rendered
//       sequence): the camera detectors in order (motion, map, single
//       image), every frame's published mask drawn on its depth picture
// The leg model is the one hamon-legs trains and saves (legs-forest.hrf).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include <hamon/body.hpp>
#include <hamon/io/image_file.hpp>
#include <hamon/io/image_sequence.hpp>
#include <hamon/io/leg_bag.hpp>
#include <hamon/io/pictures.hpp>
#include <hamon/pipeline/detection_loop.hpp>
#include <hamon/render.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace fs = std::filesystem;
using namespace hamon;
using namespace hamon::pipeline;

namespace {

// Top-down picture: laser base at the bottom centre, x forward = up.
void draw_tracks(const std::string& png, const std::vector<Eigen::Vector2d>& cloud,
                 const std::map<int, std::vector<Eigen::Vector2d>>& trails, const std::map<int, CameraTarget>& targets,
                 const std::string& title) {
  const int W = 800, H = 800;
  const double scale = 120;
  const cv::Point origin(W / 2, H - 80);
  auto px = [&](const Eigen::Vector2d& p) { return cv::Point(origin.x - int(std::lround(p.y() * scale)), origin.y - int(std::lround(p.x() * scale))); };
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int m = 1; m <= 8; ++m) cv::circle(img, origin, int(m * scale), cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
  for (const auto& p : cloud) cv::circle(img, px(p), 1, cv::Scalar(170, 170, 170), -1);
  const cv::Scalar colors[] = {{200, 80, 0}, {0, 140, 255}, {160, 0, 160}, {0, 160, 0}, {90, 90, 0}, {0, 0, 220}};
  for (const auto& [id, pts] : trails) {
    const auto& col = colors[std::size_t(id) % 6];
    for (std::size_t k = 1; k < pts.size(); ++k) cv::line(img, px(pts[k - 1]), px(pts[k]), col, 2, cv::LINE_AA);
    cv::circle(img, px(pts.back()), 4, col, -1, cv::LINE_AA);
  }
  for (const auto& [id, t] : targets) {
    cv::drawMarker(img, px(t.position), cv::Scalar(0, 0, 255), cv::MARKER_STAR, 22, 2, cv::LINE_AA);
    char s[64];
    std::snprintf(s, sizeof s, "target #%d (%.0f s)", id, t.dwell_s);
    cv::putText(img, s, px(t.position) + cv::Point(12, -10), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 200), 1, cv::LINE_AA);
  }
  cv::drawMarker(img, origin, cv::Scalar(0, 0, 0), cv::MARKER_TRIANGLE_UP, 14, 2);
  cv::putText(img, title, {10, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::imwrite(png, img);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hamon-detect: the integrated detection loop (seed 3.7) over a laser bag or depth frames"};
  std::string bag_path, frames_dir, model = "legs-forest.hrf", png = "detect-tracks.png", out = "hamon-detect-out";
  std::vector<std::string> topics = {"/training_scan"};
  double dwell = 15, radius = 0.5, cam_height = 1.3, tilt_deg = 15;
  bool rendered = false;
  int render_frames = 40;
  app.add_option("--bag", bag_path, "ROS bag with LaserScan messages (laser mode)");
  app.add_option("--topic", topics, "LaserScan topic(s) of the bag; several are merged (scanner at the base origin)");
  app.add_option("--model", model, "leg classifier file (hamon-legs trains and saves one)");
  app.add_option("--dwell", dwell, "seconds a person must stay within --radius to become a camera target (seed: 15)");
  app.add_option("--radius", radius, "radius of the dwelling area, metres");
  app.add_option("--png", png, "top-down picture of the tracks and targets (laser mode)");
  app.add_option("--frames", frames_dir, "folder of depth frames (camera mode)");
  app.add_flag("--render", rendered, "camera mode on a rendered sequence: a person walks in and stands still");
  app.add_option("--render-frames", render_frames, "frames of the rendered sequence")->check(CLI::PositiveNumber);
  app.add_option("--camera-height", cam_height, "camera height above the floor, metres (--frames)");
  app.add_option("--tilt-deg", tilt_deg, "camera tilt down, degrees (--frames)");
  app.add_option("-o,--out", out, "output folder of the mask pictures (camera mode)");
  CLI11_PARSE(app, argc, argv);
  if (bag_path.empty() == (frames_dir.empty() && !rendered)) {
    std::fprintf(stderr, "hamon-detect: give either --bag, or --frames / --render\n");
    return 2;
  }
  try {
    DetectionLoopOptions opt;
    opt.dwell_s = dwell;
    opt.dwell_radius_m = radius;
    if (!bag_path.empty()) {
      if (!fs::exists(model)) throw FileError(model, "no leg model: run hamon-legs once (it trains one and saves it), or give --model");
      DetectionLoop<> loop(LegPipeline(detect::LegClassifier::load(model)), opt);
      io::RosBag bag(bag_path);
      std::vector<std::vector<detect::Scan2D>> streams;
      for (const auto& t : topics) streams.push_back(io::read_scans(bag, t));
      std::size_t n = streams[0].size(), i = 0;
      for (const auto& s : streams) n = std::min(n, s.size());
      std::map<int, std::vector<Eigen::Vector2d>> trails;
      std::map<int, CameraTarget> targets;
      std::vector<Eigen::Vector2d> cloud;
      std::map<std::string, int> statuses;
      loop.run(
          [&]() -> std::optional<DetectionInput> {
            if (i >= n) return std::nullopt;
            std::vector<detect::Scan2D> now;
            for (const auto& s : streams) now.push_back(s[i]);
            detect::Scan2D scan = now.size() == 1 ? now[0] : detect::merge_scans(now, std::vector<detect::Pose2D>(now.size()), now[0].angle_increment);
            if (i % 10 == 0)
              for (std::size_t b = 0; b < scan.size(); ++b)
                if (scan.valid(b)) cloud.push_back(scan.point(b));
            ++i;
            return DetectionInput{LaserInput{std::move(scan), {}}, std::nullopt};
          },
          [&](const DetectionOutput& o) {
            ++statuses[to_string(o.status)];
            if (!o.message.empty()) std::fprintf(stderr, "scan %zu: %s\n", i, o.message.c_str());
            for (const auto& t : o.tracks) trails[t.id].push_back(t.position());
            for (const auto& t : o.targets) targets[t.track_id] = t;
          });
      const std::string title = fs::path(bag_path).filename().string() + ": tracks (colours), camera targets after " +
                                std::to_string(dwell).substr(0, std::to_string(dwell).find('.') + 2) + " s within " + std::to_string(int(radius * 100)) + " cm (stars)";
      draw_tracks(png, cloud, trails, targets, title);
      const double span = n ? streams[0][n - 1].stamp_s - streams[0][0].stamp_s : 0.0;
      std::printf("%zu scans over %.1f s, %zu tracks, %zu camera targets (dwell %.1f s within %.2f m); wrote %s\n", n, span,
                  trails.size(), targets.size(), dwell, radius, png.c_str());
      for (const auto& [s, c] : statuses) std::printf("  %s: %d\n", s.c_str(), c);
      return 0;
    }

    // Camera mode: no laser, every frame goes through motion -> map -> single image.
    opt.camera_needs_target = false;
    DetectionLoop<> loop(LegPipeline(detect::LegClassifier{}), opt);  // the legs stay unused without scans
    render::CameraPlacement cam;
    cam.height_m = cam_height;
    cam.tilt_rad = tilt_deg * M_PI / 180;
    std::unique_ptr<io::ImageSequenceSource> files;
    std::unique_ptr<render::SyntheticSequence> seq;
    std::shared_ptr<body::BodyRig<body::Human10>> rig;
    if (rendered) {
      static const body::Human10 human;
      rig = std::make_shared<body::BodyRig<body::Human10>>(human);
      const auto mb = body::MotionBody::of(*rig, 1.0);
      namespace mo = body::motions;
      // walks in from the side, turns to the robot and stands still
      body::MotionSequence walk_stand;
      walk_stand.then(body::placed(mo::walk(mb, 2.0, 0.9), 3.0, -1.6, 0.0)).then(mo::turn_around(mb, 1.0, M_PI / 2)).then(mo::stand(mb, 10));
      render::SequenceOptions so;
      so.frames = render_frames;
      so.fps = 10;
      so.camera = cam;
      const body::Motion m = walk_stand.motion();
      seq = std::make_unique<render::SyntheticSequence>([rig, m](double t) { return body::pose_body(*rig, m(t)); }, so);
    } else {
      files = std::make_unique<io::ImageSequenceSource>(frames_dir);
    }
    fs::create_directories(out);
    Frame frame;
    std::vector<cv::Mat> tiles;
    std::map<std::string, int> statuses;
    std::size_t k = 0;
    const Transformf world_T_camera = cam.world_T_camera().cast<float>();
    loop.run(
        [&]() -> std::optional<DetectionInput> {
          if (seq) {
            auto f = seq->next();
            if (!f) return std::nullopt;
            frame = f->to_frame();
          } else {
            auto f = files->next();
            if (!f) return std::nullopt;
            frame = std::move(*f);
          }
          return DetectionInput{std::nullopt, CameraInput{frame.depth_mm.view(), frame.intrinsics, world_T_camera, frame.timestamp_s}};
        },
        [&](const DetectionOutput& o) {
          ++statuses[to_string(o.status)];
          if (o.status == DetectionStatus::end_of_input) return;
          ColorImage pic = io::depth_colormap(frame.depth_mm.view(), 500, 6000);
          std::string label = to_string(o.status);
          if (o.person) {
            io::overlay_mask(pic.view(), o.person->mask.view(), {255, 255, 255}, 0.6f);
            label += std::string(" by ") + detect::to_string(o.person->method);
          }
          for (const auto& p : o.others) io::overlay_mask(pic.view(), p.mask.view(), {200, 200, 200}, 0.4f);
          if (!o.message.empty()) label += ": " + o.message;
          io::draw_label(pic.view(), "#" + std::to_string(k) + " " + label, 4, 14, {255, 255, 255}, 0.4);
          char name[32];
          std::snprintf(name, sizeof name, "mask_%05zu.png", k);
          io::write_image(fs::path(out) / name, pic);
          if (k % 8 == 4 && tiles.size() < 4) tiles.push_back(io::mat_of(pic.view()).clone());
          std::printf("frame %zu: %s\n", k, label.c_str());
          ++k;
        });
    if (!tiles.empty()) {
      cv::Mat sheet;
      cv::hconcat(tiles, sheet);
      io::write_image(fs::path(out) / "masks.png", io::image_from<Rgb8>(sheet));
    }
    std::printf("%zu frames; wrote %s/mask_*.png and masks.png\n", k, out.c_str());
    for (const auto& [s, c] : statuses) std::printf("  %s: %d\n", s.c_str(), c);
  } catch (const Error& e) {
    std::fprintf(stderr, "hamon-detect: %s\n", e.what());
    return 1;
  }
  return 0;
}
