// eval-monitor: the home-environment monitoring of seed 7 on rendered RGB-D
// sequences with known events (render::SyntheticSequence with a Human10
// person: pick-up / put-back on a table with a cup, a pillbox and a plate, a
// cup falling to the floor, a chair moved into a path, a cupboard door opened
// and left open), and the table-top cluster scores on the real OSD scenes.
// --primitives adds the earlier ray-cast sequences (monitor/primitive_scene.hpp).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <hamon/body.hpp>
#include <hamon/io/pcl_cloud.hpp>
#include <hamon/monitor.hpp>
#include <hamon/render.hpp>
#include <iostream>
#include <map>
#include <memory>
#if defined(HAMON_HAVE_OPENCV)
#include <hamon/io/image_file.hpp>
#include <hamon/io/pictures.hpp>
#include <opencv2/imgproc.hpp>
#endif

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
Mask shrink(Mask m) {
  if (g_shrink_px <= 0) return m;
  Mask inv(m.width(), m.height());
  for (std::size_t i = 0; i < m.size(); ++i) inv.pixels()[i] = m.pixels()[i] ? 0 : 255;
  const Mask grown = hamon::monitor::detail::dilate(inv, g_shrink_px);
  for (std::size_t i = 0; i < m.size(); ++i) m.pixels()[i] = grown.pixels()[i] ? 0 : 255;
  return m;
}
Mask person_mask(const PrimitiveFrame& f) { return shrink(f.mask_of(kHand)); }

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

SeqResult prim_table(const Intrinsics& K, double fps, std::uint64_t seed) {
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
SeqResult prim_floor(const Intrinsics& K, double fps, std::uint64_t seed, bool path_case) {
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
SeqResult prim_door(const Intrinsics& K, double fps, std::uint64_t seed) {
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

// ============================================================ rendered --
// The same four situations rendered with hamon::render::SyntheticSequence: a
// Human10 person (posed, skinned mesh) does the picking, walking and door
// opening; depth goes through the Kinect model (disparity noise and
// quantisation, projector shadow, edge dropout); the person is removed by
// the mask of its rendered part labels, eroded by --mask-shrink pixels as a
// detector's mask might be.

struct Person {
  std::shared_ptr<const body::BodyRig<body::Human10>> rig;
  body::MotionBody mb;
};

const Person& person() {
  static const body::Human10 human;
  static const Person p = [] {
    Person q;
    q.rig = std::make_shared<const body::BodyRig<body::Human10>>(human, body::RigOptions{0.1f});
    q.mb = body::MotionBody::of(*q.rig, 1.0);
    return q;
  }();
  return p;
}

render::PersonSpec person_spec(const body::Motion& m) {
  render::PersonSpec p;
  auto rig = person().rig;
  p.motion = [rig, m](double t) { return body::pose_body(*rig, m(t)); };
  render::Outfit o;
  o.top = {60, 90, 170}, o.sleeve = {60, 90, 170}, o.bottom = {50, 50, 60};
  p.outfit = o;
  return p;
}

Eigen::Vector3d right_hand(const body::Motion& m, double t) {
  return person().mb.joints(m(t))[index(Joint::right_hand)];
}

Eigen::Isometry3d iso(const Transformd& T) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() = T.rotation.toRotationMatrix();
  m.translation() = T.translation;
  return m;
}

/// The person as a detector would see it: every pixel of a rendered body part, eroded by g_shrink_px.
Mask person_mask(const render::SyntheticFrame& f) {
  Mask m(f.labels.width(), f.labels.height(), 0);
  for (std::size_t i = 0; i < m.size(); ++i) m.pixels()[i] = render::is_part_label(f.labels.pixels()[i]) ? 255 : 0;
  return shrink(m);
}

render::SequenceOptions sequence_options(const render::Scene& scene, const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                         double fps, double duration, std::uint64_t seed) {
  render::SequenceOptions so;
  so.scene = scene;
  so.camera.position_xy = eye.head<2>();
  so.camera.height_m = eye.z();
  so.camera.look_at_point = target;
  so.fps = fps;
  so.frames = int(std::floor(duration * fps)) + 1;
  so.seed = seed;
  return so;
}

/// Renders every frame of `seq` and hands it to `step(frame, t)`; reports progress.
template <class Step>
void play(const std::string& name, const render::SyntheticSequence& seq, SeqResult& r, Step&& step) {
  double render_ms = 0;
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const double t0 = now_ms();
    const auto f = seq.frame(i);
    render_ms += now_ms() - t0;
    step(f, f.timestamp_s);
    ++r.frames;
    if ((i + 1) % 100 == 0 || i + 1 == seq.size()) {
      std::printf("  %-7s frame %4zu/%zu  t=%5.1f s  %zu events  (render %.0f ms, monitor %.1f ms per frame)\n", name.c_str(), i + 1,
                  seq.size(), f.timestamp_s, r.predicted.size(), render_ms / double(i + 1), r.ms_total / double(i + 1));
      std::fflush(stdout);
    }
  }
}

#if defined(HAMON_HAVE_OPENCV)
Eigen::Vector2i project(const Intrinsics& K, const Eigen::Vector3f& p) {
  return {int(std::lround(K.fx * p.x() / p.z() + K.cx)), int(std::lround(K.fy * p.y() / p.z() + K.cy))};
}
void draw_polyline(ColorImage& img, const Intrinsics& K, const std::vector<Eigen::Vector3f>& pts, Rgb8 c, bool closed) {
  cv::Mat m = io::mat_of(img.view());
  std::vector<cv::Point> poly;
  for (const auto& p : pts)
    if (p.z() > 0.1f) {
      const auto q = project(K, p);
      poly.emplace_back(q.x(), q.y());
    }
  if (poly.size() >= 2) cv::polylines(m, poly, closed, cv::Scalar(c.r, c.g, c.b), 1, cv::LINE_AA);
}
void overlay_points(ColorImage& img, const std::vector<int>& idx, Rgb8 c, float alpha) {
  Mask m(img.width(), img.height(), 0);
  for (int i : idx) m.pixels()[std::size_t(i)] = 255;
  io::overlay_mask(img.view(), m, c, alpha);
}
const Rgb8 kPalette[] = {{255, 60, 60}, {60, 220, 60}, {255, 200, 0}, {220, 60, 220}, {0, 220, 220}, {255, 130, 0}};
void save(const std::string& dir, const std::string& name, const ColorImage& img) {
  if (dir.empty()) return;
  std::filesystem::create_directories(dir);
  io::write_image(dir + "/" + name, img);
  std::printf("  wrote %s/%s\n", dir.c_str(), name.c_str());
}
#endif

// ---------------------------------------------------------- rendered table --
// The person stands at the far side of a table (1.2 x 0.8 m, 75 cm) and, with
// reach_forward, picks up the cup, puts it back elsewhere, picks up the
// pillbox, puts it where the cup was, and picks up the plate. A carried
// object moves with the right hand; an object's resting place is where the
// hand is at the grab, so the arm really covers it while it is taken.
SeqResult rendered_table(double fps, std::uint64_t seed, double duration_scale, const std::string& pictures) {
  namespace mo = body::motions;
  SeqResult r;
  r.name = "table";
  const auto& mb = person().mb;
  constexpr float kTop = 0.75f;
  body::MotionSequence q;
  std::vector<std::pair<std::string, double>> acts;  // "pick:cup" at the lift, "put:cup" at the set-down
  double t = 0;
  auto add = [&](const body::Motion& m) {
    q.then(m, t == 0 ? 0.0 : 0.3);
    const double s = t;
    t += m.duration;
    return s;
  };
  // reach_forward holds the hand still from 1 s after its start to 1 s before
  // its end: an object is lifted when the hold ends and set down when it starts.
  auto reach = [&](const std::string& what, double height) {
    const double d = 3.0 * duration_scale;
    const double s = add(mo::reach_forward(mb, d, height));
    acts.emplace_back(what, what.rfind("pick", 0) == 0 ? s + d - 1.0 : s + 1.0);
  };
  add(mo::stand(mb, 2.0));
  reach("pick:cup", 0.86);
  add(mo::stand(mb, 1.5 * duration_scale));
  add(mo::turn_around(mb, 1.0, -0.28));
  reach("put:cup", 0.86);
  add(mo::turn_around(mb, 1.0, -0.28));
  reach("pick:pillbox", 0.83);
  add(mo::stand(mb, 1.5 * duration_scale));
  add(mo::turn_around(mb, 1.5, 0.56));
  reach("put:pillbox", 0.83);
  add(mo::turn_around(mb, 1.2, 0.56));
  reach("pick:plate", 0.80);
  add(mo::stand(mb, 3.0));
  const double duration = t;
  // behind the table, facing the camera (heading pi: towards -y)
  const body::Motion walk_on = q.motion();
  const body::Motion m = body::placed(walk_on, 0.05, 0.66, M_PI);

  struct Prop {
    std::string name;
    render::SceneObject mesh;
    std::vector<std::tuple<double, bool, Eigen::Vector3d>> moves;  // (time, picked, rest after put)
    Eigen::Vector3d rest0, offset;  // offset: object - hand while carried
  };
  std::map<std::string, Prop> props;
  props["cup"] = {"cup", render::make_cup({230, 230, 235}), {}, {}, {}};
  props["pillbox"] = {"pillbox", render::make_pillbox(), {}, {}, {}};
  props["plate"] = {"plate", render::make_cylinder(0.10f, 0.03f, {240, 240, 220}, render::label_of(render::SceneClass::other), 24), {}, {}, {}};
  std::map<std::string, Eigen::Vector3d> at;  // where each object rests, over the script
  for (const auto& [what, tg] : acts) {
    const std::string obj = what.substr(what.find(':') + 1);
    const bool pick = what.rfind("pick", 0) == 0;
    Eigen::Vector3d h = right_hand(m, tg);
    h.z() = kTop;
    if (pick && !at.count(obj)) props[obj].rest0 = h;  // first pick: the object starts there
    if (pick) {
      const Eigen::Vector3d rest = at.count(obj) ? at[obj] : h;
      props[obj].offset = rest - right_hand(m, tg);
      r.truth.push_back({EventKind::picked_up, tg, rest, obj});
      at.erase(obj);
    } else {
      at[obj] = h;
      r.truth.push_back({EventKind::put_back, tg, h, obj});
    }
    props[obj].moves.emplace_back(tg, pick, h);
  }
  // objects must not touch: the clusters would merge
  std::printf("  table script: %.1f s;", duration);
  for (const auto& [name, p] : props) std::printf(" %s at (%.2f, %.2f)", name.c_str(), p.rest0.x(), p.rest0.y());
  for (const auto& g : r.truth)
    if (g.kind == EventKind::put_back) std::printf(", %s put back at (%.2f, %.2f)", g.what.c_str(), g.world_m.x(), g.world_m.y());
  std::printf("\n");

  auto place_at = [&](double tt) {
    render::Scene s;
    for (const auto& [name, p] : props) {
      Eigen::Vector3d pos = p.rest0;
      Eigen::Vector3d off = Eigen::Vector3d::Zero();
      bool carried = false;
      for (const auto& [tm, pick, rest] : p.moves) {
        if (tt < tm) break;
        if (pick) {
          carried = true;
          off = pos - right_hand(m, tm);
        } else {
          carried = false;
          pos = rest;
        }
      }
      if (carried) pos = right_hand(m, tt) + off;
      s.add(p.mesh.place(float(pos.x()), float(pos.y()), 0.0f, float(pos.z())));
    }
    return s;
  };
  render::Scene scene = render::make_room(6.0f, 6.0f, 2.6f, 0.0f, 0.5f);
  scene.add(render::make_table(1.2f, 0.8f, kTop).place(0.0f, 0.0f));
  auto so = sequence_options(scene, {0.0, -1.45, 1.40}, {0.0, 0.05, kTop}, fps, duration, seed);
  so.moving_objects = place_at;
  const render::SyntheticSequence seq(person_spec(m), so);

  LargeObject table{"table", "Kitchen table", "kitchen", Eigen::Isometry3d::Identity(), {1.2, 0.8, kTop}, {}, {}};
  table.world_T_object.translation() << -0.6, -0.4, 0;
  table.surface = SupportingSurface{{0.6, 0.4, kTop}, {1.2, 0.8}};
  // QVGA at 1.6 m: the Kinect's depth steps are ~7 mm and its noise ~5 mm,
  // so the plane band and the height threshold are wider than at VGA (OSD).
  WorkspaceOptions wopt;
  wopt.plane_threshold_m = 0.015f;
  wopt.min_height_m = 0.02f;
  wopt.cluster_tolerance_m = 0.02f;
  wopt.min_cluster_points = 15;
  KeyFrameTracker tracker;
  Workspace ws;
  std::optional<SurfaceInCloud> surface;
  const double picture_t = acts[2].second - 0.8;  // the hand on the pillbox: arm over the table
  play("table", seq, r, [&](const render::SyntheticFrame& f, double tt) {
    if (!surface) {
      r.world_T_camera = iso(f.world_T_camera);
      surface = surface_in_cloud(table, r.world_T_camera.inverse());
    }
    const Cloudf pts = organised_cloud(f.depth_mm.view(), f.intrinsics);
    const Mask pm = person_mask(f);
    const double t0 = now_ms();
    // The workspace is found when monitoring starts (seed 7.2), then reused.
    if (ws.status != WorkspaceStatus::ok) ws = find_workspace(pts, pm, wopt, surface);
    const auto clusters = find_clusters(pts, pm, ws, wopt);
    std::vector<ClusterShape> shapes;
    for (const auto& c : clusters) shapes.push_back(c.shape);
    for (auto& e : tracker.update(tt, shapes)) r.predicted.push_back(e);
    r.ms_total += now_ms() - t0;
#if defined(HAMON_HAVE_OPENCV)
    if (!pictures.empty() && std::abs(tt - picture_t) < 0.5 / fps) {
      ColorImage img = f.color;
      io::overlay_mask(img.view(), pm, {255, 255, 255}, 0.35f);
      overlay_points(img, ws.plane_points, {40, 90, 255}, 0.3f);
      for (std::size_t c = 0; c < clusters.size(); ++c) {
        overlay_points(img, clusters[c].points, kPalette[c % 6], 0.6f);
        const auto& s = clusters[c].shape;
        const auto uv = project(f.intrinsics, s.centroid_m);
        char text[64];
        std::snprintf(text, sizeof text, "%.0fx%.0fx%.0fcm", 100 * s.extent_m.x(), 100 * s.extent_m.y(), 100 * s.extent_m.z());
        io::draw_label(img.view(), text, uv.x() - 25, uv.y() - 12, kPalette[c % 6], 0.3);
      }
      draw_polyline(img, f.intrinsics, ws.hull_points(), {255, 255, 0}, true);
      io::draw_label(img.view(), "hull (yellow), plane (blue), clusters, person mask (white)", 3, 10, {255, 255, 255}, 0.3);
      save(pictures, "rendered_table.png", img);
    }
#else
    (void)pictures;
#endif
  });
  return r;
}

// ---------------------------------------------------------- rendered floor --
// fallen: the person walks across the room while a cup falls from a low table
// to the floor, then a tea box. path: a chair slides 0.9 m onto the robot's
// predicted path while the person walks past, then a shoe box drops on it.
SeqResult rendered_floor(double fps, std::uint64_t seed, bool path_case, const std::string& pictures) {
  namespace mo = body::motions;
  SeqResult r;
  r.name = path_case ? "path" : "fallen";
  const auto& mb = person().mb;
  const double duration = 14.0;
  // walking across the view (+y) in front of the objects, and back
  body::MotionSequence q;
  q.then(mo::stand(mb, 1.0), 0).then(mo::walk(mb, 4.5, 0.8)).then(mo::turn_around(mb, 1.5)).then(mo::walk(mb, 4.0, 0.8)).then(mo::stand(mb, 4.0));
  const body::Motion m = path_case ? body::placed(q.motion(), 3.75, -1.9, 0.0) : body::placed(q.motion(), 1.9, -1.8, 0.0);
  render::Scene scene = render::make_room(7.0f, 6.0f, 2.6f, 2.5f, 0.0f);
  scene.add(render::make_table(0.6f, 0.5f, 0.55f).place(2.9f, 0.75f));
  scene.add(render::make_cupboard(0.5f, 1.0f, 1.9f).place(5.6f, -0.5f));
  const auto cup = render::make_cup({200, 40, 40});
  const auto teabox = render::make_box({0.12f, 0.08f, 0.07f}, {200, 160, 40});
  const auto chair = render::make_chair();
  const auto shoebox = render::make_box({0.30f, 0.18f, 0.12f}, {30, 30, 30});
  auto fall = [](double tt, double t0, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
    const double a = std::clamp((tt - t0) / 0.35, 0.0, 1.0);  // 0.35 s: a fall of 55 cm
    Eigen::Vector3d p = from + (to - from) * a;
    p.z() = from.z() + (to.z() - from.z()) * a * a;
    return p;
  };
  const Eigen::Vector3d cup_from(2.75, 0.55, 0.55), cup_to(2.45, 0.2, 0.0), tea_from(2.7, 0.9, 0.55), tea_to(2.2, 0.8, 0.0);
  auto moving = [=](double tt) {
    render::Scene s;
    if (!path_case) {
      const auto c = fall(tt, 3.0, cup_from, cup_to);
      s.add(cup.place(float(c.x()), float(c.y()), 0.0f, float(c.z())));
      const auto b = fall(tt, 8.0, tea_from, tea_to);
      s.add(teabox.place(float(b.x()), float(b.y()), 0.4f, float(b.z())));
    } else {
      const double a = std::clamp((tt - 3.0) / 2.0, 0.0, 1.0);
      s.add(chair.place(2.4f, float(-1.6 + 0.9 * a), 0.0f));
      if (tt >= 9.0) {
        const double b = std::min(1.0, (tt - 9.0) / 0.3);
        s.add(shoebox.place(2.6f, 0.0f, 0.3f, float(0.5 * (1 - b) * (1 - b))));
      }
    }
    return s;
  };
  if (!path_case) {
    r.truth.push_back({EventKind::fallen_object, 3.35, cup_to + Eigen::Vector3d(0, 0, 0.05), "cup"});
    r.truth.push_back({EventKind::fallen_object, 8.35, tea_to + Eigen::Vector3d(0, 0, 0.035), "tea box"});
  } else {
    r.truth.push_back({EventKind::path_obstacle, 5.0, {2.4, -0.7, 0.2}, "chair", "large"});
    r.truth.push_back({EventKind::path_obstacle, 9.3, {2.6, 0.0, 0.06}, "shoe box", "small"});
  }
  auto so = sequence_options(scene, {0.0, 0.0, 1.3}, {2.4, 0.0, 0.0}, fps, duration, seed);
  so.moving_objects = moving;
  const render::SyntheticSequence seq(person_spec(m), so);
  FloorMonitorOptions fo;
  if (path_case) fo.max_height_m = 0.40f;
  std::optional<FloorMonitor> mon;
  std::vector<Eigen::Vector3f> path_cam;
  const std::vector<Eigen::Vector3d> path_world = {{0.8, -0.9, 0}, {2.4, -0.6, 0}, {2.8, 0.2, 0}, {3.6, 0.4, 0}};
  FloorFrame last;
  play(r.name, seq, r, [&](const render::SyntheticFrame& f, double tt) {
    if (!mon) {
      r.world_T_camera = iso(f.world_T_camera);
      fo.up = (r.world_T_camera.linear().transpose() * Eigen::Vector3d::UnitZ()).cast<float>();
      mon.emplace(fo);
      const Eigen::Isometry3d cT = r.world_T_camera.inverse();
      for (const auto& p : path_world) path_cam.push_back((cT * p).cast<float>());
      if (path_case) mon->set_path(path_cam);
    }
    const Cloudf pts = organised_cloud(f.depth_mm.view(), f.intrinsics);
    const Mask pm = person_mask(f);
    const double t0 = now_ms();
    if (!mon->has_reference()) {
      mon->set_reference(pts, pm);
    } else {
      last = mon->update(tt, pts, pm);
      for (auto& e : last.events) r.predicted.push_back(e);
      if (std::getenv("HAMON_EVAL_DEBUG"))
        for (const auto& c : last.changes) {
          const Eigen::Vector3d w = r.world_T_camera * c.shape.centroid_m.cast<double>();
          std::printf("    t=%.1f change at (%.2f %.2f %.2f) extent %.2f %.2f %.2f points %d%s\n", tt, w.x(), w.y(), w.z(), c.shape.extent_m.x(),
                      c.shape.extent_m.y(), c.shape.extent_m.z(), c.shape.points, c.on_path ? " on path" : "");
        }
    }
    r.ms_total += now_ms() - t0;
#if defined(HAMON_HAVE_OPENCV)
    if (!pictures.empty() && std::abs(tt - 10.5) < 0.5 / fps) {
      ColorImage img = f.color;
      io::overlay_mask(img.view(), pm, {255, 255, 255}, 0.35f);
      for (std::size_t c = 0; c < last.changes.size(); ++c) {
        overlay_points(img, last.changes[c].points, kPalette[c % 6], 0.6f);
        const auto& s = last.changes[c].shape;
        const auto uv = project(f.intrinsics, s.centroid_m);
        char text[64];
        std::snprintf(text, sizeof text, "%.0fcm", 100 * s.extent_m.x());
        io::draw_label(img.view(), text, uv.x() - 20, uv.y() - 14, kPalette[c % 6], 0.3);
      }
      if (path_case) draw_polyline(img, f.intrinsics, path_cam, {0, 255, 255}, false);
      io::draw_label(img.view(), path_case ? "path (cyan), changed clusters of this frame, 0-40 cm band" : "changed clusters of this frame, 0-30 cm band",
                     3, 10, {255, 255, 255}, 0.3);
      std::string said = "events:";
      for (const auto& e : r.predicted) said += std::string(" ") + to_string(e.kind) + (path_case ? " " + e.label : "");
      io::draw_label(img.view(), said, 3, 22, {255, 255, 0}, 0.3);
      save(pictures, path_case ? "rendered_path.png" : "rendered_fallen.png", img);
    }
#else
    (void)pictures;
#endif
  });
  return r;
}

// ---------------------------------------------------------- rendered door --
// A cupboard (0.5 x 0.45 x 1.8 m, a shelf) with one door hinged on its right
// edge, rendered as a body and a moving door. The person walks up, reaches
// for the handle while the door swings open to 75 deg, turns and walks away;
// the door stays open.
SeqResult rendered_door(double fps, std::uint64_t seed, const std::string& pictures) {
  namespace mo = body::motions;
  SeqResult r;
  r.name = "door";
  const auto& mb = person().mb;
  body::MotionSequence q;
  double t = 0;
  auto add = [&](const body::Motion& mm) {
    q.then(mm, t == 0 ? 0.0 : 0.3);
    const double s = t;
    t += mm.duration;
    return s;
  };
  add(mo::walk(mb, 2.0, 0.6));
  const double reach_start = add(mo::reach_forward(mb, 3.0, 1.0));
  add(mo::turn_around(mb, 1.5));
  add(mo::walk(mb, 2.5, 0.7));
  add(mo::stand(mb, 7.0));
  const double duration = t;
  // the walk of 2 s at 0.6 m/s ends 0.65 m in front of the door's free edge
  const body::Motion m = body::placed(q.motion(), -0.33, -0.65 - 1.2, 0.0);
  const double open0 = reach_start + 1.1, open1 = open0 + 1.4;
  auto angle_at = [=](double tt) { return 75.0 * std::clamp((tt - open0) / (open1 - open0), 0.0, 1.0); };

  ArticulatedObject obj;
  obj.name = "cupboard";
  obj.size_m << 0.5, 0.45, 1.8;
  HingedDoor d;
  d.name = "cupboard door";
  d.hinge_origin << 0.5, 0, 0.05;
  d.hinge_axis = Eigen::Vector3d::UnitZ();
  d.closed_dir = -Eigen::Vector3d::UnitX();
  d.width_m = 0.5;
  d.height_m = 1.7;
  obj.doors = {d};
  const Eigen::Vector3d body_origin(-0.25, 0.0, 0.0);  // world position of the body's corner (x, y, z all minimal)
  const Rgb8 wood{180, 170, 150};
  const auto label = render::label_of(render::SceneClass::cupboard);
  render::SceneObject body_mesh;
  body_mesh.label = label;
  body_mesh.color = wood;
  auto slab = [&](Eigen::Vector3f lo, Eigen::Vector3f hi) { render::detail::add_box(body_mesh.mesh, lo, hi); };
  slab({0, 0.43f, 0}, {0.5f, 0.45f, 1.8f});     // back
  slab({0, 0, 0}, {0.02f, 0.45f, 1.8f});        // sides
  slab({0.48f, 0, 0}, {0.5f, 0.45f, 1.8f});
  slab({0, 0, 1.78f}, {0.5f, 0.45f, 1.8f});     // top
  slab({0, 0, 0}, {0.5f, 0.45f, 0.05f});        // plinth
  slab({0, 0.02f, 0.9f}, {0.5f, 0.43f, 0.92f}); // shelf
  body_mesh.world_T_object = Transformf(Eigen::Quaternionf::Identity(), body_origin.cast<float>());
  render::SceneObject door_mesh;
  door_mesh.label = label;
  door_mesh.color = {150, 110, 70};
  render::detail::add_box(door_mesh.mesh, {-0.5f, 0, 0}, {0, 0.02f, 1.7f});  // hinge frame: x to the hinge, slab into the body
  render::Scene scene = render::make_room(6.0f, 6.0f, 2.6f, 0.0f, -1.5f);
  scene.add(body_mesh);
  auto moving = [=](double tt) {
    render::Scene s;
    render::SceneObject dm = door_mesh;
    const Eigen::Vector3f hinge = (body_origin + d.hinge_origin).cast<float>();
    dm.world_T_object = Transformf(Eigen::Quaternionf(Eigen::AngleAxisf(float(angle_at(tt) * M_PI / 180.0), Eigen::Vector3f::UnitZ())), hinge);
    s.add(dm);
    return s;
  };
  const double t_open = open0 + (open1 - open0) * 8.0 / 75.0;  // the monitor's open threshold is 8 deg
  const DoorMonitorOptions dmo{0.5, 5.0};
  r.truth.push_back({EventKind::door_opened, t_open, Eigen::Vector3d::Constant(NAN), "door opened"});
  r.truth.push_back({EventKind::door_left_open, t_open + dmo.left_open_s, Eigen::Vector3d::Constant(NAN), "left open"});
  auto so = sequence_options(scene, {0.55, -2.5, 1.35}, {0.0, 0.0, 0.9}, fps, duration, seed);
  so.moving_objects = moving;
  const render::SyntheticSequence seq(person_spec(m), so);
  DoorMonitor dm({d.name}, dmo);
  std::optional<Eigen::Isometry3d> cloud_T_body;
  Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();
  world_T_body.translation() = body_origin;
  double max_err = 0;
  int err_n = 0;
  double err_sum = 0;
  play("door", seq, r, [&](const render::SyntheticFrame& f, double tt) {
    if (!cloud_T_body) r.world_T_camera = iso(f.world_T_camera);
    Cloudf pts = organised_cloud(f.depth_mm.view(), f.intrinsics);
    const Mask pm = person_mask(f);
    const Mask grown = hamon::monitor::detail::dilate(pm, 3);  // as the workspace does: a mask's edge is unreliable
    for (Eigen::Index i = 0; i < pts.cols(); ++i)
      if (grown.pixels()[std::size_t(i)]) pts.col(i).setConstant(NAN);
    const double t0 = now_ms();
    if (!cloud_T_body) {  // registered once from the map pose (2.5 cm off, as maps are)
      const Eigen::Isometry3d map_pose = r.world_T_camera.inverse() * world_T_body * Eigen::Translation3d(0.02, -0.015, 0.0);
      cloud_T_body = register_articulated(obj, map_pose, pts).cloud_T_body;
    }
    const auto est = estimate_doors(obj, *cloud_T_body, pts);
    for (auto& e : dm.update(tt, est)) r.predicted.push_back(e);
    r.ms_total += now_ms() - t0;
    if (est[0].state != DoorState::occluded) {
      const double err = std::abs(est[0].angle_deg - angle_at(tt));
      max_err = std::max(max_err, err), err_sum += err, ++err_n;
    }
#if defined(HAMON_HAVE_OPENCV)
    if (!pictures.empty() && std::abs(tt - (open1 + 3.0)) < 0.5 / fps) {
      ColorImage img = f.color;
      io::overlay_mask(img.view(), pm, {255, 255, 255}, 0.35f);
      // the estimated door rectangle and the registered body outline
      const double a = est[0].angle_deg * M_PI / 180.0;
      const Eigen::Vector3d o = d.hinge_origin, u = d.across(a), z = d.hinge_axis;
      std::vector<Eigen::Vector3f> rect;
      for (const Eigen::Vector3d& p : {o, Eigen::Vector3d(o + d.width_m * u), Eigen::Vector3d(o + d.width_m * u + d.height_m * z), Eigen::Vector3d(o + d.height_m * z)})
        rect.push_back((*cloud_T_body * p).cast<float>());
      draw_polyline(img, f.intrinsics, rect, {0, 255, 0}, true);
      std::vector<Eigen::Vector3f> front;
      for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d(0.5, 0, 1.8), Eigen::Vector3d(0, 0, 1.8)})
        front.push_back((*cloud_T_body * p).cast<float>());
      draw_polyline(img, f.intrinsics, front, {255, 255, 0}, true);
      char text[96];
      std::snprintf(text, sizeof text, "door %s %.0f deg (true %.0f), body (yellow)", to_string(est[0].state), est[0].angle_deg, angle_at(tt));
      io::draw_label(img.view(), text, 3, 10, {255, 255, 255}, 0.3);
      save(pictures, "rendered_door.png", img);
    }
#else
    (void)pictures;
#endif
  });
  std::printf("  door angle error over %d non-occluded frames: mean %.1f deg, max %.1f deg\n", err_n, err_n ? err_sum / err_n : 0.0, max_err);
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



void print_table(const char* title, const std::vector<SeqResult>& seqs, double tol_s, double tol_m, bool verbose, Score& total,
                 double& ms, int& frames) {
  std::printf("%s\n%-8s %6s %4s %4s %4s %4s %10s %10s\n", title, "sequence", "frames", "gt", "tp", "fp", "fn", "dt_mean_s", "ms/frame");
  for (const auto& s : seqs) {
    const Score sc = score(s, tol_s, tol_m, verbose);
    std::printf("%-8s %6d %4zu %4d %4d %4d %10.2f %10.2f\n", s.name.c_str(), s.frames, s.truth.size(), sc.tp, sc.fp, sc.fn,
                sc.tp ? sc.dt_sum / sc.tp : 0.0, s.ms_total / std::max(1, s.frames));
    total.tp += sc.tp, total.fp += sc.fp, total.fn += sc.fn, total.dt_sum += sc.dt_sum;
    ms += s.ms_total;
    frames += s.frames;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hamon monitor evaluation: rendered event sequences (seed 7.1-7.3, 8.7.2) and OSD table-top clusters"};
  std::string data = std::string(HAMON_DATA_DIR) + "/osd-tabletop", pictures;
  double fps = 10, tol_s = 2.0, tol_m = 0.25, slow = 1.0;
  std::uint64_t seed = 1;
  bool verbose = false, primitives = false;
  app.add_option("--data", data, "folder of the OSD table-top PCD files")->capture_default_str();
  app.add_option("--fps", fps, "frame rate of the synthetic sequences (fewer frames: faster)")->capture_default_str()->check(CLI::Range(2.0, 30.0));
  app.add_option("--slow", slow, "table sequence: reach durations times this factor")->capture_default_str()->check(CLI::Range(0.7, 3.0));
  app.add_option("--tolerance-s", tol_s, "max time error of a matched event (s)")->capture_default_str();
  app.add_option("--tolerance-m", tol_m, "max position error of a matched event (m)")->capture_default_str();
  app.add_option("--seed", seed, "sensor noise seed")->capture_default_str();
  app.add_option("--pictures", pictures, "write rendered frames with the monitor's output (PNG) into this folder");
  app.add_flag("--primitives", primitives, "also run the earlier ray-cast primitive sequences (box person, exact mask)");
  app.add_flag("-v,--verbose", verbose, "list every event");
  app.add_option("--mask-shrink", g_shrink_px, "erode the person mask by this many pixels (a detector's leaky mask)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
#if !defined(HAMON_HAVE_OPENCV)
  if (!pictures.empty()) {
    std::fprintf(stderr, "eval-monitor: --pictures needs a build with OpenCV\n");
    return 1;
  }
#endif
  try {
    std::printf("rendered sequences at %.0f fps, QVGA, Kinect sensor model, person mask from the rendered labels eroded by %d px\n", fps,
                g_shrink_px);
    std::vector<SeqResult> seqs;
    seqs.push_back(rendered_table(fps, seed, slow, pictures));
    seqs.push_back(rendered_floor(fps, seed + 1000, false, pictures));
    seqs.push_back(rendered_floor(fps, seed + 2000, true, pictures));
    seqs.push_back(rendered_door(fps, seed + 3000, pictures));
    Score total;
    double ms = 0;
    int frames = 0;
    print_table("rendered sequences (headline)", seqs, tol_s, tol_m, verbose, total, ms, frames);
    if (primitives) {
      const auto K = Intrinsics::kinect_qvga();
      std::vector<SeqResult> prim;
      prim.push_back(prim_table(K, fps, seed));
      prim.push_back(prim_floor(K, fps, seed + 1000, false));
      prim.push_back(prim_floor(K, fps, seed + 2000, true));
      prim.push_back(prim_door(K, fps, seed + 3000));
      Score pt;
      double pms = 0;
      int pf = 0;
      print_table("primitive sequences (not in the RESULT line)", prim, tol_s, tol_m, verbose, pt, pms, pf);
      std::printf("primitives: precision %.1f %% recall %.1f %%\n", pt.tp + pt.fp ? 100.0 * pt.tp / (pt.tp + pt.fp) : 0.0,
                  pt.tp + pt.fn ? 100.0 * pt.tp / (pt.tp + pt.fn) : 0.0);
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
  } catch (const Error& e) {
    std::fprintf(stderr, "eval-monitor: %s\n", e.what());
    return 1;
  }
  return 0;
}
