// LINEMOD head-and-shoulders verification (seed 3.4) on rendered frames.
// A small template set (32 views) keeps this fast, also under ASan.
#include <doctest/doctest.h>

#include <fstream>
#include <hamon/body.hpp>
#include <hamon/detect/linemod_verifier.hpp>
#include <hamon/detect/single_image_detector.hpp>
#include <hamon/render.hpp>

#include "scene.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::detect;

namespace {

LinemodTemplateOptions small_set() {
  LinemodTemplateOptions o;
  o.yaw_steps = 8;
  o.elevations_deg = {0, 15};
  o.rolls_deg = {0};
  o.poses = {TemplatePose::stand, TemplatePose::walk};
  return o;
}

// The 32-view set scores people lower than the default 960 views do (the
// nearest view is farther off), so the silhouette threshold is a little lower.
LinemodMatchOptions small_set_match() {
  LinemodMatchOptions m;
  m.threshold = 85;
  m.min_iou = 0.6f;
  return m;
}

const LinemodVerifier& verifier() {
  static const LinemodVerifier v = LinemodVerifier::build(small_set(), small_set_match());
  return v;
}

struct Shot {
  DepthImageMm depth;
  Mask person;
  GroundPlane ground;
};

// One noisy QVGA frame of the living room from the robot camera, with a
// Human10 person standing at (x, y) facing `yaw`, or nobody.
Shot shot(bool with_person, double x = 3.2, double y = -0.6, double yaw = 0.4, render::Scene room = render::make_living_room(),
          std::uint64_t seed = 3) {
  static const body::Human10 human;
  static const auto rig = std::make_shared<body::BodyRig<body::Human10>>(human, body::RigOptions{0.1f});
  const auto mb = body::MotionBody::of(*rig, 1.0);
  const auto motion = body::placed(body::motions::stand(mb, 4), with_person ? x : -8.0, y, yaw);
  render::SequenceOptions so;
  so.camera.tilt_rad = 0.25;
  so.scene = std::move(room);
  so.frames = 1;
  so.seed = seed;
  render::SyntheticSequence seq([motion](double t) { return body::pose_body(*rig, motion(t)); }, so);
  const auto f = seq.frame(0);
  return {f.depth_mm, f.mask, GroundPlane{f.floor_plane_cam.head<3>(), f.floor_plane_cam.w()}};
}

// A person walking across the view (as eval-detect's "walking across").
Shot walker_across() {
  static const body::Human10 human;
  static const auto rig = std::make_shared<body::BodyRig<body::Human10>>(human, body::RigOptions{0.1f});
  const auto mb = body::MotionBody::of(*rig, 1.0);
  const auto motion = body::placed(body::motions::walk(mb, 6, 1.0), 2.6, -1.3, 0.0);
  render::SequenceOptions so;
  so.camera.tilt_rad = 0.25;
  so.scene = render::make_living_room();
  so.frames = 1;
  so.start_time_s = 1.0;
  so.seed = 5;
  render::SyntheticSequence seq([motion](double t) { return body::pose_body(*rig, motion(t)); }, so);
  const auto f = seq.frame(0);
  return {f.depth_mm, f.mask, GroundPlane{f.floor_plane_cam.head<3>(), f.floor_plane_cam.w()}};
}

// A person-sized box (label 100) and a pole with a ball on top (101), from
// the robot camera: blobs whose tops are not a head on shoulders.
std::pair<test::Scene::Render, GroundPlane> box_and_pole() {
  test::Scene sc;
  sc.add_box({2.6f, -0.25f, 0.0f}, {2.9f, 0.25f, 1.7f}, 100);
  sc.add_capsule({3.0f, 1.0f, 0.0f}, {3.0f, 1.0f, 1.5f}, 0.04f, 101);
  sc.add_sphere({3.0f, 1.0f, 1.6f}, 0.11f, 101);
  const auto cam = test::robot_camera(1.3f, 0.25f, 0.15f);
  return {sc.render(test::K, cam, 1.5f), GroundPlane::from_world_pose(cam)};
}

}  // namespace

TEST_CASE("LINEMOD verifier: templates rendered from the body model") {
  const auto& v = verifier();
  CHECK(v.size() == 32);  // every view has enough normal features
  for (const auto& t : v.templates()) {
    // The head point is at the template's top (LINEMOD's corner is that of its features).
    CHECK(std::abs(t.head_dy) < 12);
    CHECK(t.patch.type() == CV_16U);
    CHECK(t.patch_dy <= t.head_dy);
  }
  LinemodTemplateOptions bad = small_set();
  bad.yaw_steps = 0;
  CHECK_THROWS_AS((void)LinemodVerifier::build(bad), ConfigError);
  LinemodMatchOptions badm;
  badm.crop_px = 100;
  CHECK_THROWS_AS(badm.validate(), ConfigError);
}

TEST_CASE("LINEMOD verifier: a person accepted, furniture and the empty room rejected") {
  const auto K = Intrinsics::kinect_qvga();
  const BasicSingleImageDetector<LinemodVerifier> detector({}, verifier());
  // The geometric test and the templates together, with the looser template
  // thresholds this combination uses.
  LinemodVerifier loose = verifier();
  LinemodMatchOptions lm;
  lm.threshold = 80;
  lm.min_iou = 0.4f;
  loose.set_match_options(lm);
  const BasicSingleImageDetector<AllOf<GeometricHeadVerifier, LinemodVerifier>> both({}, {{}, loose});
  for (const auto& s : {shot(true), shot(true, 2.9, -0.3, 1.2)}) {
    for (const auto& found : {detector(s.depth.view(), K, s.ground), both(s.depth.view(), K, s.ground)}) {
      REQUIRE(found.people.size() == 1);
      CHECK(test::mask_accuracy(s.person, found.people[0].mask) > 0.7);
      CHECK(found.people[0].score >= 0.6f);
      CHECK(found.people[0].method == DetectionMethod::single_image);
    }
  }
  // The room alone (table, chairs, cupboard, sofa): no head candidate passes.
  const auto e = shot(false);
  CHECK(detector(e.depth.view(), K, e.ground).people.empty());
  CHECK(both(e.depth.view(), K, e.ground).people.empty());

  // A person-sized box and a pole with a ball on top, verified directly as
  // blobs: their tops are not a head on shoulders.
  const auto [r, ground] = box_and_pole();
  for (int label : {100, 101}) {
    const Mask m = r.mask(label);
    REQUIRE(std::count(m.pixels().begin(), m.pixels().end(), 255) > 150);
    const auto verdict = verify_blob_with(verifier(), r.depth.view(), K, ground, m.view());
    CHECK_MESSAGE(!verdict.ok, "label " << label << " score " << verdict.score);
  }
  // The person's own silhouette as a blob passes.
  const auto s = shot(true);
  CHECK(verify_blob_with(verifier(), s.depth.view(), K, s.ground, s.person.view()).ok);
  // the plain geometric blob test agrees with the geometric policy on all three blobs
  const auto geometric = verify_blob(s.depth.view(), K, s.ground, s.person.view());
  CHECK(geometric.ok == verify_blob_with(GeometricHeadVerifier{}, s.depth.view(), K, s.ground, s.person.view()).ok);
  for (int label : {100, 101})
    CHECK(verify_blob(r.depth.view(), K, ground, r.mask(label).view()).ok ==
          verify_blob_with(GeometricHeadVerifier{}, r.depth.view(), K, ground, r.mask(label).view()).ok);
}

TEST_CASE("LINEMOD verifier: the template cache") {
  const auto dir = test::temp_dir("linemod-cache");
  const auto path = dir / "templates.yml.gz";
  verifier().save(path);
  const auto loaded = LinemodVerifier::load(path, small_set_match());
  CHECK(loaded.size() == verifier().size());
  CHECK(loaded.key() == small_set().key());
  const auto K = Intrinsics::kinect_qvga();
  const auto s = shot(true);
  const auto head = blob_head(s.depth.view(), K, s.ground, s.person.view());
  REQUIRE(head);
  const auto a = verifier().best_match(s.depth.view(), K, s.person.view(), *head);
  const auto b = loaded.best_match(s.depth.view(), K, s.person.view(), *head);
  CHECK(a.similarity == doctest::Approx(b.similarity));
  CHECK(a.template_id == b.template_id);
  CHECK(a.similarity >= 85.0f);
  CHECK(a.iou == doctest::Approx(b.iou));
  CHECK(a.iou >= 0.6f);

  bool rebuilt = true;
  (void)LinemodVerifier::load_or_build(path, small_set(), {}, {}, &rebuilt);
  CHECK_FALSE(rebuilt);  // same options: read from the cache
  // Another option set does not reuse it.
  auto other = small_set();
  other.rolls_deg = {5};
  other.poses = {TemplatePose::stand};
  const auto rb = LinemodVerifier::load_or_build(dir / "other.yml.gz", other, {}, {}, &rebuilt);
  CHECK(rebuilt);
  CHECK(rb.size() == 16);
  (void)LinemodVerifier::load_or_build(dir / "other.yml.gz", small_set(), {}, {}, &rebuilt);
  CHECK(rebuilt);

  // Damaged and foreign files: a clear FileError from load, a rebuild from load_or_build.
  const auto junk = dir / "junk.yml";
  { std::ofstream(junk) << "%YAML:1.0\nfoo: [1, 2\n"; }
  CHECK_THROWS_AS((void)LinemodVerifier::load(junk), FileError);
  const auto foreign = dir / "foreign.yml";
  { std::ofstream(foreign) << "%YAML:1.0\n---\nhamon_linemod_version: 99\n"; }
  CHECK_THROWS_WITH_AS((void)LinemodVerifier::load(foreign), doctest::Contains("version 99"), FileError);
  CHECK_THROWS_AS((void)LinemodVerifier::load(dir / "missing.yml.gz"), FileError);
  { std::ofstream(path, std::ios::binary | std::ios::trunc) << "\x1f\x8b garbage"; }
  CHECK_THROWS_AS((void)LinemodVerifier::load(path), FileError);
  const auto again = LinemodVerifier::load_or_build(path, small_set(), {}, {}, &rebuilt);
  CHECK(rebuilt);
  CHECK(again.size() == 32);
  CHECK(LinemodVerifier::load(path).size() == 32);
}

TEST_CASE("LINEMOD verifier: corrupted template caches are FileErrors, never a crash") {
  const auto dir = test::temp_dir("linemod-corrupt");
  const auto path = dir / "templates.yml";  // uncompressed: the changes hit the YAML text
  verifier().save(path);
  REQUIRE(LinemodVerifier::load(path).size() == verifier().size());
  const auto n = test::check_corruptions(path, [](const auto& p) { (void)LinemodVerifier::load(p); }, 48, 160);
  CHECK(n.truncated_loaded <= 1);  // the cut of the final newline
  CHECK(n.changed > n.changed_loaded);
}

namespace {
// A side policy that accepts everything and counts how often it was asked.
struct CountingYes {
  int* calls;
  HeadVerdict operator()(DepthViewMm, const Intrinsics&, const GroundPlane&, MaskView, const HeadCandidate&) const {
    ++*calls;
    return {true, 0.5f};
  }
};
}  // namespace

TEST_CASE("GeometricOrSideView: the templates judge the side views the geometric test cannot") {
  const auto K = Intrinsics::kinect_qvga();
  LinemodVerifier loose = verifier();
  LinemodMatchOptions lm;
  lm.threshold = 80;
  lm.min_iou = 0.4f;
  loose.set_match_options(lm);
  const GeometricOrSideView<LinemodVerifier> policy{{}, loose};
  // Walking across the view: in profile the shoulders are hardly wider than
  // the head across the line of sight.
  const auto side = walker_across();
  const auto hs = verify_blob(side.depth.view(), K, side.ground, side.person.view());
  REQUIRE(hs.sizes_ok);
  REQUIRE_FALSE(hs.ok);
  CHECK(verify_blob_with(policy, side.depth.view(), K, side.ground, side.person.view()).ok);
  const BasicSingleImageDetector<GeometricOrSideView<LinemodVerifier>> detector({}, policy);
  const auto found = detector(side.depth.view(), K, side.ground);
  REQUIRE(found.people.size() == 1);
  CHECK(test::mask_accuracy(side.person, found.people[0].mask) > 0.7);
  CHECK(SingleImageDetector{}(side.depth.view(), K, side.ground).people.empty());  // the geometric test alone misses it

  // The side policy is asked only when nothing but the widening failed.
  int calls = 0;
  const GeometricOrSideView<CountingYes> counting{{}, {&calls}};
  const auto front = shot(true);
  REQUIRE(verify_blob(front.depth.view(), K, front.ground, front.person.view()).ok);
  CHECK(verify_blob_with(counting, front.depth.view(), K, front.ground, front.person.view()).ok);
  CHECK(calls == 0);
  CHECK(verify_blob_with(counting, side.depth.view(), K, side.ground, side.person.view()).ok);
  CHECK(calls == 1);
  // A person-sized box and a pole with a ball on top: rejected.
  const auto [r, ground] = box_and_pole();
  for (int label : {100, 101}) CHECK_FALSE(verify_blob_with(policy, r.depth.view(), K, ground, r.mask(label).view()).ok);

  // A narrow box on a slightly wider one (a cupboard's corner from the
  // robot): the plain test takes it, since its "shoulders" are 1.15-1.5 times
  // its "head"; the policy is not sure there and asks the side verifier.
  test::Scene sc;
  sc.add_box({2.9f, -0.10f, 1.45f}, {3.1f, 0.10f, 1.72f}, 100);
  sc.add_box({2.9f, -0.13f, 0.0f}, {3.1f, 0.13f, 1.45f}, 100);
  const auto cam = test::robot_camera(1.3f, 0.25f);
  const auto steps = sc.render(test::K, cam, 1.5f);
  const auto g = GroundPlane::from_world_pose(cam);
  const Mask sm = steps.mask(100);
  const auto plain = verify_blob(steps.depth.view(), K, g, sm.view());
  REQUIRE(plain.ok);
  CHECK(plain.shoulder_width_m < 1.5f * plain.head_width_m);
  calls = 0;
  CHECK(verify_blob_with(counting, steps.depth.view(), K, g, sm.view()).ok);
  CHECK(calls == 1);
  CHECK_FALSE(verify_blob_with(policy, steps.depth.view(), K, g, sm.view()).ok);
  // With sure_widening at the plain test's minimum, the plain test decides (the former policy).
  const GeometricOrSideView<CountingYes> former{{}, {&calls}, HeadShoulderOptions{}.min_widening};
  calls = 0;
  CHECK(verify_blob_with(former, steps.depth.view(), K, g, sm.view()).ok);
  CHECK(calls == 0);

  // A thin person's profile: a 0.16 m "chest" under a 0.13 m "head", narrower
  // than a frontal shoulder width. The plain test's sizes fail; the policy
  // still asks the side verifier (side_min_shoulder_w_m), unless that
  // minimum is the frontal one.
  test::Scene thin;
  thin.add_box({2.9f, -0.065f, 1.52f}, {3.05f, 0.065f, 1.72f}, 100);
  thin.add_box({2.9f, -0.08f, 0.0f}, {3.08f, 0.08f, 1.52f}, 100);
  const auto thin_steps = thin.render(test::K, cam, 1.5f);
  const Mask tm = thin_steps.mask(100);
  const auto thin_plain = verify_blob(thin_steps.depth.view(), K, g, tm.view());
  CHECK_FALSE(thin_plain.sizes_ok);
  CHECK(thin_plain.shoulder_width_m < HeadShoulderOptions{}.min_shoulder_w_m);
  CHECK(thin_plain.shoulder_width_m > 0.12f);
  calls = 0;
  CHECK(verify_blob_with(counting, thin_steps.depth.view(), K, g, tm.view()).ok);
  CHECK(calls == 1);
  GeometricOrSideView<CountingYes> frontal_only{{}, {&calls}};
  frontal_only.side_min_shoulder_w_m = HeadShoulderOptions{}.min_shoulder_w_m;
  calls = 0;
  CHECK_FALSE(verify_blob_with(frontal_only, thin_steps.depth.view(), K, g, tm.view()).ok);
  CHECK(calls == 0);
}

TEST_CASE("GeometricOrSideView: a strip of a cupboard that a nearer person cuts out is not handed to the side verifier") {
  // eval-detect's walking case: a person walking in front of a tall cupboard
  // leaves strips of it visible on either side, 1.9 m high and a head's width
  // across, with flat tops that the side-view templates took for heads.
  const auto K = Intrinsics::kinect_qvga();
  const auto cam = test::robot_camera(1.3f, 0.15f);
  const auto g = GroundPlane::from_world_pose(cam);
  test::Scene alone;  // the strip with nothing in front of it
  alone.add_box({4.4f, -0.42f, 0.0f}, {4.8f, -0.18f, 1.9f}, 100);
  test::Scene cut;  // a wider cupboard, and a person 2.4 m away hiding all of it but that strip
  cut.add_box({4.4f, -0.42f, 0.0f}, {4.8f, 0.4f, 1.9f}, 100);
  cut.add_box({2.4f, -0.1f, 0.0f}, {2.6f, 0.3f, 1.76f}, 200);
  const auto ra = alone.render(K, cam, 1.5f), rc = cut.render(K, cam, 1.5f);
  const Mask ma = ra.mask(100), mc = rc.mask(100);
  const auto head_a = blob_head(ra.depth.view(), K, g, ma.view());
  const auto head_c = blob_head(rc.depth.view(), K, g, mc.view());
  REQUIRE(head_a);
  REQUIRE(head_c);
  CHECK(occluded_outline_share(ra.depth.view(), K, g, ma.view(), head_a->head_ground.z()) == 0.f);
  CHECK(occluded_outline_share(rc.depth.view(), K, g, mc.view(), head_c->head_ground.z()) > 0.9f);
  CHECK(occluded_outline_share(rc.depth.view(), K, g, Mask(K.width, K.height, 0).view(), 1.9f) == 0.f);  // no head rows

  int calls = 0;
  const GeometricOrSideView<CountingYes> counting{{}, {&calls}};
  CHECK(verify_blob_with(counting, ra.depth.view(), K, g, ma.view()).ok);  // free outline: the side verifier decides
  CHECK(calls == 1);
  calls = 0;
  CHECK_FALSE(verify_blob_with(counting, rc.depth.view(), K, g, mc.view()).ok);
  CHECK(calls == 0);
  GeometricOrSideView<CountingYes> off{{}, {&calls}};
  off.side_max_occluded_share = 1.f;  // the check off: the cut strip reaches the side verifier too
  CHECK(verify_blob_with(off, rc.depth.view(), K, g, mc.view()).ok);
  CHECK(calls == 1);

  // A person in profile before the room: outlined by what lies behind.
  const auto side = walker_across();
  const auto h = blob_head(side.depth.view(), K, side.ground, side.person.view());
  REQUIRE(h);
  CHECK(occluded_outline_share(side.depth.view(), K, side.ground, side.person.view(), h->head_ground.z()) < 0.2f);
}

TEST_CASE("large planes: a horizontal band cut from the wall and the person before it is no plane") {
  // A standing person before the living room's wall: within the noise band,
  // a horizontal plane at shoulder height takes a band of the wall and of the
  // person, which cut the head off the body before the segmentation. A band
  // fills the accept band evenly (PlaneOptions::max_rms_sigmas); a floor or a
  // table top scatters like the noise.
  PlaneOptions loose;  // without the band test: what the detector had before
  loose.max_rms_sigmas = 100;
  int frames_cut = 0, floor_found = 0, loose_cut = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const auto s = shot(true, 2.7, 0.1, 1.87, render::make_living_room(), seed);
    auto body_pixels_in = [&](const Mask& planes) {
      std::size_t n = 0;
      for (int v = 0; v < planes.height(); ++v)
        for (int u = 0; u < planes.width(); ++u)
          if (planes(u, v) && s.person(u, v)) {
            // the feet stand on the floor plane: only the body above the knees counts
            const Eigen::Vector3f g = s.ground.ground_T_camera() * test::K.back_project<float>(float(u), float(v), 0.001f * s.depth(u, v));
            n += g.z() > 0.5f;
          }
      return n;
    };
    loose_cut += body_pixels_in(large_planes(s.depth.view(), test::K, s.ground.normal, loose)) > 20;
    const Mask planes = large_planes(s.depth.view(), test::K, s.ground.normal);
    const std::size_t on_person = body_pixels_in(planes);
    std::size_t floor = 0;
    for (int v = 0; v < planes.height(); ++v)
      for (int u = 0; u < planes.width(); ++u) {
        if (!planes(u, v)) continue;
        floor += v > planes.height() * 3 / 4 && !s.person(u, v);
      }
    frames_cut += on_person > 20;
    floor_found += floor > 2000;
  }
  CHECK(loose_cut >= 2);  // the scene shows the band
  CHECK(frames_cut == 0);
  CHECK(floor_found == 8);  // the floor before the robot is still a plane
  PlaneOptions bad;
  bad.max_rms_sigmas = 0;
  CHECK_THROWS_AS(bad.validate(), ConfigError);
}
