// hamon-frames: reads any frame source and writes colour-mapped depth PNGs,
// colour PNGs and a back-projected PLY of the first frame.
//   hamon-frames                      # the embedded synthetic scene
//   hamon-frames --frames DIR         # a folder of depth (+colour) images
//   hamon-frames --oni FILE | --device URI   (OpenNI2 builds)
#include <CLI/CLI.hpp>
#include <cstdio>
#include <hamon/io.hpp>

int main(int argc, char** argv) {
  CLI::App app{"hamon-frames: read RGB-D frames, write pictures and a point cloud"};
  std::string frames_dir, oni, device, out = "hamon-frames-out";
  int max_frames = 100000, synthetic = 30;
  app.add_option("--frames", frames_dir, "folder of *depth*.png/tiff (+ *rgb*) images");
  app.add_option("--oni", oni, "OpenNI2 recording (.oni)");
  app.add_option("--device", device, "OpenNI2 device URI");
  app.add_option("--synthetic", synthetic, "frames of the embedded synthetic scene (default input)");
  app.add_option("--max-frames", max_frames, "stop after this many frames");
  app.add_option("-o,--out", out, "output folder");
  CLI11_PARSE(app, argc, argv);

  try {
    std::function<std::optional<hamon::Frame>()> next;
    std::size_t total = 0;
    std::unique_ptr<hamon::io::ImageSequenceSource> seq;
    std::unique_ptr<hamon::io::SyntheticSource> syn;
#if defined(HAMON_HAVE_OPENNI2)
    std::unique_ptr<hamon::io::OpenNI2Source> ni;
#endif
    if (!frames_dir.empty()) {
      seq = std::make_unique<hamon::io::ImageSequenceSource>(frames_dir);
      total = seq->size();
      next = [&] { return seq->next(); };
    } else if (!oni.empty() || !device.empty()) {
#if defined(HAMON_HAVE_OPENNI2)
      ni = std::make_unique<hamon::io::OpenNI2Source>(oni.empty() ? device : oni);
      next = [&]() -> std::optional<hamon::Frame> {
        hamon::Frame f;
        const auto st = ni->next(f);
        if (st == hamon::FrameStatus::ok) return f;
        if (st == hamon::FrameStatus::timeout) std::fprintf(stderr, "OpenNI2: no frame within the timeout, stopping\n");
        return std::nullopt;
      };
#else
      std::fprintf(stderr, "this build of hamon has no OpenNI2 support\n");
      return 2;
#endif
    } else {
      hamon::io::SyntheticSourceOptions opt;
      opt.frames = synthetic;
      syn = std::make_unique<hamon::io::SyntheticSource>(opt);
      total = syn->size();
      next = [&] { return syn->next(); };
    }
    total = std::min<std::size_t>(total ? total : std::size_t(max_frames), std::size_t(max_frames));
    hamon::TerminalProgressBar bar;
    std::filesystem::create_directories(out);
    int n = 0;
    while (n < max_frames) {
      std::optional<hamon::Frame> f;
      try {
        f = next();
      } catch (const hamon::FileError& e) {
        std::fprintf(stderr, "skipping a bad frame: %s\n", e.what());
        continue;
      }
      if (!f) break;
      char name[64];
      std::snprintf(name, sizeof name, "frame_%05d", n);
      hamon::io::write_image(std::filesystem::path(out) / (std::string(name) + "_depth.png"),
                             hamon::io::depth_colormap(f->depth_mm.view()));
      if (f->color) hamon::io::write_image(std::filesystem::path(out) / (std::string(name) + "_color.png"), *f->color);
      if (n == 0) {
        const auto pc = hamon::back_project(f->depth_mm.view(), f->intrinsics);
        hamon::io::write_ply(std::filesystem::path(out) / "frame_00000.ply", pc.points);
      }
      ++n;
      bar(std::size_t(n), total, "frames");
    }
    std::printf("wrote %d frames to %s/ (frame_*_depth.png, frame_*_color.png, frame_00000.ply)\n", n,
                out.c_str());
    return n > 0 ? 0 : 1;
  } catch (const hamon::Error& e) {
    std::fprintf(stderr, "hamon-frames: %s\n", e.what());
    return 1;
  }
}
