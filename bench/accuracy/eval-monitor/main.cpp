// eval-monitor: the home-environment monitoring of seed 7 on synthetic
// point-cloud sequences with known events (table workspace pick-up / put-back
// with a masked hand, fallen objects, a chair moved into a path, a cupboard
// door left open), and the table-top cluster scores on the real OSD scenes.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <functional>
#include <hamon/io/pcl_cloud.hpp>
#include <hamon/monitor.hpp>
#include <iostream>
#include <map>

using namespace hamon;
using namespace hamon::monitor;

namespace {

constexpr int kHand = 9;
const Rgb8 kSkin{230, 180, 150};

struct GtEvent {
  EventKind kind;
  double time_s;
  Eigen::Vector3d world_m;  // where it happened (world frame), NaN = anywhere
  std::string what;
  std::string label = {};  // when set, the predicted label must equal it (obstacle size class)
};

struct SeqResult {
  std::string name;
  std::vector<WorkspaceEvent> predicted;     // positions in the cloud frame
  std::vector<GtEvent> truth;
  Eigen::Isometry3d world_T_camera;
  double ms_total = 0;
  int frames = 0;
};

struct Score {
  int tp = 0, fp = 0, fn = 0;
  double dt_sum = 0;
};

Score score(const SeqResult& s, double tol_s, double tol_m, bool verbose) {
  Score sc;
  std::vector<bool> used(s.truth.size(), false);
  for (const auto& e : s.predicted) {
    const Eigen::Vector3d w = s.world_T_camera * e.position_m.cast<double>();
    int best = -1;
    double bdt = tol_s;
    for (std::size_t g = 0; g < s.truth.size(); ++g) {
      const auto& t = s.truth[g];
      if (used[g] || t.kind != e.kind || (!t.label.empty() && t.label != e.label)) continue;
      if (t.world_m.allFinite() && (t.world_m - w).head<2>().norm() > tol_m) continue;
      const double dt = std::abs(t.time_s - e.time_s);
      if (dt <= bdt) bdt = dt, best = int(g);
    }
    if (best >= 0) {
      used[std::size_t(best)] = true;
      ++sc.tp;
      sc.dt_sum += bdt;
    } else {
      ++sc.fp;
    }
    if (verbose)
      std::printf("  %-8s predicted %-15s t=%6.2f (reported %6.2f) id=%d %s%s\n", s.name.c_str(), to_string(e.kind), e.time_s,
                  e.reported_s, e.object_id, e.label.c_str(), best >= 0 ? "  [match]" : "  [FALSE]");
  }
  for (std::size_t g = 0; g < s.truth.size(); ++g) {
    if (!used[g]) ++sc.fn;
    if (verbose && !used[g])
      std::printf("  %-8s MISSED    %-15s t=%6.2f %s\n", s.name.c_str(), to_string(s.truth[g].kind), s.truth[g].time_s,
                  s.truth[g].what.c_str());
  }
  return sc;
}

// The person mask as a detector might give it: eroded by `g_shrink_px` pixels,
// so the person's outline leaks into the cloud.
int g_shrink_px = 0;
Mask person_mask(const PrimitiveFrame& f) {
  Mask m = f.mask_of(kHand);
  if (g_shrink_px <= 0) return m;
  Mask inv(m.width(), m.height());
  for (std::size_t i = 0; i < m.size(); ++i) inv.pixels()[i] = m.pixels()[i] ? 0 : 255;
  const Mask grown = detail::dilate(inv, g_shrink_px);
  for (std::size_t i = 0; i < m.size(); ++i) m.pixels()[i] = grown.pixels()[i] ? 0 : 255;
  return m;
}

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// ---------------------------------------------------------------- table --
// A table with a cup, a pillbox and a plate; a hand (masked) picks objects up
// and puts them back; a bottle arrives as a new object.
struct Carry {
  std::string obj;
  double grab_s, lift_end_s;  // picked: grab at grab_s, leaves over [grab_s, lift_end_s]
  bool put;                   // true: reverse (arrives, set down at grab_s)
  Eigen::Vector3d rest;       // rest position (base centre) on the table
};

std::vector<Primitive> table_base() {
  std::vector<Primitive> s;
  s.push_back(Primitive::box({0, 0, -0.05}, {6, 6, 0.1}, 1, {90, 90, 90}));
  s.push_back(Primitive::box({0, 0, 0.725}, {1.2, 0.8, 0.05}, 2, {160, 120, 80}));
  s.push_back(Primitive::box({0, 0, 0.35}, {0.1, 0.1, 0.7}, 2, {160, 120, 80}));
  return s;
}
Primitive object_at(const std::string& name, const Eigen::Vector3d& base) {
  if (name == "cup") return Primitive::cylinder(base, 0.04, 0.10, 20, {220, 30, 30});
  if (name == "pillbox") return Primitive::box(base + Eigen::Vector3d(0, 0, 0.015), {0.08, 0.05, 0.03}, 30, {30, 30, 220});
  if (name == "plate") return Primitive::cylinder(base, 0.11, 0.02, 40, {240, 240, 240});
  return Primitive::cylinder(base, 0.035, 0.20, 50, {30, 200, 30});  // bottle
}

SeqResult run_table(const Intrinsics& K, double fps, std::uint64_t seed) {
  SeqResult r;
  r.name = "table";
  r.world_T_camera = camera_look_at({0.0, -1.1, 1.45}, {0.0, 0.0, 0.75});
  // object -> position over time: rest, or carried by the hand, or away
  const std::vector<Carry> script = {
      {"cup", 4.0, 4.6, false, {-0.2, 0.0, 0.75}},      {"cup", 11.0, 11.6, true, {-0.35, 0.2, 0.75}},
      {"pillbox", 15.0, 15.6, false, {0.1, 0.1, 0.75}}, {"bottle", 20.0, 20.6, true, {0.0, 0.25, 0.75}},
      {"pillbox", 25.0, 25.6, true, {-0.1, -0.25, 0.75}}, {"plate", 30.0, 30.6, false, {0.25, -0.15, 0.75}}};
  for (const auto& c : script) {
    const EventKind k = !c.put ? EventKind::picked_up : c.obj == "bottle" ? EventKind::new_object : EventKind::put_back;
    r.truth.push_back({k, c.grab_s, c.rest, c.obj});
  }
  const double duration = 36.0;
  auto frame_at = [&](double t) {
    auto s = table_base();
    std::map<std::string, std::optional<Eigen::Vector3d>> where = {
        {"cup", Eigen::Vector3d(-0.2, 0.0, 0.75)}, {"pillbox", Eigen::Vector3d(0.1, 0.1, 0.75)},
        {"plate", Eigen::Vector3d(0.25, -0.15, 0.75)}, {"bottle", std::nullopt}};
    std::optional<Eigen::Vector3d> hand;
    for (const auto& c : script) {
      const double reach0 = c.grab_s - 1.0;  // the hand comes in over 1 s before the grab and leaves 0.6 s after
      if (!c.put) {
        if (t >= c.lift_end_s) where[c.obj] = std::nullopt;
        if (t >= reach0 && t < c.grab_s) hand = c.rest + Eigen::Vector3d(-0.07 - 0.3 * (c.grab_s - t), 0, 0.06);
        if (t >= c.grab_s && t < c.lift_end_s) {
          const double a = (t - c.grab_s) / (c.lift_end_s - c.grab_s);
          where[c.obj] = c.rest + Eigen::Vector3d(-0.5 * a, -0.2 * a, 0.45 * a);
          hand = *where[c.obj] + Eigen::Vector3d(-0.07, 0, 0.06);
        }
      } else {
        if (t < reach0) { /* not yet */
        } else if (t < c.grab_s) {
          const double a = (c.grab_s - t) / 1.0;  // arriving: from high and far to the rest place
          where[c.obj] = c.rest + Eigen::Vector3d(-0.5 * a, -0.2 * a, 0.45 * a);
          hand = *where[c.obj] + Eigen::Vector3d(-0.07, 0, 0.06);
        } else {
          where[c.obj] = c.rest;
          if (t < c.lift_end_s) hand = c.rest + Eigen::Vector3d(-0.07 - 0.5 * (t - c.grab_s), 0, 0.06);
        }
      }
    }
    for (const auto& [name, pos] : where)
      if (pos) s.push_back(object_at(name, *pos));
    if (hand) {
      s.push_back(Primitive::box(*hand, {0.06, 0.09, 0.12}, kHand, kSkin));
      s.push_back(Primitive::box(*hand + Eigen::Vector3d(-0.28, 0, 0.05), {0.5, 0.08, 0.08}, kHand, kSkin));
    }
    return s;
  };
  // the map's table surface in the cloud frame
  LargeObject table{"table", "Kitchen table", "kitchen", Eigen::Isometry3d::Identity(), {1.2, 0.8, 0.75}, {}, {}};
  table.world_T_object.translation() << -0.6, -0.4, 0;
  table.surface = SupportingSurface{{0.6, 0.4, 0.75}, {1.2, 0.8}};
  const auto surface = surface_in_cloud(table, r.world_T_camera.inverse());
  WorkspaceOptions wopt;
  KeyFrameTracker tracker;
  Workspace ws;
  int n = 0;
  for (double t = 0; t < duration; t += 1.0 / fps, ++n) {
    const auto f = render_primitives(frame_at(t), K, r.world_T_camera, 0.0015, 0.0015, seed + std::uint64_t(n));
    const Mask hand = person_mask(f);
    const double t0 = now_ms();
    // The workspace is found when monitoring starts (seed 7.2), then reused.
    if (ws.status != WorkspaceStatus::ok) ws = find_workspace(f.points, hand, wopt, surface);
    const auto clusters = find_clusters(f.points, hand, ws, wopt);
    std::vector<ClusterShape> shapes;
    for (const auto& c : clusters) shapes.push_back(c.shape);
    for (auto& e : tracker.update(t, shapes)) r.predicted.push_back(e);
    r.ms_total += now_ms() - t0;
    ++r.frames;
  }
  return r;
}

// ---------------------------------------------------------------- floor --
// Fallen objects (7.3) and, with a path, obstacles (7.1.1).
SeqResult run_floor(const Intrinsics& K, double fps, std::uint64_t seed, bool path_case) {
  SeqResult r;
  r.name = path_case ? "path" : "fallen";
  r.world_T_camera = camera_look_at({0.0, -0.5, 1.6}, {0.0, 2.0, 0.0});
  const double duration = 14.0;
  // fallen: cup falls from the table edge at 3.0 s (lands 3.4 s), pillbox at 8.0 (lands 8.4)
  // path: chair pushed from 3.0 to 5.0 onto the path; a shoe box dropped on the path at 9.0
  // the person walks across (masked); on the path it keeps clear of the chair
  auto person_x = [&](double t) { return path_case ? 1.6 - 0.1 * t : -1.2 + 0.15 * t; };
  auto scene_at = [&](double t) {
    std::vector<Primitive> s;
    s.push_back(Primitive::box({0, 2.0, -0.05}, {6, 6, 0.1}, 1, {90, 90, 90}));
    s.push_back(Primitive::box({0, 4.0, 1.25}, {6, 0.1, 2.5}, 2, {200, 200, 190}));
    s.push_back(Primitive::box({1.0, 2.8, 0.375}, {0.8, 0.6, 0.75}, 3, {160, 120, 80}));  // a low table
    s.push_back(Primitive::box({person_x(t), 2.0, 0.85}, {0.45, 0.3, 1.7}, kHand, kSkin));
    if (!path_case) {
      auto fall = [&](double t0, Eigen::Vector3d from, Eigen::Vector3d to, int which) {
        if (t < t0) return;
        const double a = std::min(1.0, (t - t0) / 0.4);
        const Eigen::Vector3d p = from + (to - from) * a * a;
        // the second is a tea box: a pillbox 2.4 m away is at the Kinect's noise floor (see docs/monitor.md)
        s.push_back(which == 0 ? object_at("cup", p) : Primitive::box(p + Eigen::Vector3d(0, 0, 0.03), {0.12, 0.08, 0.06}, 30, {200, 160, 40}));
      };
      fall(3.0, {0.45, 2.6, 0.75}, {0.3, 1.8, 0.0}, 0);
      fall(8.0, {0.6, 2.6, 0.75}, {0.0, 1.3, 0.0}, 1);
    } else {
      const double a = std::clamp((t - 3.0) / 2.0, 0.0, 1.0);
      s.push_back(Primitive::box({-1.4 + 0.8 * a, 2.6, 0.45}, {0.45, 0.45, 0.9}, 30, {100, 60, 30}));  // chair
      if (t >= 9.0) {
        const double b = std::min(1.0, (t - 9.0) / 0.3);
        s.push_back(Primitive::box({0.6, 1.5, 0.06 + 0.5 * (1 - b) * (1 - b)}, {0.25, 0.15, 0.12}, 40, {20, 20, 20}));
      }
    }
    return s;
  };
  if (!path_case) {
    r.truth.push_back({EventKind::fallen_object, 3.4, {0.3, 1.8, 0}, "cup"});
    r.truth.push_back({EventKind::fallen_object, 8.4, {0.0, 1.3, 0}, "tea box"});
  } else {
    r.truth.push_back({EventKind::path_obstacle, 5.0, {-0.6, 2.6, 0}, "chair", "large"});
    r.truth.push_back({EventKind::path_obstacle, 9.3, {0.6, 1.5, 0}, "shoe box", "small"});
  }
  FloorMonitorOptions fo;
  fo.up = (r.world_T_camera.linear().transpose() * Eigen::Vector3d::UnitZ()).cast<float>();
  if (path_case) fo.max_height_m = 0.40f;
  FloorMonitor mon(fo);
  const Eigen::Isometry3d cT = r.world_T_camera.inverse();
  if (path_case)  // predicted path: from the door on the left to the low table on the right, past the chair's new place
    mon.set_path({(cT * Eigen::Vector3d(-1.5, 1.2, 0)).cast<float>(), (cT * Eigen::Vector3d(-0.6, 2.6, 0)).cast<float>(),
                  (cT * Eigen::Vector3d(0.6, 1.5, 0)).cast<float>(), (cT * Eigen::Vector3d(1.0, 2.2, 0)).cast<float>()});
  int n = 0;
  for (double t = 0; t < duration; t += 1.0 / fps, ++n) {
    const auto f = render_primitives(scene_at(t), K, r.world_T_camera, 0.0015, 0.0015, seed + std::uint64_t(n));
    const Mask person = person_mask(f);
    const double t0 = now_ms();
    if (!mon.has_reference()) {
      mon.set_reference(f.points, person);
    } else {
      for (auto& e : mon.update(t, f.points, person).events) r.predicted.push_back(e);
    }
    r.ms_total += now_ms() - t0;
    ++r.frames;
  }
  return r;
}

// ---------------------------------------------------------------- door --
SeqResult run_door(const Intrinsics& K, double fps, std::uint64_t seed) {
  SeqResult r;
  r.name = "door";
  r.world_T_camera = camera_look_at({-0.6, -2.2, 1.4}, {0.0, 0.0, 0.9});
  ArticulatedObject obj;
  obj.name = "cupboard";
  obj.size_m << 0.8, 0.5, 1.8;
  HingedDoor d;
  d.name = "cupboard door";
  d.hinge_origin << 0.8, 0, 0.05;
  d.hinge_axis = Eigen::Vector3d::UnitZ();
  d.closed_dir = -Eigen::Vector3d::UnitX();
  d.width_m = 0.8;
  d.height_m = 1.7;
  obj.doors = {d};
  Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();
  world_T_body.translation() << -0.4, 0.0, 0.0;
  auto angle_at = [](double t) { return 70.0 * std::clamp((t - 3.0) / 1.5, 0.0, 1.0); };
  auto scene_at = [&](double t) {
    std::vector<Primitive> s;
    auto body_box = [&](Eigen::Vector3d lo, Eigen::Vector3d hi) {
      s.push_back(Primitive::box(world_T_body * (0.5 * (lo + hi)), hi - lo, 1, {180, 170, 150}));
    };
    body_box({0, 0.48, 0}, {0.8, 0.5, 1.8});
    body_box({0, 0, 0}, {0.02, 0.5, 1.8});
    body_box({0.78, 0, 0}, {0.8, 0.5, 1.8});
    body_box({0, 0, 1.78}, {0.8, 0.5, 1.8});
    body_box({0, 0.02, 0.9}, {0.8, 0.48, 0.92});
    Primitive door = Primitive::box({0.4, 0.01, 0.9}, {0.8, 0.02, 1.7}, 2, {150, 110, 70});
    door.world_T_local = world_T_body * Eigen::Translation3d(d.hinge_origin) *
                         Eigen::AngleAxisd(angle_at(t) * M_PI / 180.0, d.hinge_axis) * Eigen::Translation3d(-d.hinge_origin) *
                         door.world_T_local;
    s.push_back(door);
    s.push_back(Primitive::box({0, -1, -0.05}, {6, 6, 0.1}, 3, {90, 90, 90}));
    // the person opens the door from its free edge, then walks in front of it (6-7 s) and away
    const double px = t < 5.0 ? 0.15 : t < 8.0 ? 0.15 - 0.3 * (t - 5.0) : -0.75;
    s.push_back(Primitive::box({px, -0.9, 0.85}, {0.45, 0.3, 1.7}, kHand, kSkin));
    return s;
  };
  const DoorMonitorOptions dmo{0.5, 5.0};
  r.truth.push_back({EventKind::door_opened, 3.0 + 1.5 * 8.0 / 70.0, Eigen::Vector3d::Constant(NAN), "door opened"});
  r.truth.push_back({EventKind::door_left_open, 3.0 + 1.5 * 8.0 / 70.0 + 5.0, Eigen::Vector3d::Constant(NAN), "left open"});
  DoorMonitor dm({d.name}, dmo);
  const Eigen::Isometry3d cloud_T_body0 = r.world_T_camera.inverse() * world_T_body;
  std::optional<Eigen::Isometry3d> cloud_T_body;
  int n = 0;
  for (double t = 0; t < 12.0; t += 1.0 / fps, ++n) {
    const auto f = render_primitives(scene_at(t), K, r.world_T_camera, 0.0015, 0.0015, seed + std::uint64_t(n));
    // the person is removed by its mask before the door model sees the points
    Cloudf pts = f.points;
    const Mask person = person_mask(f);
    for (Eigen::Index i = 0; i < pts.cols(); ++i)
      if (person.pixels()[std::size_t(i)]) pts.col(i).setConstant(NAN);
    const double t0 = now_ms();
    if (!cloud_T_body) {  // registered once from the map pose (2 cm off, as maps are)
      Eigen::Isometry3d map_pose = cloud_T_body0 * Eigen::Translation3d(0.02, -0.015, 0.0);
      cloud_T_body = register_articulated(obj, map_pose, pts).cloud_T_body;
    }
    const auto est = estimate_doors(obj, *cloud_T_body, pts);
    for (auto& e : dm.update(t, est)) r.predicted.push_back(e);
    r.ms_total += now_ms() - t0;
    ++r.frames;
  }
  return r;
}

// ---------------------------------------------------------------- OSD --
struct OsdScore {
  double iou_sum = 0;
  int gt = 0, clusters = 0;
  double ms = 0;
  int scenes = 0;
};

OsdScore run_osd(const std::string& dir) {
  OsdScore s;
  for (const char* name : {"learn0", "learn17", "learn25", "learn33", "learn40"}) {
    pcl::PointCloud<pcl::PointXYZRGBL>::Ptr cloud;
    try {
      cloud = io::read_pcd<pcl::PointXYZRGBL>(dir + "/" + name + ".pcd");
    } catch (const Error& e) {
      std::cerr << "OSD scene skipped: " << e.what() << '\n';
      continue;
    }
    const double t0 = now_ms();
    const auto r = find_objects(io::xyz_view(*cloud), MaskView{}, WorkspaceOptions{});
    s.ms += now_ms() - t0;
    ++s.scenes;
    std::map<std::uint32_t, int> gt;
    for (const auto& p : cloud->points)
      if (p.label >= 20 && std::isfinite(p.z)) ++gt[p.label];
    double sum = 0;
    for (const auto& [label, n] : gt) {
      double best = 0;
      for (const auto& c : r.clusters) {
        int inter = 0;
        for (int i : c.points) inter += (*cloud)[std::size_t(i)].label == label;
        best = std::max(best, double(inter) / double(n + int(c.points.size()) - inter));
      }
      sum += best;
    }
    std::printf("  osd %-8s status %-8s clusters %2zu  GT segments %2zu  mean best IoU %.3f\n", name,
                to_string(r.status()), r.clusters.size(), gt.size(), gt.empty() ? 0.0 : sum / double(gt.size()));
    s.iou_sum += sum;
    s.gt += int(gt.size());
    s.clusters += int(r.clusters.size());
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hamon monitor evaluation: synthetic event sequences (seed 7.1-7.3, 8.7.2) and OSD table-top clusters"};
  std::string data = std::string(HAMON_DATA_DIR) + "/osd-tabletop";
  double fps = 10, tol_s = 2.0, tol_m = 0.25;
  std::uint64_t seed = 1;
  bool verbose = false;
  app.add_option("--data", data, "folder of the OSD table-top PCD files")->capture_default_str();
  app.add_option("--fps", fps, "frame rate of the synthetic sequences")->capture_default_str();
  app.add_option("--tolerance-s", tol_s, "max time error of a matched event (s)")->capture_default_str();
  app.add_option("--tolerance-m", tol_m, "max position error of a matched event (m)")->capture_default_str();
  app.add_option("--seed", seed, "noise seed")->capture_default_str();
  app.add_flag("-v,--verbose", verbose, "list every event");
  app.add_option("--mask-shrink", g_shrink_px, "erode the person mask by this many pixels (a detector's leaky mask)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const auto K = Intrinsics::kinect_qvga();

  std::vector<SeqResult> seqs;
  seqs.push_back(run_table(K, fps, seed));
  seqs.push_back(run_floor(K, fps, seed + 1000, false));
  seqs.push_back(run_floor(K, fps, seed + 2000, true));
  seqs.push_back(run_door(K, fps, seed + 3000));
  Score total;
  double ms = 0;
  int frames = 0;
  std::printf("%-8s %6s %4s %4s %4s %10s %10s\n", "sequence", "frames", "tp", "fp", "fn", "dt_mean_s", "ms/frame");
  for (const auto& s : seqs) {
    const Score sc = score(s, tol_s, tol_m, verbose);
    std::printf("%-8s %6d %4d %4d %4d %10.2f %10.2f\n", s.name.c_str(), s.frames, sc.tp, sc.fp, sc.fn,
                sc.tp ? sc.dt_sum / sc.tp : 0.0, s.ms_total / std::max(1, s.frames));
    total.tp += sc.tp, total.fp += sc.fp, total.fn += sc.fn, total.dt_sum += sc.dt_sum;
    ms += s.ms_total;
    frames += s.frames;
  }
  const OsdScore osd = run_osd(data);
  const double precision = total.tp + total.fp ? 100.0 * total.tp / (total.tp + total.fp) : 0.0;
  const double recall = total.tp + total.fn ? 100.0 * total.tp / (total.tp + total.fn) : 0.0;
  const double cluster = osd.gt ? 100.0 * osd.iou_sum / osd.gt : 0.0;
  std::printf("OSD: %d scenes, %d clusters for %d GT segments, %.1f ms per VGA scene\n", osd.scenes, osd.clusters, osd.gt,
              osd.scenes ? osd.ms / osd.scenes : 0.0);
  std::printf("RESULT event_precision_pct=%.1f event_recall_pct=%.1f timing_err_s=%.2f cluster_score_pct=%.1f ms_per_frame=%.2f osd_ms_per_scene=%.1f\n",
              precision, recall, total.tp ? total.dt_sum / total.tp : 0.0, cluster, ms / std::max(1, frames),
              osd.scenes ? osd.ms / osd.scenes : 0.0);
  return 0;
}
