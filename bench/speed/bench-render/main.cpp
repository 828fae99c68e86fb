// bench-render: time per QVGA frame of the z-buffer renderer (a walking
// 10k-triangle person plus a furnished room), of a 10k-vertex (~20k-triangle)
// person, of the Kinect sensor model, and of a whole SyntheticSequence frame.
// Medians over many frames of thread CPU time on one core.
//   bench-render [--frames 300] [--seed 1]
// Ends with: RESULT render_ms=... sensor_ms=... render_10kv_ms=... render_22kv_ms=... color_noise_ms=... frame_ms=...
#include <CLI/CLI.hpp>
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <hamon/render.hpp>
#include <vector>

using namespace hamon;

// Thread CPU time: the machine is shared, and CPU time does not count the
// time slices other processes take (wall time under load would).
struct Clock {
  using time_point = double;
  static double now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
  }
};

namespace {

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}
double ms_since(Clock::time_point t0) { return Clock::now() - t0; }

// Render time of `frames` frames of a walking figure; returns the median in ms.
double bench_render(const render::StickFigure& fig, int frames, const render::Renderer& r, const Transformd& T,
                    int& pixels_out) {
  const auto motion = render::stick_walk_circle(fig, {2.4, 0.0}, 0.9, 0.8);
  render::RenderScene scene;
  scene.scene = render::make_living_room();
  scene.persons.push_back({motion(0), render::PartPalette::from_outfit(render::StickFigure::roles(), render::Outfit{})});
  render::RenderResult out;
  std::vector<double> t;
  long pixels = 0;
  for (int i = 0; i < frames + 5; ++i) {
    scene.persons[0].body = motion(i / 30.0);  // posing is not part of rendering
    const auto t0 = Clock::now();
    r.render(scene, T, out);
    if (i >= 5) t.push_back(ms_since(t0));  // the first frames allocate
    pixels += std::count(out.mask.pixels().begin(), out.mask.pixels().end(), std::uint8_t(255));
  }
  pixels_out = int(pixels / (frames + 5));
  return median(t);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench-render: QVGA render, sensor model and synthetic frame times (one core)"};
  int frames = 300;
  std::uint64_t seed = 1;
  app.add_option("--frames", frames, "frames to time per measurement")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "sensor noise seed");
  CLI11_PARSE(app, argc, argv);

  render::CameraPlacement cam;
  cam.height_m = 1.3;
  cam.tilt_rad = 0.26;
  const Transformd T = cam.world_T_camera();
  const render::Renderer renderer;  // Kinect QVGA
  const auto scene_tris = render::make_living_room().triangle_count();

  render::StickFigureOptions o10k;
  o10k.segments = 25;
  o10k.rings = 10;  // 4 * 25 * 10 * 10 parts = 10,000 triangles
  const render::StickFigure fig10k(o10k);
  int px10k = 0;
  const double render_ms = bench_render(fig10k, frames, renderer, T, px10k);
  std::printf("render, person %ld triangles + room %ld triangles, QVGA: median %.3f ms (person ~%d px)\n",
              long(fig10k.triangle_count()), long(scene_tris), render_ms, px10k);

  render::StickFigureOptions o10kv;
  o10kv.segments = 36;
  o10kv.rings = 14;  // 10,100 vertices, 20,160 triangles, as a Human10 skin of >= 10k vertices
  const render::StickFigure fig10kv(o10kv);
  int px10kv = 0;
  const double render_10kv_ms = bench_render(fig10kv, frames, renderer, T, px10kv);
  std::printf("render, person %ld vertices / %ld triangles + room, QVGA: median %.3f ms\n",
              long(fig10kv.pose({}).mesh.vertex_count()), long(fig10kv.triangle_count()), render_10kv_ms);

  render::StickFigureOptions o22kv;
  o22kv.segments = 50;
  o22kv.rings = 22;  // 22,020 vertices, 44,000 triangles: the size of body::Human10's skin
  const render::StickFigure fig22kv(o22kv);
  int px22kv = 0;
  const double render_22kv_ms = bench_render(fig22kv, frames, renderer, T, px22kv);
  std::printf("render, person %ld vertices / %ld triangles + room, QVGA: median %.3f ms\n",
              long(fig22kv.pose({}).mesh.vertex_count()), long(fig22kv.triangle_count()), render_22kv_ms);

  // Sensor model on a rendered frame (depth + normals).
  render::RenderScene scene;
  scene.scene = render::make_living_room();
  scene.persons.push_back({render::stick_walk_circle(fig10k, {2.4, 0.0}, 0.9, 0.8)(1.0),
                           render::PartPalette::from_outfit(render::StickFigure::roles(), render::Outfit{})});
  const auto rr = renderer.render(scene, T);
  const render::SensorModel sensor;
  std::vector<double> ts, tc;
  long valid = 0;
  for (int i = 0; i < frames; ++i) {
    auto t0 = Clock::now();
    const auto d = sensor.apply(rr.depth_m, rr.normals, rr.intrinsics, seed + std::uint64_t(i));
    ts.push_back(ms_since(t0));
    valid += std::count_if(d.pixels().begin(), d.pixels().end(), [](auto x) { return x != 0; });
    ColorImage c = rr.color;
    t0 = Clock::now();
    sensor.apply_color(c, seed + std::uint64_t(i));
    tc.push_back(ms_since(t0));
  }
  const double sensor_ms = median(ts), color_ms = median(tc);
  std::printf("sensor model (depth), QVGA: median %.3f ms (%.1f %% of pixels read)\n", sensor_ms,
              100.0 * double(valid) / double(frames) / double(rr.depth_m.size()));
  std::printf("sensor model (colour noise), QVGA: median %.3f ms\n", color_ms);

  // A whole SyntheticSequence frame: posing, rendering, sensor, copies.
  render::SequenceOptions so;
  so.frames = std::max(frames, 1);
  so.seed = seed;
  so.camera = cam;
  const render::SyntheticSequence seq(render::stick_walk_circle(fig10k, {2.4, 0.0}, 0.9, 0.8), so);
  std::vector<double> tf;
  for (int i = 0; i < std::min(frames, 200); ++i) {
    const auto t0 = Clock::now();
    const auto f = seq.frame(std::size_t(i));
    tf.push_back(ms_since(t0));
    if (f.depth_mm.empty()) return 1;
  }
  const double frame_ms = median(tf);
  std::printf("SyntheticSequence::frame (10k-triangle person, room, sensor): median %.3f ms = %.0f frames/s\n", frame_ms,
              1000.0 / frame_ms);
  std::printf("real-time budget at 30 fps: render + sensor use %.1f %% of a frame\n", 100.0 * (render_ms + sensor_ms) / (1000.0 / 30));
  std::printf("RESULT render_ms=%.3f sensor_ms=%.3f render_10kv_ms=%.3f render_22kv_ms=%.3f color_noise_ms=%.3f frame_ms=%.3f\n",
              render_ms, sensor_ms, render_10kv_ms, render_22kv_ms, color_ms, frame_ms);
  return 0;
}
