// eval-detect: human detection on synthetic apartment scenes (seed 8.3,
// Table 8). Each case is a rendered sequence (Human10 bodies of varied shape
// and clothing, the Kinect noise model, a robot camera at 1.3 m) with ground
// truth masks. Every method runs on every frame: motion-based removal (3.2,
// stateful over the sequence), map-based removal (3.3, the room map with
// localisation drift), the single-image detector (3.4), and their
// combination in the order of 3.7. A detection counts when its mask overlaps
// a person with AC >= 0.5 (AC as in 8.3); a detection overlapping no person
// is a false positive.
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <hamon/body.hpp>
#include <hamon/core.hpp>
#include <hamon/detect.hpp>
#include <hamon/detect/linemod_verifier.hpp>
#include <hamon/pipeline/detection_loop.hpp>
#include <hamon/io/image_file.hpp>
#include <hamon/io/pictures.hpp>
#include <hamon/render.hpp>
#include <map>
#include <memory>

using namespace hamon;

namespace {

struct Case {
  std::string name, group;
  render::Motion motion;      // empty: nobody in the room
  double start_s = 0;
  int frames = 30;
  bool lying = false;
};

struct Tally {
  int visible = 0, detected = 0, false_pos = 0;
  double ac_sum = 0;
  std::vector<double> ms;
  void add_time(double v) { ms.push_back(v); }
  [[nodiscard]] double rate() const { return visible ? 100.0 * detected / visible : 0.0; }
  [[nodiscard]] double ac() const { return detected ? 100.0 * ac_sum / detected : 0.0; }
  [[nodiscard]] double median_ms() const {
    if (ms.empty()) return 0;
    auto v = ms;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
  }
};

double mask_ac(const Mask& gt, const Mask& rec) {
  std::size_t o = 0, g = 0, r = 0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    o += gt.pixels()[i] && rec.pixels()[i];
    g += gt.pixels()[i] != 0;
    r += rec.pixels()[i] != 0;
  }
  return std::max(g, r) ? double(o) / double(std::max(g, r)) : 0.0;
}

// The fraction of a detection's pixels that lie on the person (0 for an empty mask);
// under 0.3 the detection is a false positive.
double on_person_fraction(const Mask& detection, const Image<std::uint8_t>& person) {
  std::size_t on_person = 0, n = 0;
  for (std::size_t i = 0; i < detection.size(); ++i)
    if (detection.pixels()[i]) {
      ++n;
      on_person += person.pixels()[i] != 0;
    }
  return n ? double(on_person) / double(n) : 0.0;
}

// Scores one method's detections on one frame.
void score(Tally& t, const detect::DetectResult& res, const Mask& gt, bool visible, const Image<std::uint8_t>& person) {
  if (visible) ++t.visible;
  double best = 0;
  for (const auto& p : res.people) {
    const double ac = visible ? mask_ac(gt, p.mask) : 0.0;
    best = std::max(best, ac);
    if (on_person_fraction(p.mask, person) < 0.3) ++t.false_pos;
  }
  if (visible && best >= 0.5) {
    ++t.detected;
    t.ac_sum += best;
  }
}

template <class F>
double time_ms(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"eval-detect: human detection and mask accuracy on synthetic apartment scenes (seed 8.3)"};
  int frames = 30, shapes = 2;
  std::string pictures = "docs/img/detect";
  std::uint64_t seed = 7;
  std::string verbose_group;
  app.add_option("--verbose", verbose_group, "print every frame of this case group (e.g. bend)");
  app.add_option("--frames", frames, "frames per case");
  app.add_option("--shapes", shapes, "body shapes per case (g, s, outfit)");
  app.add_option("--pictures", pictures, "folder for mask pictures (empty: none)");
  app.add_option("--seed", seed, "seed of shapes, outfits and sensor noise");
  std::string templates_path = "linemod-templates.yml.gz", fp_pictures;
  float lm_threshold = 85.0f, lm_iou = 0.65f, gl_threshold = 80.0f, gl_iou = 0.4f;
  app.add_option("--templates", templates_path, "LINEMOD template cache (built and written when missing or stale)");
  app.add_option("--lm-threshold", lm_threshold, "LINEMOD similarity threshold (percent), templates alone");
  app.add_option("--lm-iou", lm_iou, "LINEMOD silhouette IoU threshold, templates alone");
  app.add_option("--gl-threshold", gl_threshold, "LINEMOD similarity threshold with the geometric test");
  app.add_option("--gl-iou", gl_iou, "LINEMOD silhouette IoU threshold with the geometric test");
  detect::HeadShoulderOptions hso;
  float sure_widening = detect::GeometricOrSideView<detect::LinemodVerifier>{}.sure_widening;
  float side_occluded = detect::GeometricOrSideView<detect::LinemodVerifier>{}.side_max_occluded_share;
  detect::MapBackgroundOptions map_options;
  app.add_option("--border-px", hso.border_px, "head/shoulder slabs this near the image border may be cut by it (0: no border rule)")
      ->check(CLI::Range(0, 50));
  app.add_option("--sure-widening", sure_widening, "single-gs: below this shoulder/head ratio the templates decide")
      ->check(CLI::Range(1.0, 5.0));
  app.add_option("--side-occluded-share", side_occluded,
                 "single-gs: candidates whose head outline borders a nearer surface in this share of rows skip the templates (1: off)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--map-voxel", map_options.map_voxel_m, "MapBackgroundOptions::map_voxel_m: the map thinned to one point per voxel (0: as built)")
      ->check(CLI::Range(0.0, 0.05));
  app.add_option("--fp-pictures", fp_pictures, "folder for pictures of frames with false positives of the combination and of single-gs");
  CLI11_PARSE(app, argc, argv);
  cv::setNumThreads(1);  // one core, as the seed's timing

  // The seed's template verification (3.4): ~1,000 head-and-shoulders views.
  detect::LinemodMatchOptions lm_match;
  lm_match.threshold = lm_threshold;
  lm_match.min_iou = lm_iou;
  bool rebuilt = false;
  const auto t_lm0 = std::chrono::steady_clock::now();
  const detect::LinemodVerifier lm = [&] {
    TerminalProgressBar lm_bar;
    return detect::LinemodVerifier::load_or_build(templates_path, {}, lm_match,
                                                  [&](std::size_t d, std::size_t n, std::string_view s) { lm_bar(d, n, s); }, &rebuilt);
  }();
  const double lm_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_lm0).count();
  std::printf("LINEMOD: %d templates %s %s in %.1f s\n", lm.size(), rebuilt ? "rendered, trained and cached to" : "read from",
              templates_path.c_str(), lm_s);
  if (!pictures.empty()) {
    // A contact sheet of template views: poses by rows, yaws by columns.
    const detect::LinemodTemplateOptions to;
    const body::Human10 h10;
    const body::BodyRig<body::Human10> rig10(h10, body::RigOptions{to.body_s});
    const auto mb10 = body::MotionBody::of(rig10, to.body_g);
    render::RenderOptions ro;
    ro.intrinsics = to.intrinsics;
    const render::Renderer r10(ro);
    const int cw = 64, ch = 72, cols = 8;
    cv::Mat sheet(ch * int(to.poses.size()), cw * cols, CV_8UC3, cv::Scalar(0, 0, 0));
    for (std::size_t pi_ = 0; pi_ < to.poses.size(); ++pi_)
      for (int k = 0; k < cols; ++k) {
        const auto tv = detect::detail::render_template(r10, rig10, detect::detail::template_pose(mb10, to.poses[pi_]), to,
                                                        360.0f * float(k) / float(cols), 12.0f, 0.0f);
        const cv::Rect bb = cv::boundingRect(tv.mask);
        if (bb.area() == 0) continue;
        double lo = 0, hi = 0;
        cv::minMaxLoc(tv.depth_mm(bb), &lo, &hi, nullptr, nullptr, tv.mask(bb));
        cv::Mat d8;
        tv.depth_mm(bb).convertTo(d8, CV_8U, -200.0 / std::max(1.0, hi - lo), 228.0 + 200.0 * lo / std::max(1.0, hi - lo));
        cv::Mat col;
        cv::applyColorMap(d8, col, cv::COLORMAP_JET);
        col.setTo(cv::Scalar(0, 0, 0), tv.mask(bb) == 0);
        const double sc = std::min(double(cw) / bb.width, double(ch) / bb.height);
        cv::Mat rs;
        cv::resize(col, rs, cv::Size(), sc, sc, cv::INTER_NEAREST);
        rs.copyTo(sheet(cv::Rect(k * cw + (cw - rs.cols) / 2, int(pi_) * ch + (ch - rs.rows) / 2, rs.cols, rs.rows)));
      }
    std::filesystem::create_directories(pictures);
    cv::imwrite((std::filesystem::path(pictures) / "linemod-templates.png").string(), sheet);
  }
  detect::LinemodVerifier lm_loose = lm;  // shares the templates
  detect::LinemodMatchOptions gl_match = lm_match;
  gl_match.threshold = gl_threshold;
  gl_match.min_iou = gl_iou;
  lm_loose.set_match_options(gl_match);
  const detect::AllOf<detect::GeometricHeadVerifier, detect::LinemodVerifier> geo_lm{{hso}, lm_loose};
  // The geometric test, and the strict templates for the side views it cannot judge.
  detect::GeometricOrSideView<detect::LinemodVerifier> geo_side{hso, lm_loose, sure_widening};
  geo_side.side_max_occluded_share = side_occluded;

  const body::Human10 human;
  const auto K = Intrinsics::kinect_qvga();
  const render::Scene room = render::make_living_room();
  render::CameraPlacement cam;  // robot at the origin looking along +x, 1.3 m, tilted down
  cam.tilt_rad = 0.25;
  const Transformd world_T_camera = cam.world_T_camera();

  // The room's map: clean renders without people from a few robot poses.
  Cloudf map;
  {
    render::Renderer renderer(render::RenderOptions{});
    std::vector<Cloudf> parts;
    for (double yaw : {-0.6, -0.3, 0.0, 0.3, 0.6})
      for (double tilt : {0.15, 0.45}) {
        render::CameraPlacement c = cam;
        c.yaw_rad = yaw;
        c.tilt_rad = tilt;
        render::RenderScene rs;
        rs.scene = room;
        const auto r = renderer.render(rs, c.world_T_camera());
        const auto pc = back_project(r.depth_mm.view(), K);
        parts.push_back(c.world_T_camera().cast<float>().apply(pc.points).cast<float>());
      }
    Eigen::Index n = 0;
    for (const auto& p : parts) n += p.cols();
    map.resize(3, n);
    n = 0;
    for (const auto& p : parts) {
      map.middleCols(n, p.cols()) = p;
      n += p.cols();
    }
  }
  // Stateless between frames: one for every case (the map is thinned once).
  const detect::MapBackgroundRemoval map_bgr(map, map_options);
  std::printf("room map: %ld points, %ld after thinning to %.1f mm voxels\n", long(map.cols()), long(map_bgr.map().cols()),
              1000.0 * map_options.map_voxel_m);
  // Localisation drift: 3 cm and 1 degree.
  const Transformf drift(Eigen::Quaternionf(Eigen::AngleAxisf(0.017f, Eigen::Vector3f::UnitZ())), Eigen::Vector3f(0.03f, -0.02f, 0.0f));
  const Transformf guess = drift * world_T_camera.cast<float>();

  std::map<std::string, std::map<std::string, Tally>> table;  // group -> method -> tally
  const std::vector<std::string> methods = {"motion", "map", "single", "single-lm", "single-gl", "single-gs", "combined", "comb-lm", "comb-seed"};
  Rng rng(seed);
  TerminalProgressBar bar;
  int pictures_written = 0;
  const double pi = 3.14159265358979;

  std::vector<std::pair<double, double>> shape_list;
  for (int k = 0; k < shapes; ++k) shape_list.push_back({rng.uniform(0.9, 1.08), rng.uniform(-0.1, 0.25)});
  std::size_t done = 0;
  const std::size_t total = shape_list.size() * 9;
  for (const auto& [g, s] : shape_list) {
    auto rig = std::make_shared<body::BodyRig<body::Human10>>(human, body::RigOptions{float(s)});
    const auto mb = body::MotionBody::of(*rig, g);
    auto as_render = [rig](body::Motion m) -> render::Motion {
      return [rig, m](double t) { return body::pose_body(*rig, m(t)); };
    };
    namespace mo = body::motions;
    std::vector<Case> cases = {
        {"walking across", "walk", as_render(body::placed(mo::walk(mb, 6, 1.0), 2.6, -1.3, 0.0)), 0.3, frames},
        {"walking towards the robot", "walk", as_render(body::placed(mo::walk(mb, 6, 0.9), 3.6, 0.2, pi / 2)), 0.0, frames},
        {"standing still", "still", as_render(body::placed(mo::stand(mb, 8), 2.7, 0.1, pi / 2 + 0.3)), 0.0, frames},
        {"sitting at the table", "sit", as_render(body::placed(mo::sit_idle(mb, 8), 2.8, 1.5, -pi / 2)), 0.5, frames},
        {"bending", "bend", as_render(body::placed(mo::bend(mb, 4), 2.5, -0.4, pi / 2)), 1.5, frames},
        {"at the image edge", "edge", as_render(body::placed(mo::stand(mb, 8), 2.4, 1.05, pi / 2)), 0.0, frames},
        {"next to the cupboard", "cupboard", as_render(body::placed(mo::stand(mb, 8), 4.2, 0.78, pi / 2)), 0.0, frames},
        {"lying on the floor", "lying", as_render(body::placed(mo::fall_and_lie(mb, 8), 2.2, 0.0, 0.4)), 3.0, frames, true},
        {"empty room", "empty", {}, 0.0, frames},
    };
    for (auto& c : cases) {
      render::SequenceOptions so;
      so.camera = cam;
      so.scene = room;
      so.frames = c.frames;
      so.start_time_s = c.start_s;
      so.seed = rng();
      // Nobody: a person far outside the room, never in view.
      render::Motion m = c.motion ? c.motion : as_render(body::placed(mo::stand(mb, 8), -8.0, 0.0, 0.0));
      render::SyntheticSequence seq(m, so);
      detect::MotionBackgroundRemoval motion_bgr;
      detect::SingleImageOptions sio;
      sio.verification = hso;
      detect::SingleImageDetector single(sio);
      const detect::BasicSingleImageDetector<detect::LinemodVerifier> single_lm(sio, lm);
      const detect::BasicSingleImageDetector<decltype(geo_lm)> single_gl(sio, geo_lm);
      const detect::BasicSingleImageDetector<decltype(geo_side)> single_gs(sio, geo_side);
      detect::FallenPersonDetector falls;
      for (std::size_t i = 0; i < seq.size(); ++i) {
        const auto f = seq.frame(i);
        const detect::GroundPlane ground{f.floor_plane_cam.head<3>(), f.floor_plane_cam.w()};
        const bool visible = c.motion && std::count_if(f.mask.pixels().begin(), f.mask.pixels().end(),
                                                       [](auto p) { return p != 0; }) >= 200;
        detect::DetectResult rm, rmap, rs, rs_lm, rs_gl, rs_gs;
        detect::MapBackgroundRemoval::Output mo_out;
        const double t_motion = time_ms([&] { rm = motion_bgr.update(f.depth_mm.view(), K, ground); });
        const double t_map = time_ms([&] { mo_out = map_bgr(f.depth_mm.view(), K, guess); });
        rmap = mo_out.result;
        const double t_single = time_ms([&] { rs = single(f.depth_mm.view(), K, ground); });
        const double t_single_lm = time_ms([&] { rs_lm = single_lm(f.depth_mm.view(), K, ground); });
        const double t_single_gl = time_ms([&] { rs_gl = single_gl(f.depth_mm.view(), K, ground); });
        const double t_single_gs = time_ms([&] { rs_gs = single_gs(f.depth_mm.view(), K, ground); });
        // Combination (3.7): motion first; when it finds nobody, map then single
        // image. Motion blobs must be shaped like a person (moved furniture and
        // shadows move too): upright ones pass the head-and-shoulders test,
        // lying ones the fall test. Map blobs already passed the human check
        // against a known background.
        auto verified = [&](detect::DetectResult r, auto&& upright_ok) {
          std::erase_if(r.people, [&](const detect::PersonDetection& p) {
            if (p.kind == detect::BlobKind::lying) return !detect::fallen_shape(f.depth_mm.view(), K, p.mask.view(), ground).ok;
            return !upright_ok(p);
          });
          return r;
        };
        double t_verify_lm = 0;
        const detect::DetectResult vm = verified(rm, [&](const detect::PersonDetection& p) {
          return detect::verify_blob(f.depth_mm.view(), K, ground, p.mask.view(), hso).ok;
        });
        detect::DetectResult vm_lm;
        t_verify_lm = time_ms([&] {
          vm_lm = verified(rm, [&](const detect::PersonDetection& p) {
            return detect::verify_blob_with(geo_lm, f.depth_mm.view(), K, ground, p.mask.view()).ok;
          });
        });
        const detect::DetectResult& vmap = rmap;
        // The detection loop's chain (DetectionLoopOptions::map_mask_min_iou):
        // a motion person the map removal sees too gets the map's detection,
        // so the map runs on every frame. comb-seed is the seed's chain, where
        // motion's own mask is kept and the map runs only when motion finds nobody.
        const auto with_map_masks = [&](detect::DetectResult r) {
          detect::adopt_overlapping(r, vmap, float(pipeline::DetectionLoopOptions{}.map_mask_min_iou));
          return r;
        };
        const detect::DetectResult rc_seed = vm_lm.found() ? vm_lm : (vmap.found() ? vmap : rs_gl);
        const double t_comb_seed = t_motion + t_verify_lm + (vm_lm.found() ? 0.0 : t_map + (vmap.found() ? 0.0 : t_single_gl));
        detect::DetectResult rc = vm.found() ? with_map_masks(vm) : (vmap.found() ? vmap : rs);
        const double t_comb = t_motion + t_map + (vm.found() || vmap.found() ? 0.0 : t_single);
        detect::DetectResult rc_lm = vm_lm.found() ? with_map_masks(vm_lm) : (vmap.found() ? vmap : rs_gl);
        const double t_comb_lm = t_motion + t_verify_lm + t_map + (vm_lm.found() || vmap.found() ? 0.0 : t_single_gl);
        auto& row = table[c.group];
        score(row["motion"], rm, f.mask, visible, f.person);
        score(row["map"], rmap, f.mask, visible, f.person);
        score(row["single"], rs, f.mask, visible, f.person);
        score(row["combined"], rc, f.mask, visible, f.person);
        score(row["single-lm"], rs_lm, f.mask, visible, f.person);
        score(row["single-gl"], rs_gl, f.mask, visible, f.person);
        score(row["single-gs"], rs_gs, f.mask, visible, f.person);
        score(row["comb-lm"], rc_lm, f.mask, visible, f.person);
        score(row["comb-seed"], rc_seed, f.mask, visible, f.person);
        if (c.group == verbose_group) {
          auto best = [&](const detect::DetectResult& r) {
            double b = 0;
            for (const auto& p : r.people) b = std::max(b, mask_ac(f.mask, p.mask));
            return b;
          };
          std::printf("%s frame %zu gt_px=%ld | motion %zu %.2f | map %s %zu %.2f | single %zu %.2f\n", c.group.c_str(), i,
                      long(std::count(f.mask.pixels().begin(), f.mask.pixels().end(), 255)), rm.people.size(), best(rm),
                      detect::to_string(rmap.status), rmap.people.size(), best(rmap), rs.people.size(), best(rs));
          // Every single-image detection: how much of it is on the person (under 0.3: a false positive).
          for (const auto& p : rs.people) {
            const auto n = std::size_t(std::count_if(p.mask.pixels().begin(), p.mask.pixels().end(), [](std::uint8_t x) { return x != 0; }));
            const Eigen::Vector3f hg = ground.ground_T_camera() * p.head_camera;
            const auto hs = detect::verify_head_shoulders(f.depth_mm.view(), K, ground, p.mask.view(), hg, hso);
            std::printf("    detection: %.2f on the person, %zu px, head (%.2f %.2f %.2f) top %.2f bottom %.2f major %.2f minor %.2f | head %.2f m%s "
                        "shoulders %.2f m%s\n",
                        on_person_fraction(p.mask, f.person), n, double(hg.x()), double(hg.y()), double(hg.z()), double(p.geometry.top_m), double(p.geometry.bottom_m),
                        double(p.geometry.major_m), double(p.geometry.minor_m), double(hs.head_width_m),
                        hs.head_truncated ? " (at the border)" : "", double(hs.shoulder_width_m),
                        hs.shoulders_truncated ? " (at the border)" : "");
          }
          for (const auto& p : rs_gs.people) {
            const Eigen::Vector3f hg = ground.ground_T_camera() * p.head_camera;
            std::printf("    single-gs detection: %.2f on the person, %zu px, head (%.2f %.2f %.2f), score %.2f, top %.2f bottom %.2f major %.2f minor %.2f\n", on_person_fraction(p.mask, f.person),
                        std::size_t(std::count_if(p.mask.pixels().begin(), p.mask.pixels().end(), [](std::uint8_t x) { return x != 0; })),
                        double(hg.x()), double(hg.y()), double(hg.z()), double(p.score), double(p.geometry.top_m), double(p.geometry.bottom_m), double(p.geometry.major_m), double(p.geometry.minor_m));
          }
          // The single-image detector stage by stage for the candidate nearest the person's highest point.
          const auto heads = detect::HeadDetector(sio.heads)(f.depth_mm.view(), K, ground);
          const auto truth = detect::blob_head(f.depth_mm.view(), K, ground, f.mask.view());
          const detect::HeadCandidate* near = nullptr;
          for (const auto& hc : heads.candidates)
            if (truth && (!near || (hc.head_ground - truth->head_ground).norm() < (near->head_ground - truth->head_ground).norm())) near = &hc;
          if (!truth || !near) {
            std::printf("    single: %zu candidates, none near the person%s\n", heads.candidates.size(), truth ? "" : " (no truth head)");
          } else {
            const Mask planes = detect::large_planes(f.depth_mm.view(), K, ground.normal, sio.planes);
            const Mask m = detect::segment_from_head(f.depth_mm.view(), K, ground, near->u, near->v, sio.segmentation, planes.view());
            const auto geom = detect::measure_blob(f.depth_mm.view(), K, m.view(), ground);
            const auto kind = detect::classify_blob(geom, sio.human);
            const auto hs = detect::verify_head_shoulders(f.depth_mm.view(), K, ground, m.view(), near->head_ground, sio.verification);
            std::printf("    single: %zu candidates, nearest %.2f m from the true head (%.2f m high) | segment AC %.2f top %.2f bottom %.2f "
                        "major %.2f minor %.2f -> %s | head %.2f m (%d%s) shoulders %.2f m (%d%s) -> %s\n",
                        heads.candidates.size(), double((near->head_ground - truth->head_ground).norm()), double(truth->head_ground.z()),
                        mask_ac(f.mask, m), double(geom.top_m), double(geom.bottom_m), double(geom.major_m), double(geom.minor_m),
                        kind == detect::BlobKind::upright ? "upright" : kind == detect::BlobKind::lying ? "lying" : "not human",
                        double(hs.head_width_m), hs.head_points, hs.head_truncated ? ", at the border" : "", double(hs.shoulder_width_m),
                        hs.shoulder_points, hs.shoulders_truncated ? ", at the border" : "", hs.ok ? "ok" : "fails");
          }
        }
        if (c.group == verbose_group && i == 0) {
          auto pic = io::depth_colormap(f.depth_mm.view());
          for (const auto& p : rs.people) io::overlay_mask(pic.view(), p.mask.view(), {255, 0, 255}, 0.6f);
          for (const auto& p : rmap.people) io::overlay_mask(pic.view(), p.mask.view(), {0, 255, 0}, 0.4f);
          io::write_image("eval-detect-" + c.group + ".png", pic);
        }
        if (!fp_pictures.empty())  // the RESULT line's chain and the headline single-image detector
          for (const auto& [tag, res] : {std::pair<const char*, const detect::DetectResult*>{"fp-", &rc_lm}, {"fp-single-gs-", &rs_gs}}) {
            Tally tmp;
            score(tmp, *res, f.mask, visible, f.person);
            if (!tmp.false_pos) continue;
            auto pic = io::depth_colormap(f.depth_mm.view());
            for (const auto& p : res->people) io::overlay_mask(pic.view(), p.mask.view(), {0, 255, 0}, 0.5f);
            io::overlay_mask(pic.view(), f.mask.view(), {255, 0, 0}, 0.3f);
            io::write_image(std::filesystem::path(fp_pictures) /
                                (tag + c.group + "-" + std::to_string(&c - &cases[0]) + "-" + std::to_string(i) + ".png"),
                            pic);
          }
        row["motion"].add_time(t_motion);
        row["map"].add_time(t_map);
        row["single"].add_time(t_single);
        row["combined"].add_time(t_comb);
        row["single-lm"].add_time(t_single_lm);
        row["single-gl"].add_time(t_single_gl);
        row["single-gs"].add_time(t_single_gs);
        row["comb-lm"].add_time(t_comb_lm);
        row["comb-seed"].add_time(t_comb_seed);
        if (c.lying) {
          auto& fr = row["fall"];
          fr.visible += visible;
          const auto fl = falls(rc, f.depth_mm.view(), K, ground);
          fr.detected += visible && !fl.empty();
          fr.false_pos += !visible && !fl.empty();
        }
        if (!pictures.empty() && i == seq.size() / 2 && &c - &cases[0] < 9 && pictures_written < 9 && g == shape_list[0].first) {
          auto pic = io::depth_colormap(f.depth_mm.view());
          for (const auto& p : rc_lm.people) io::overlay_mask(pic.view(), p.mask.view(), {0, 255, 0}, 0.5f);
          const std::string label =
              c.name + (rc_lm.people.empty() ? ": nobody" : std::string(": ") + detect::to_string(rc_lm.people[0].method));
          io::draw_label(pic.view(), label, 4, 14);
          std::string file = c.group + ".png";
          io::write_image(std::filesystem::path(pictures) / file, pic);
          ++pictures_written;
        }
      }
      bar(++done, total, "cases");
    }
  }

  std::printf("\n%-9s", "case");
  for (const auto& m : methods) std::printf(" | %-9s det%%  AC%% FP   ms", m.c_str());
  std::printf("\n");
  std::map<std::string, Tally> all;
  for (const auto& [group, row] : table) {
    std::printf("%-9s", group.c_str());
    for (const auto& m : methods) {
      auto it = row.find(m);
      if (it == row.end()) continue;
      const auto& t = it->second;
      std::printf(" | %5.1f %5.1f %3d %5.1f", t.rate(), t.ac(), t.false_pos, t.median_ms());
      auto& a = all[m];
      a.visible += t.visible;
      a.detected += t.detected;
      a.false_pos += t.false_pos;
      a.ac_sum += t.ac_sum;
      a.ms.insert(a.ms.end(), t.ms.begin(), t.ms.end());
    }
    std::printf("\n");
  }
  std::printf("%-9s", "ALL");
  for (const auto& m : methods) {
    const auto& t = all[m];
    std::printf(" | %5.1f %5.1f %3d %5.1f", t.rate(), t.ac(), t.false_pos, t.median_ms());
  }
  std::printf("\n");
  if (table.count("lying")) {
    const auto& fr = table["lying"]["fall"];
    std::printf("falls: %d of %d lying frames reported, %d false falls\n", fr.detected, fr.visible, fr.false_pos);
  }
  std::printf("seed Table 8 (single image, LUM dataset): detection 65.61 %%, mask accuracy 83.69 %%, no false positives\n");
  const auto& c = all["comb-lm"];
  const auto& cg = all["combined"];
  const auto& si = all["single"];
  const auto& sl = all["single-lm"];
  const auto& sg = all["single-gl"];
  const auto& ss = all["single-gs"];
  const auto& cs = all["comb-seed"];
  std::printf("RESULT detect_pct=%.2f mask_pct=%.2f false_pos=%d ms_per_frame=%.2f geo_detect_pct=%.2f geo_false_pos=%d "
              "single_detect_pct=%.2f single_mask_pct=%.2f single_false_pos=%d single_ms=%.2f "
              "lm_single_detect_pct=%.2f lm_single_mask_pct=%.2f lm_single_false_pos=%d lm_single_ms=%.2f "
              "gl_single_detect_pct=%.2f gl_single_false_pos=%d gl_single_ms=%.2f "
              "gs_single_detect_pct=%.2f gs_single_mask_pct=%.2f gs_single_false_pos=%d gs_single_ms=%.2f templates=%d template_s=%.1f "
              "seed_chain_detect_pct=%.2f seed_chain_mask_pct=%.2f seed_chain_false_pos=%d seed_chain_ms=%.2f\n",
              c.rate(), c.ac(), c.false_pos, c.median_ms(), cg.rate(), cg.false_pos, si.rate(), si.ac(), si.false_pos,
              si.median_ms(), sl.rate(), sl.ac(), sl.false_pos, sl.median_ms(), sg.rate(), sg.false_pos, sg.median_ms(), ss.rate(), ss.ac(),
              ss.false_pos, ss.median_ms(), lm.size(),
              lm_s, cs.rate(), cs.ac(), cs.false_pos, cs.median_ms());
  return 0;
}
