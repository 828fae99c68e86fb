#include <doctest/doctest.h>

#include <fstream>
#include <hamon/monitor/articulated_object.hpp>
#include <hamon/monitor/door_monitor.hpp>
#include <hamon/monitor/keyframe_tracker.hpp>
#include <hamon/monitor/primitive_scene.hpp>
#include <hamon/monitor/semantic_map.hpp>
#include <hamon/monitor/to_action_event.hpp>

#include "test_support.hpp"

using namespace hamon;
using namespace hamon::monitor;

namespace {
SemanticMap kitchen() {
  SemanticMap m;
  m.add_room({"kitchen", "Kitchen"});
  m.add_room({"living", "Living room"});
  LargeObject table{"table", "Kitchen table", "kitchen", Eigen::Isometry3d::Identity(), {1.2, 0.8, 0.75}, {}, {}};
  table.world_T_object.translation() << 1, 2, 0;
  table.surface = SupportingSurface{{0.6, 0.4, 0.75}, {1.2, 0.8}};
  m.add_large_object(table);
  LargeObject cup{"cupboard", "Cupboard", "kitchen", Eigen::Isometry3d::Identity(), {0.8, 0.5, 1.8}, {}, {}};
  HingedDoor d;
  d.name = "left";
  d.hinge_origin << 0, 0, 0.1;
  d.width_m = 0.4;
  d.height_m = 1.6;
  cup.doors.push_back(d);
  m.add_large_object(cup);
  m.add_large_object({"bench", "Kitchen bench", "kitchen", Eigen::Isometry3d::Identity(), {2, 0.6, 0.9}, {}, {}});
  m.add_large_object({"sofa", "Sofa", "living", Eigen::Isometry3d::Identity(), {2, 0.9, 0.5}, {}, {}});
  return m;
}
}  // namespace

TEST_CASE("Semantic map: moving a small object updates its parent and history (7.1)") {
  SemanticMap m = kitchen();
  m.add_small_object("cup1", "cup", "cupboard", {0.2, 0.2, 1.0}, 0);
  CHECK(m.children_of("cupboard") == std::vector<std::string>{"cup1"});
  CHECK(m.observe("cup1", "table", {1.5, 2.3, 0.8}, 10));
  CHECK(m.small_object("cup1").parent == "table");
  CHECK(m.children_of("cupboard").empty());
  CHECK(!m.observe("cup1", "table", {1.4, 2.3, 0.8}, 20));  // same parent: not moved
  m.observe("cup1", "bench", {0.1, 0.1, 0.9}, 30);
  m.observe("cup1", "table", {1.2, 2.2, 0.8}, 40);
  m.observe("cup1", "sofa", {0, 0, 0.5}, 50);  // last known: sofa
  const auto f = m.place_frequencies("cup1");
  REQUIRE(f.size() == 4);
  CHECK(f[0].parent == "table");
  CHECK(f[0].count == 3);
  CHECK(f[0].frequency == doctest::Approx(0.5));
  CHECK(f[0].last_position_m.isApprox(Eigen::Vector3d(1.2, 2.2, 0.8)));
  // Not on the sofa: look on the table first, then the most recent of the rest.
  const auto look = m.likely_places("cup1", 2);
  REQUIRE(look.size() == 2);
  CHECK(look[0].parent == "table");
  CHECK(look[1].parent == "bench");  // ties with cupboard (1 each), seen later
  CHECK_THROWS_AS(m.observe("cup1", "fridge", {0, 0, 0}, 60), InputError);
  CHECK_THROWS_AS(m.observe("nope", "table", {0, 0, 0}, 60), InputError);
  CHECK_THROWS_AS(m.add_large_object({"x", "x", "garage", Eigen::Isometry3d::Identity(), {1, 1, 1}, {}, {}}), InputError);
}

TEST_CASE("Semantic map: JSON round trip and errors that name the field") {
  SemanticMap m = kitchen();
  m.add_small_object("pill", "pillbox", "table", {1.3, 2.1, 0.76}, 1);
  m.observe("pill", "bench", {0.5, 0.2, 0.9}, 5);
  const auto dir = test::temp_dir("semantic-map");
  m.save(dir / "map.json");
  const SemanticMap back = SemanticMap::load(dir / "map.json");
  CHECK(back.to_json() == m.to_json());
  CHECK(back.large_object("cupboard").doors.size() == 1);
  CHECK(back.large_object("table").surface->size_m.isApprox(Eigen::Vector2d(1.2, 0.8)));
  CHECK(back.small_object("pill").history.size() == 2);

  auto j = m.to_json();
  auto write = [&](const nlohmann::json& x) {
    std::ofstream(dir / "bad.json") << x.dump();
    return dir / "bad.json";
  };
  auto bad = j;
  bad["large_objects"][1]["pose"]["t"] = {1, 2};
  CHECK_THROWS_WITH_AS(SemanticMap::load(write(bad)), doctest::Contains("large_objects[1].pose.t"), FileError);
  bad = j;
  bad["small_objects"][0]["parent"] = "garage";
  CHECK_THROWS_WITH_AS(SemanticMap::load(write(bad)), doctest::Contains("small_objects[0].parent"), FileError);
  bad = j;
  bad["large_objects"][0].erase("room");
  CHECK_THROWS_WITH_AS(SemanticMap::load(write(bad)), doctest::Contains("large_objects[0].room"), FileError);
  bad = j;
  bad["large_objects"][0]["doors"][0]["width_m"] = -1;
  CHECK_THROWS_WITH_AS(SemanticMap::load(write(bad)), doctest::Contains("doors[0]"), FileError);
  bad = j;
  bad["format"] = "something";
  CHECK_THROWS_WITH_AS(SemanticMap::load(write(bad)), doctest::Contains("format"), FileError);
  std::ofstream(dir / "trunc.json") << "{\"format\": \"hamon-semantic-map\", \"rooms\": [";
  CHECK_THROWS_WITH_AS(SemanticMap::load(dir / "trunc.json"), doctest::Contains("not valid JSON"), FileError);
  CHECK_THROWS_AS(SemanticMap::load(dir / "missing.json"), FileError);
}

namespace {
ClusterShape shape(float x, float y, float w, float d, float h) {
  ClusterShape s;
  s.centroid_m << x, y, 1.0f;
  s.extent_m << w, d, h;
  s.points = 200;
  return s;
}
}  // namespace

TEST_CASE("Key-frame tracker: an object's label is the majority of its views, not the first one") {
  KeyFrameOptions o;
  o.missing_time_s = 0.5;
  KeyFrameTracker tr(o);
  ClusterShape first = shape(0.0f, 0.0f, 0.08f, 0.08f, 0.10f), later = first;
  first.label = "pillbox";  // one noisy key frame
  later.label = "cup";
  std::vector<WorkspaceEvent> all;
  (void)tr.update(0.0, {first});
  for (double t = 0.1; t < 1.0; t += 0.1) (void)tr.update(t, {later});
  for (double t = 1.0; t < 2.0; t += 0.1)
    for (auto& e : tr.update(t, {})) all.push_back(e);
  REQUIRE(all.size() == 1);
  CHECK(all[0].kind == EventKind::picked_up);
  CHECK(all[0].label == "cup");
}

TEST_CASE("Key-frame tracker: time hidden behind something nearer does not count as missing") {
  KeyFrameOptions o;
  o.missing_time_s = 1.0;
  KeyFrameTracker tr(o);
  const ClusterShape cup = shape(0.0f, 0.0f, 0.08f, 0.08f, 0.10f), pill = shape(0.3f, 0.0f, 0.08f, 0.05f, 0.03f);
  std::vector<WorkspaceEvent> all;
  double t = 0;
  for (; t < 1.0; t += 0.1) tr.update(t, {cup, pill});
  REQUIRE(tr.key_frame().size() == 2);
  const int pill_id = tr.key_frame()[1].id;
  // A hand over the pill box for 3 s (while the cup is handled): the pill box
  // is not seen, but its place is hidden, so it is not picked up.
  for (; t < 4.0; t += 0.1)
    for (auto& e : tr.update(t, {cup}, {false, true})) all.push_back(e);
  CHECK(all.empty());
  // Seen again, then really taken: the event comes once it has been visibly
  // gone for missing_time_s; its time is the first frame it was not seen.
  for (; t < 4.5; t += 0.1) tr.update(t, {cup, pill}, {false, false});
  const double gone = t;
  for (; t < 4.8; t += 0.1) tr.update(t, {cup}, {false, false});
  for (; t < 5.8; t += 0.1)
    for (auto& e : tr.update(t, {cup}, {false, true})) all.push_back(e);  // the hand over the spot again
  CHECK(all.empty());
  for (; t < 7.0; t += 0.1)
    for (auto& e : tr.update(t, {cup}, std::vector<bool>(tr.key_frame().size(), false))) all.push_back(e);
  REQUIRE(all.size() == 1);
  CHECK(all[0].kind == EventKind::picked_up);
  CHECK(all[0].object_id == pill_id);
  CHECK(all[0].time_s == doctest::Approx(gone));
  // Without the flags the same hand would have made a picked-up event.
  KeyFrameTracker plain(o);
  int events = 0;
  for (double u = 0; u < 1.0; u += 0.1) plain.update(u, {cup, pill});
  for (double u = 1.0; u < 4.0; u += 0.1) events += int(plain.update(u, {cup}).size());
  CHECK(events == 1);
  // One flag per key-frame object, or none.
  CHECK_THROWS_AS(tr.update(t + 0.1, {cup}, {true, false, true}), InputError);
}

TEST_CASE("Key-frame tracker: a second view of one object (a cup's inside back wall) is not a second object") {
  KeyFrameOptions o;
  o.missing_time_s = 0.8;
  o.appear_time_s = 1.0;
  KeyFrameTracker tr(o);
  // The cup's front wall, and its back wall 3 cm behind, split by a depth step.
  ClusterShape cup = shape(0.0f, 0.0f, 0.05f, 0.013f, 0.085f), back = shape(0.0f, 0.01f, 0.06f, 0.01f, 0.078f);
  cup.centroid_m.z() = 1.0f, back.centroid_m.z() = 1.03f;
  back.points = 120;
  const ClusterShape pill = shape(0.3f, 0.0f, 0.09f, 0.06f, 0.06f);
  std::vector<WorkspaceEvent> all;
  double t = 0;
  tr.update(t, {back, cup, pill});  // the key frame sees both views
  CHECK(tr.key_frame().size() == 2);
  // The back wall comes and goes with the sensor noise for 3 s.
  for (int k = 1; k < 30; ++k) {
    t = 0.1 * k;
    const auto v = k % 3 == 0 ? std::vector<ClusterShape>{cup, pill} : std::vector<ClusterShape>{cup, back, pill};
    for (auto& e : tr.update(t, v)) all.push_back(e);
  }
  CHECK(all.empty());
  CHECK(tr.key_frame().size() == 2);
  // Taken: one picked-up event, not two.
  for (int k = 30; k < 50; ++k)
    for (auto& e : tr.update(0.1 * k, {pill})) all.push_back(e);
  REQUIRE(all.size() == 1);
  CHECK(all[0].kind == EventKind::picked_up);
  // Put back, seen as two clusters from the first frame: one put-back event.
  for (int k = 50; k < 80; ++k)
    for (auto& e : tr.update(0.1 * k, {cup, back, pill})) all.push_back(e);
  REQUIRE(all.size() == 2);
  CHECK(all[1].kind == EventKind::put_back);
  CHECK(tr.key_frame().size() == 2);
  // Taken again and put back seen in pieces: the whole cup in some frames,
  // only a sliver of it (too small to match the cup by size) in the others,
  // the last one included. The fullest view names it: put back, same id.
  const int cup_id = all[1].object_id;
  const ClusterShape whole = cup;
  for (int k = 80; k < 100; ++k)
    for (auto& e : tr.update(0.1 * k, {pill})) all.push_back(e);
  REQUIRE(all.size() == 3);
  CHECK(all[2].kind == EventKind::picked_up);
  ClusterShape front = cup;
  front.extent_m << 0.012f, 0.006f, 0.06f;
  front.points = 40;
  for (int k = 100; k < 130; ++k)
    for (auto& e : tr.update(0.1 * k, {k % 4 == 1 ? whole : front, pill})) all.push_back(e);
  REQUIRE(all.size() == 4);
  CHECK(all[3].kind == EventKind::put_back);
  CHECK(all[3].object_id == cup_id);
}

TEST_CASE("Key-frame tracker: picked up, put back at a new place, new object (7.2)") {
  KeyFrameOptions o;
  o.missing_time_s = 1.0;
  o.appear_time_s = 1.0;
  KeyFrameTracker tr(o);
  const ClusterShape cup = shape(0.0f, 0.0f, 0.08f, 0.08f, 0.10f), pill = shape(0.3f, 0.0f, 0.08f, 0.05f, 0.03f);
  std::vector<WorkspaceEvent> all;
  auto feed = [&](double t, std::vector<ClusterShape> c) {
    for (auto& e : tr.update(t, c)) all.push_back(e);
  };
  double t = 0;
  for (; t < 2.0; t += 0.1) feed(t, {cup, pill});
  CHECK(all.empty());
  REQUIRE(tr.key_frame().size() == 2);
  const int cup_id = tr.key_frame()[0].id;
  // the cup vanishes at t = 2.0 (a brief 0.5 s occlusion before must not count)
  for (; t < 2.5; t += 0.1) feed(t, {pill});
  for (; t < 3.0; t += 0.1) feed(t, {cup, pill});
  CHECK(all.empty());
  const double gone = t;
  for (; t < 6.0; t += 0.1) feed(t, {pill});
  REQUIRE(all.size() == 1);
  CHECK(all[0].kind == EventKind::picked_up);
  CHECK(all[0].object_id == cup_id);
  CHECK(all[0].time_s == doctest::Approx(gone));
  CHECK(all[0].reported_s - all[0].time_s == doctest::Approx(1.0).epsilon(0.11));
  // carried over the table: moving clusters never become objects
  for (int k = 0; k < 10; ++k, t += 0.1) feed(t, {pill, shape(0.1f + 0.06f * float(k), 0.2f, 0.08f, 0.08f, 0.1f)});
  CHECK(all.size() == 1);
  // put back elsewhere
  const double back = t;
  ClusterShape cup2 = cup;
  cup2.centroid_m << -0.3f, 0.1f, 1.0f;
  for (; t < back + 2.0; t += 0.1) feed(t, {cup2, pill});
  REQUIRE(all.size() == 2);
  CHECK(all[1].kind == EventKind::put_back);
  CHECK(all[1].object_id == cup_id);
  CHECK(all[1].time_s == doctest::Approx(back));
  // a plate, unlike anything picked up: a new object
  const ClusterShape plate = shape(0.2f, 0.3f, 0.22f, 0.22f, 0.02f);
  for (double t0 = t; t < t0 + 2.0; t += 0.1) feed(t, {cup2, pill, plate});
  REQUIRE(all.size() == 3);
  CHECK(all[2].kind == EventKind::new_object);
  CHECK(all[2].object_id != cup_id);
  CHECK(tr.key_frame().size() == 3);
  CHECK_THROWS_AS(tr.update(0.0, {}), InputError);
  const auto f = to_object_event_fields(all[0]);
  CHECK(f.starts_interaction);
  CHECK(to_object_event_fields(all[1]).ends_interaction);
  // The same events as action recognition's object events.
  const auto a0 = to_action_event(all[0]);
  REQUIRE(a0.has_value());
  CHECK(a0->type == action::ObjectEventType::picked_up);
  CHECK(a0->time_s == all[0].time_s);
  CHECK(a0->object_id == all[0].object_id);
  REQUIRE(to_action_event(all[1]).has_value());
  CHECK(to_action_event(all[1])->type == action::ObjectEventType::put_back);
  WorkspaceEvent cup_event = all[0];
  cup_event.label = "cup";
  CHECK(to_action_event(cup_event)->kind == action::ObjectKind::cup);
  WorkspaceEvent fallen_event = all[0];
  fallen_event.kind = EventKind::fallen_object;
  CHECK_FALSE(to_action_event(fallen_event).has_value());
}

namespace {
// A cupboard body with one door at `angle_deg`, seen by a camera 2 m in front.
struct CupboardScene {
  ArticulatedObject obj;
  Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d world_T_camera;
  std::vector<Primitive> prims;
};
CupboardScene cupboard(double angle_deg, bool person_in_front) {
  CupboardScene s;
  s.obj.size_m << 0.8, 0.5, 1.8;
  HingedDoor d;  // front face is body y = 0; the door spans x in [0, 0.8], hinge at x = 0.8
  d.name = "door";
  d.hinge_origin << 0.8, 0, 0.05;
  d.hinge_axis = Eigen::Vector3d::UnitZ();  // a positive rotation swings the free edge to -y (out of the front)
  d.closed_dir = -Eigen::Vector3d::UnitX();
  d.width_m = 0.8;
  d.height_m = 1.7;
  s.obj.doors = {d};
  s.world_T_body.translation() << -0.4, 0.0, 0.0;
  // the body without its front: back, sides, top, floor
  auto body_box = [&](Eigen::Vector3d lo, Eigen::Vector3d hi, int label) {
    s.prims.push_back(Primitive::box(s.world_T_body * (0.5 * (lo + hi)), hi - lo, label));
  };
  body_box({0, 0.48, 0}, {0.8, 0.5, 1.8}, 1);
  body_box({0, 0, 0}, {0.02, 0.5, 1.8}, 1);
  body_box({0.78, 0, 0}, {0.8, 0.5, 1.8}, 1);
  body_box({0, 0, 1.78}, {0.8, 0.5, 1.8}, 1);
  body_box({0, 0.02, 0.9}, {0.8, 0.48, 0.92}, 1);  // a shelf
  Primitive door = Primitive::box({0.4, 0.01, 0.05 + 0.85}, {0.8, 0.02, 1.7}, 2);
  const Eigen::Isometry3d body_T_door = Eigen::Translation3d(d.hinge_origin) *
                                        Eigen::AngleAxisd(angle_deg * M_PI / 180.0, d.hinge_axis) *
                                        Eigen::Translation3d(-d.hinge_origin) * door.world_T_local;
  door.world_T_local = s.world_T_body * body_T_door;
  s.prims.push_back(door);
  s.prims.push_back(Primitive::box({0, -2, -0.05}, {6, 6, 0.1}, 3));  // floor
  if (person_in_front) s.prims.push_back(Primitive::box({0.0, -0.7, 0.9}, {1.2, 0.3, 1.8}, 9));
  s.world_T_camera = camera_look_at({-0.6, -2.2, 1.4}, {0.0, 0.0, 0.9});
  return s;
}
}  // namespace

TEST_CASE("Articulated cupboard: door angle, closed, occluded; registration from a perturbed map pose (8.7.2)") {
  const auto K = Intrinsics::kinect_qvga();
  for (double angle : {0.0, 35.0, 70.0}) {
    const auto s = cupboard(angle, false);
    const auto f = render_primitives(s.prims, K, s.world_T_camera, 0.002, 0.0, 3);
    const Eigen::Isometry3d cloud_T_body = s.world_T_camera.inverse() * s.world_T_body;
    const auto est = estimate_doors(s.obj, cloud_T_body, f.points);
    REQUIRE(est.size() == 1);
    CHECK(est[0].state == (angle == 0 ? DoorState::closed : DoorState::open));
    CHECK(std::abs(est[0].angle_deg - angle) < 3.0);
    // from a map pose 4 cm and 3 degrees off, registration recovers the pose
    Eigen::Isometry3d off = cloud_T_body;
    off = off * Eigen::Translation3d(0.03, -0.025, 0.0) * Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ());
    const auto reg = register_articulated(s.obj, off, f.points);
    const double before = (off.translation() - cloud_T_body.translation()).norm();
    const double after = (reg.cloud_T_body.translation() - cloud_T_body.translation()).norm();
    CHECK(before > 0.035);
    // closed: the front face constrains the pose; an open door leaves the front
    // to the door and inner walls, so less is recovered
    CHECK(after < (angle == 0 ? 0.015 : 0.035));
    const auto est2 = estimate_doors(s.obj, reg.cloud_T_body, f.points);
    CHECK(std::abs(est2[0].angle_deg - angle) < 4.0);
  }
  const auto s = cupboard(40, true);
  const auto f = render_primitives(s.prims, K, s.world_T_camera);
  // the person hides the door entirely: too few points on any door plane
  const auto est = estimate_doors(s.obj, s.world_T_camera.inverse() * s.world_T_body, f.points);
  CHECK(est[0].state == DoorState::occluded);
  ArticulatedObject bad = s.obj;
  bad.doors[0].width_m = 0;
  CHECK_THROWS_AS(estimate_doors(bad, Eigen::Isometry3d::Identity(), f.points), ConfigError);
}

TEST_CASE("Door monitor: hold time, occlusion ignored, left open once") {
  DoorMonitorOptions o;
  o.hold_time_s = 0.5;
  o.left_open_s = 5;
  DoorMonitor dm({"door"}, o);
  std::vector<WorkspaceEvent> ev;
  auto feed = [&](double t, DoorState s, double a) {
    DoorEstimate e;
    e.state = s;
    e.angle_deg = a;
    for (auto& x : dm.update(t, {e})) ev.push_back(x);
  };
  double t = 0;
  for (; t < 2; t += 0.1) feed(t, DoorState::closed, 0);
  feed(t, DoorState::open, 30), t += 0.1;  // one noisy frame
  for (; t < 3; t += 0.1) feed(t, DoorState::closed, 0);
  CHECK(ev.empty());
  const double opened = t;
  for (; t < 5; t += 0.1) feed(t, DoorState::open, 60);
  for (; t < 6; t += 0.1) feed(t, DoorState::occluded, 0);  // a person in front
  for (; t < 12; t += 0.1) feed(t, DoorState::open, 60);
  REQUIRE(ev.size() == 2);
  CHECK(ev[0].kind == EventKind::door_opened);
  CHECK(ev[0].time_s == doctest::Approx(opened));
  CHECK(ev[1].kind == EventKind::door_left_open);
  CHECK(ev[1].time_s == doctest::Approx(opened + 5));
  CHECK_THROWS_AS(dm.update(t, {}), InputError);
}

TEST_CASE("Primitive ray caster: depth of a box face and labels") {
  const auto K = Intrinsics::kinect_qvga();
  const std::vector<Primitive> sc = {Primitive::box({0, 2, 0}, {1, 0.2, 1}, 4)};
  const auto f = render_primitives(sc, K, camera_look_at({0, 0, 0}, {0, 1, 0}));
  const auto c = Eigen::Index(K.height / 2) * K.width + K.width / 2;
  CHECK(f.labels(K.width / 2, K.height / 2) == 4);
  CHECK(f.points(2, c) == doctest::Approx(1.9f));
  CHECK(f.labels(0, 0) == -1);
  CHECK(std::isnan(f.points(0, 0)));
  CHECK(f.mask_of(4)(K.width / 2, K.height / 2) == 255);
}

TEST_CASE("Key-frame tracker: a cluster touching the person (a hand the mask missed) is not confirmed until it is free") {
  KeyFrameTracker tr;
  ClusterShape hand;
  hand.centroid_m = {0.1f, 0.0f, 1.5f};
  hand.extent_m = {0.08f, 0.05f, 0.06f};
  hand.touches_person = true;
  std::vector<WorkspaceEvent> ev;
  tr.update(0.0, {});
  for (int k = 1; k <= 20; ++k)  // 2 s in place, always next to the person
    for (auto& e : tr.update(0.1 * k, {hand})) ev.push_back(e);
  CHECK(ev.empty());
  hand.touches_person = false;  // the person let go: an object was set down
  for (int k = 21; k <= 30; ++k)
    for (auto& e : tr.update(0.1 * k, {hand})) ev.push_back(e);
  REQUIRE(ev.size() == 1);
  CHECK(ev[0].kind == EventKind::new_object);
  CHECK(ev[0].time_s == doctest::Approx(0.1));      // when it first appeared
  CHECK(ev[0].reported_s == doctest::Approx(2.3));  // 0.3 s free of the person (free_time_s)
}

TEST_CASE("corrupted semantic map files: clear FileErrors, never a crash") {
  SemanticMap m = kitchen();
  m.add_small_object("pill", "pillbox", "table", {1.3, 2.1, 0.76}, 1);
  const auto dir = test::temp_dir("semantic-map-corrupt");
  m.save(dir / "map.json");
  const auto n = test::check_corruptions(dir / "map.json", [](const auto& p) { (void)SemanticMap::load(p); }, 128, 512);
  CHECK(n.truncated_loaded == 1);  // only the cut of the final newline: JSON cut anywhere else is unbalanced
  CHECK(n.changed > n.changed_loaded);
}
