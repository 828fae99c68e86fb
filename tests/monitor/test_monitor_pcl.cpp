// The one PCL translation unit of the monitor tests (PCL compiles slowly).
#include <doctest/doctest.h>

#include <hamon/io/pcl_cloud.hpp>
#include <hamon/monitor/floor_monitor.hpp>
#include <hamon/core/cloud.hpp>
#include <hamon/monitor/primitive_scene.hpp>
#include <hamon/monitor/table_top_watcher.hpp>
#include <hamon/monitor/workspace.hpp>
#include <map>
#include <set>

#include "test_support.hpp"

using namespace hamon;
using namespace hamon::monitor;

namespace {
// Table (top at 0.75 m) with a cup, a pillbox and a plate; label 9 = hand.
std::vector<Primitive> table_scene(bool hand) {
  std::vector<Primitive> s;
  s.push_back(Primitive::box({0, 0, -0.05}, {6, 6, 0.1}, 1, {90, 90, 90}));             // floor
  s.push_back(Primitive::box({0, 0, 0.725}, {1.2, 0.8, 0.05}, 2, {160, 120, 80}));      // table top
  s.push_back(Primitive::box({0, 0, 0.35}, {0.1, 0.1, 0.7}, 2, {160, 120, 80}));        // leg
  s.push_back(Primitive::cylinder({-0.2, 0.0, 0.75}, 0.04, 0.10, 20, {220, 30, 30}));  // cup
  s.push_back(Primitive::box({0.1, 0.1, 0.765}, {0.08, 0.05, 0.03}, 30, {30, 30, 220}));  // pillbox
  s.push_back(Primitive::cylinder({0.25, -0.15, 0.75}, 0.11, 0.02, 40, {240, 240, 240}));  // plate
  if (hand) {
    s.push_back(Primitive::box({-0.27, 0.0, 0.81}, {0.06, 0.09, 0.12}, 9, {230, 180, 150}));  // hand touching the cup
    s.push_back(Primitive::box({-0.55, 0.0, 0.86}, {0.5, 0.08, 0.08}, 9, {230, 180, 150}));   // forearm from the side
  }
  return s;
}
const Eigen::Isometry3d kTableCam = camera_look_at({0.0, -1.1, 1.45}, {0.0, 0.0, 0.75});

std::map<int, int> count_labels(const PrimitiveFrame& f, const std::vector<int>& pts) {
  std::map<int, int> m;
  for (int i : pts) ++m[f.labels.pixels()[std::size_t(i)]];
  return m;
}
}  // namespace

TEST_CASE("Workspace on a synthetic table: plane, hull, three objects, hand removed by its mask (7.2)") {
  const auto K = Intrinsics::kinect_qvga();
  const auto f = render_primitives(table_scene(true), K, kTableCam, 0.0015, 0.0015, 5);
  const Mask hand = f.mask_of(9);
  WorkspaceOptions opt;
  // The map's surface (the table top) crops the scene and constrains the normal.
  const Eigen::Vector3f up_cam = (kTableCam.linear().transpose() * Eigen::Vector3d::UnitZ()).cast<float>();
  SurfaceInCloud s;
  const Eigen::Isometry3d cloud_T_world = kTableCam.inverse();
  s.center_m = (cloud_T_world * Eigen::Vector3d(0, 0, 0.75)).cast<float>();
  s.normal = up_cam;
  s.axis_u = (cloud_T_world.linear() * Eigen::Vector3d::UnitX()).cast<float>();
  s.half_size_m << 0.6f, 0.4f;
  const auto r = find_objects(f.points, hand, opt, s);
  REQUIRE(r.status() == WorkspaceStatus::ok);
  // plane normal towards the camera, world up; the plane is the table top
  CHECK(std::abs(r.workspace.height((cloud_T_world * Eigen::Vector3d(0.5, 0.3, 0.75)).cast<float>())) < 0.005f);
  CHECK(r.workspace.plane.head<3>().dot(up_cam) > 0.99f);
  REQUIRE(r.clusters.size() == 3);
  std::set<int> found;
  for (const auto& c : r.clusters) {
    const auto m = count_labels(f, c.points);
    CHECK(m.size() == 1);  // pure clusters
    found.insert(m.begin()->first);
    CHECK(c.shape.label == "unknown");
  }
  CHECK(found == std::set<int>{20, 30, 40});
  // cup: 8 cm across, 10 cm high; the hand touches it, not the others
  for (const auto& c : r.clusters) {
    const bool cup = count_labels(f, c.points).begin()->first == 20;
    CHECK(c.shape.touches_person == cup);
    if (cup) {
      CHECK(c.shape.extent_m.z() == doctest::Approx(0.10f).epsilon(0.15));
      CHECK(c.shape.extent_m.x() < 0.10f);
    }
  }
  // Without the mask the hand becomes (part of) a cluster.
  const auto r2 = find_objects(f.points, MaskView{}, opt, s);
  bool hand_seen = false;
  for (const auto& c : r2.clusters) hand_seen |= count_labels(f, c.points).count(9) > 0;
  CHECK(hand_seen);

  // Without the map's surface the whole view is searched (here the floor wins).
  const auto r3 = find_objects(f.points, hand, opt);
  CHECK(r3.workspace.candidate_points > r.workspace.candidate_points);

  // A custom recogniser hook names clusters.
  auto by_height = [](const auto&, const ObjectCluster& c) { return c.shape.extent_m.z() > 0.07f ? "cup" : "flat"; };
  const auto r4 = find_objects(f.points, hand, opt, s, by_height);
  int cups = 0;
  for (const auto& c : r4.clusters) cups += c.shape.label == "cup";
  CHECK(cups == 1);
}

TEST_CASE("Table-top objects are gone only where their place is seen empty: not behind a hand, not in place") {
  const auto K = Intrinsics::kinect_qvga();
  const Eigen::Isometry3d cloud_T_world = kTableCam.inverse();
  const auto in_cloud = [&](double x, double y, double z) -> Eigen::Vector3f { return (cloud_T_world * Eigen::Vector3d(x, y, z)).cast<float>(); };
  ClusterShape cup, pill;
  cup.centroid_m = in_cloud(-0.2, 0.0, 0.80);
  cup.extent_m << 0.08f, 0.08f, 0.10f;
  pill.centroid_m = in_cloud(0.1, 0.1, 0.765);
  pill.extent_m << 0.08f, 0.05f, 0.03f;
  const Eigen::Vector3f n = (cloud_T_world.linear() * Eigen::Vector3d::UnitZ()).cast<float>();
  const Eigen::Vector4f plane(n.x(), n.y(), n.z(), -n.dot(in_cloud(0, 0, 0.75)));
  const OcclusionOptions opt;
  const auto render = [&](std::vector<Primitive> s) { return render_primitives(s, K, kTableCam, 0.0015, 0.0015, 5); };
  // In place: not seen empty.
  const auto here = render(table_scene(false));
  auto h = hidden_from_camera(here.points, MaskView{}, {cup, pill}, opt, plane, 0.02f);
  CHECK(h[0]);
  CHECK(h[1]);
  // The pill box taken away: its place shows the table top, seen empty; the cup is still there.
  auto no_pill = table_scene(false);
  no_pill.erase(no_pill.begin() + 4);
  const auto gone = render(no_pill);
  h = hidden_from_camera(gone.points, MaskView{}, {cup, pill}, opt, plane, 0.02f);
  CHECK(h[0]);
  CHECK_FALSE(h[1]);
  // Taken away, but a hand hovers over the place (a third of the way up the
  // line of sight): not seen empty, by depth alone and with the person's mask.
  const Eigen::Vector3d pill_w(0.1, 0.1, 0.765), cam_w = kTableCam.translation();
  no_pill.push_back(Primitive::box(pill_w + 0.3 * (cam_w - pill_w), {0.10, 0.10, 0.06}, 9, {230, 180, 150}));
  const auto hand = render(no_pill);
  for (const Mask& m : {hand.mask_of(9), Mask{}}) CHECK(hidden_from_camera(hand.points, m, {pill}, opt, plane, 0.02f)[0]);
  // The person's pixels are never background, even on the table top.
  Mask all(here.width, here.height, 255);
  CHECK(hidden_from_camera(gone.points, all, {pill}, opt, plane, 0.02f)[0]);
  // No depth in the cone: not seen empty; no shapes: no flags.
  const Eigen::Matrix3Xf none = Eigen::Matrix3Xf::Constant(3, 10, std::numeric_limits<float>::quiet_NaN());
  CHECK(hidden_from_camera(none, MaskView{}, {pill}, opt, plane, 0.02f)[0]);
  CHECK(hidden_from_camera(none, MaskView{}, {}, opt, plane, 0.02f).empty());
}

TEST_CASE("Workspace: two clusters on one footprint (a near face and a far wall) merge when footprint_merge_m asks") {
  const auto K = Intrinsics::kinect_qvga();
  const Eigen::Isometry3d cloud_T_world = kTableCam.inverse();
  SurfaceInCloud surf;
  surf.center_m = (cloud_T_world * Eigen::Vector3d(0, 0, 0.75)).cast<float>();
  surf.normal = (cloud_T_world.linear() * Eigen::Vector3d::UnitZ()).cast<float>();
  surf.axis_u = (cloud_T_world.linear() * Eigen::Vector3d::UnitX()).cast<float>();
  surf.half_size_m << 0.6f, 0.4f;
  // A low near face and a taller far wall `gap` behind it (the 3D gap is
  // over the 1.5 cm clustering tolerance), and another object far from both.
  const auto clusters = [&](double gap, float merge) {
    std::vector<Primitive> s;
    s.push_back(Primitive::box({0, 0, -0.05}, {6, 6, 0.1}, 1));
    s.push_back(Primitive::box({0, 0, 0.725}, {1.2, 0.8, 0.05}, 2));
    s.push_back(Primitive::box({0, 0, 0.35}, {0.1, 0.1, 0.7}, 2));
    s.push_back(Primitive::box({0.0, 0.0, 0.765}, {0.08, 0.01, 0.03}, 20));
    s.push_back(Primitive::box({0.0, 0.01 + gap, 0.79}, {0.08, 0.01, 0.08}, 21));
    s.push_back(Primitive::box({-0.3, 0.0, 0.77}, {0.06, 0.06, 0.04}, 30));
    const auto f = render_primitives(s, K, kTableCam, 0.0015, 0.0015, 5);
    WorkspaceOptions opt;
    opt.footprint_merge_m = merge;
    const auto r = find_objects(f.points, MaskView{}, opt, surf);
    REQUIRE(r.status() == WorkspaceStatus::ok);
    return r.clusters;
  };
  CHECK(clusters(0.05, -1.f).size() == 3);  // off (the default): split
  const auto merged = clusters(0.05, 0.035f);
  REQUIRE(merged.size() == 2);
  // The merged one spans both: 8 cm across, 8 cm deep (front to back wall), 8 cm high.
  const auto& m = merged[0].shape.extent_m.z() > 0.06f ? merged[0] : merged[1];
  CHECK(m.shape.extent_m.x() == doctest::Approx(0.08f).epsilon(0.15));
  CHECK(m.shape.extent_m.y() > 0.06f);
  CHECK(m.shape.extent_m.z() == doctest::Approx(0.08f).epsilon(0.15));
  CHECK(clusters(0.07, 0.035f).size() == 3);  // footprints farther apart than the margin stay apart
  CHECK_THROWS_AS(clusters(0.05, std::numeric_limits<float>::quiet_NaN()), ConfigError);
}

TEST_CASE("Workspace statuses: no points, no plane") {
  WorkspaceOptions opt;
  CHECK(find_objects(Cloudf(3, 0), MaskView{}, opt).status() == WorkspaceStatus::no_points);
  Cloudf nan = Cloudf::Constant(3, 1000, std::numeric_limits<float>::quiet_NaN());
  CHECK(find_objects(nan, MaskView{}, opt).status() == WorkspaceStatus::no_points);
  Rng rng(2);
  Cloudf blob(3, 5000);  // a scattered volume: no plane holds 300 points within 12 mm
  for (Eigen::Index i = 0; i < blob.cols(); ++i)
    blob.col(i) << float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(rng.uniform(1, 3));
  const auto r = find_objects(blob, MaskView{}, opt);
  CHECK(r.status() == WorkspaceStatus::no_plane);
  CHECK(r.clusters.empty());
  opt.cluster_tolerance_m = 0;
  CHECK_THROWS_AS(find_objects(blob, MaskView{}, opt), ConfigError);
  Mask wrong(10, 10, 0);
  CHECK_THROWS_AS(find_objects(blob, wrong, WorkspaceOptions{}), AssertionError);
}

TEST_CASE("Table-top clusters on the real OSD scenes match the ground-truth objects") {
  HAMON_REQUIRE_DATA(dir, "osd-tabletop");
  double iou_sum = 0;
  int gt_total = 0, found_total = 0;
  for (const char* name : {"learn0", "learn17", "learn25", "learn33", "learn40"}) {
    const auto cloud = io::read_pcd<pcl::PointXYZRGBL>(dir / (std::string(name) + ".pcd"));
    const auto r = find_objects(io::xyz_view(*cloud), MaskView{}, WorkspaceOptions{});
    REQUIRE(r.status() == WorkspaceStatus::ok);
    std::map<std::uint32_t, int> gt;  // segment label -> points
    for (const auto& p : cloud->points)
      if (p.label >= 20 && std::isfinite(p.z)) ++gt[p.label];
    double best_sum = 0;
    for (const auto& [label, n] : gt) {
      double best = 0;
      for (const auto& c : r.clusters) {
        int inter = 0;
        for (int i : c.points) inter += (*cloud)[std::size_t(i)].label == label;
        best = std::max(best, double(inter) / double(n + int(c.points.size()) - inter));
      }
      best_sum += best;
    }
    MESSAGE(std::string(name) << ": " << r.clusters.size() << " clusters, " << gt.size() << " GT segments, mean best IoU "
                 << best_sum / double(gt.size()));
    iou_sum += best_sum;
    gt_total += int(gt.size());
    found_total += int(r.clusters.size());
  }
  const double mean_iou = iou_sum / gt_total;
  CHECK(mean_iou > 0.6);
  CHECK(std::abs(found_total - gt_total) <= gt_total / 3);
}

namespace {
// A room corner seen from 1.6 m: floor, wall, a person (label 9) at `person_x`,
// an optional cup on the floor at height `cup_z` and a chair at `chair_x`.
std::vector<Primitive> floor_scene(double person_x, std::optional<double> cup_z, double chair_x) {
  std::vector<Primitive> s;
  s.push_back(Primitive::box({0, 2.0, -0.05}, {6, 6, 0.1}, 1));
  s.push_back(Primitive::box({0, 4.0, 1.25}, {6, 0.1, 2.5}, 2));
  s.push_back(Primitive::box({person_x, 2.0, 0.85}, {0.45, 0.3, 1.7}, 9));
  if (cup_z) s.push_back(Primitive::cylinder({0.3, 1.6, *cup_z}, 0.04, 0.10, 20));
  s.push_back(Primitive::box({chair_x, 2.6, 0.45}, {0.45, 0.45, 0.9}, 30));
  return s;
}
const Eigen::Isometry3d kFloorCam = camera_look_at({0.0, -0.5, 1.6}, {0.0, 2.0, 0.0});
}  // namespace

TEST_CASE("Floor monitor: fallen cup after it stays still, person ignored, chair moved onto the path (7.3, 7.1.1)") {
  const auto K = Intrinsics::kinect_qvga();
  FloorMonitorOptions opt;
  opt.up = (kFloorCam.linear().transpose() * Eigen::Vector3d::UnitZ()).cast<float>();
  opt.max_height_m = 0.40f;
  FloorMonitor mon(opt);
  const auto ref = render_primitives(floor_scene(-1.0, std::nullopt, -1.2), K, kFloorCam, 0.002, 0.001, 1);
  REQUIRE(mon.set_reference(ref.points, ref.mask_of(9)) == FloorStatus::ok);
  // the floor is world z = 0: the camera is 1.6 m above it
  CHECK(mon.floor()[3] == doctest::Approx(1.6f).epsilon(0.02));
  // a path along world y at x = 0.0 .. through the room
  const Eigen::Isometry3d cT = kFloorCam.inverse();
  mon.set_path({(cT * Eigen::Vector3d(-0.6, 1.0, 0)).cast<float>(), (cT * Eigen::Vector3d(-0.6, 3.5, 0)).cast<float>()});
  std::vector<WorkspaceEvent> ev;
  double t = 0;
  int frame = 0;
  auto step = [&](double person_x, std::optional<double> cup_z, double chair_x) {
    const auto f = render_primitives(floor_scene(person_x, cup_z, chair_x), K, kFloorCam, 0.002, 0.001, 100 + std::uint64_t(frame++));
    const auto r = mon.update(t, f.points, f.mask_of(9));
    CHECK(r.status == FloorStatus::ok);
    for (auto& e : r.events) ev.push_back(e);
    t += 0.1;
  };
  for (int k = 0; k < 10; ++k) step(-1.0 + 0.1 * k, std::nullopt, -1.2);  // the person walks: masked
  CHECK(ev.empty());
  for (int k = 0; k < 4; ++k) step(0.0, 0.75 - 0.18 * k, -1.2);           // the cup falls
  const double landed = t;
  for (int k = 0; k < 15; ++k) step(0.0, 0.0, -1.2);                      // and lies still
  REQUIRE(ev.size() == 1);
  CHECK(ev[0].kind == EventKind::fallen_object);
  CHECK(ev[0].time_s == doctest::Approx(landed).epsilon(0.02));
  CHECK(ev[0].reported_s - ev[0].time_s >= 1.0);
  for (int k = 0; k < 6; ++k) step(0.0, 0.0, -1.2 + 0.1 * k);             // the chair is pushed onto the path
  for (int k = 0; k < 15; ++k) step(0.0, 0.0, -0.6);
  REQUIRE(ev.size() == 2);
  CHECK(ev[1].kind == EventKind::path_obstacle);
  CHECK(ev[1].label == "large");
  // nothing to see / no floor: statuses
  FloorMonitor empty(opt);
  CHECK(empty.set_reference(Cloudf(3, 0), MaskView{}) == FloorStatus::no_points);
  CHECK(empty.update(0, Cloudf(3, 0), MaskView{}).status == FloorStatus::no_reference);
}

TEST_CASE("Floor monitor: a chair's four legs moved onto the path are one large obstacle (7.1.1 band [0, 0.4] m)") {
  const auto K = Intrinsics::kinect_qvga();
  // Only the legs are in the band: the seat starts just above 40 cm.
  auto chair_scene = [](double x, bool box = false) {
    std::vector<Primitive> s;
    if (box) s.push_back(Primitive::box({x + 0.2, 1.8 - 0.35 - 0.05, 0.06}, {0.25, 0.1, 0.12}, 40));  // 35 cm in front of a leg
    s.push_back(Primitive::box({0, 2.0, -0.05}, {6, 6, 0.1}, 1));
    s.push_back(Primitive::box({0, 4.0, 1.25}, {6, 0.1, 2.5}, 2));
    for (double dx : {-0.2, 0.2})
      for (double dy : {-0.2, 0.2}) s.push_back(Primitive::box({x + dx, 2.0 + dy, 0.2}, {0.04, 0.04, 0.4}, 30));
    s.push_back(Primitive::box({x, 2.0, 0.43}, {0.45, 0.45, 0.05}, 30));
    return s;
  };
  auto run = [&](float group_m) {
    FloorMonitorOptions opt;
    opt.up = (kFloorCam.linear().transpose() * Eigen::Vector3d::UnitZ()).cast<float>();
    opt.max_height_m = 0.40f;
    opt.group_distance_m = group_m;
    FloorMonitor mon(opt);
    const auto ref = render_primitives(chair_scene(-1.6), K, kFloorCam, 0.002, 0.001, 1);
    REQUIRE(mon.set_reference(ref.points, MaskView{}) == FloorStatus::ok);
    const Eigen::Isometry3d cT = kFloorCam.inverse();
    mon.set_path({(cT * Eigen::Vector3d(-0.4, 1.0, 0)).cast<float>(), (cT * Eigen::Vector3d(-0.4, 3.5, 0)).cast<float>()});
    std::vector<WorkspaceEvent> ev;
    for (int k = 0; k < 46; ++k) {
      const double x = -1.6 + 0.15 * std::min(k, 8);  // pushed for 0.8 s, then still at -0.4; a box dropped at 3 s
      const auto f = render_primitives(chair_scene(x, k >= 30), K, kFloorCam, 0.002, 0.001, 10 + std::uint64_t(k));
      for (auto& e : mon.update(0.1 * k, f.points, MaskView{}).events) ev.push_back(e);
    }
    return ev;
  };
  const auto grouped = run(0.40f);
  REQUIRE(grouped.size() == 2);
  CHECK(grouped[0].kind == EventKind::path_obstacle);
  CHECK(grouped[0].label == "large");
  CHECK(grouped[0].time_s == doctest::Approx(0.8).epsilon(0.15));
  // The box lies as close to a leg as the legs to each other, but it arrived
  // later: a new object, not a part of the chair.
  CHECK(grouped[1].label == "small");
  CHECK(grouped[1].time_s == doctest::Approx(3.0).epsilon(0.05));
  // Without grouping the legs are separate small objects: what the rendered chair gave before the fix.
  const auto legs = run(0.0f);
  CHECK(legs.size() >= 2);
  for (const auto& e : legs) CHECK(e.label != "large");
  FloorMonitorOptions bad;
  bad.group_distance_m = -1;
  CHECK_THROWS_AS(FloorMonitor{bad}, ConfigError);
}

TEST_CASE("Statuses, not crashes: no floor, clusters of a workspace without a plane, organised cloud of a depth image") {
  Rng rng(3);
  Cloudf blob(3, 4000);  // points, but no plane
  for (Eigen::Index i = 0; i < blob.cols(); ++i)
    blob.col(i) << float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(rng.uniform(1, 3));
  FloorMonitor mon;
  CHECK(mon.set_reference(blob, MaskView{}) == FloorStatus::no_floor);
  CHECK_FALSE(mon.has_reference());
  CHECK(mon.update(1.0, blob, MaskView{}).events.empty());
  const Workspace ws = find_workspace(blob, MaskView{}, WorkspaceOptions{});
  CHECK(ws.status == WorkspaceStatus::no_plane);
  CHECK(find_clusters(blob, MaskView{}, ws, WorkspaceOptions{}).empty());
  // organised_cloud keeps pixel order, NaN where there is no reading
  const Intrinsics K{100, 100, 1.5, 1.0, 4, 3};
  DepthImageMm d(4, 3, 1000);
  d(2, 1) = 0;
  const Cloudf c = organised_cloud(d.view(), K);
  REQUIRE(c.cols() == 12);
  CHECK(std::isnan(c(2, 1 * 4 + 2)));
  CHECK(c(2, 0) == doctest::Approx(1.0f));
  CHECK(c(0, 1 * 4 + 3) == doctest::Approx((3 - 1.5) / 100.0));
  CHECK(c(1, 2 * 4 + 0) == doctest::Approx((2 - 1.0) / 100.0));
}
