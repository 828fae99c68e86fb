#include <doctest/doctest.h>

#include <hamon/detect/fallen_person.hpp>
#include <hamon/detect/single_image_detector.hpp>

#include "scene.hpp"

using namespace hamon;
using namespace hamon::detect;
using test::Scene;

namespace {
using test::K;
}

TEST_CASE("ground plane from the camera pose and by RANSAC") {
  const auto cam = test::robot_camera(1.3f, 0.2f, 0.3f);
  const auto g = GroundPlane::from_world_pose(cam);
  const auto g2 = GroundPlane::from_camera(1.3f, 0.2f);
  CHECK((g.normal - g2.normal).norm() < 1e-5f);  // yaw does not change the floor in the camera frame
  CHECK(g.offset == doctest::Approx(1.3f));
  // A floor point 3 m ahead is at height 0 and maps to ground z = 0.
  const Eigen::Vector3f floor_w(3 * std::cos(0.3f), 3 * std::sin(0.3f), 0.0f);
  const Eigen::Vector3f floor_c = cam.inverse() * floor_w;
  CHECK(std::abs(g.height(floor_c)) < 1e-5f);
  CHECK(std::abs((g.ground_T_camera() * floor_c).z()) < 1e-5f);
  CHECK((g.ground_T_camera() * Eigen::Vector3f::Zero()).z() == doctest::Approx(1.3f));

  Scene s;
  s.add_box({2.0f, -0.5f, 0.0f}, {2.8f, 0.5f, 0.75f});
  const auto r = s.render(K, cam, 1.5f);
  const auto pc = back_project(r.depth.view(), K);
  GroundPlane prior = GroundPlane::from_camera(1.2f, 0.1f);  // a rough prior
  const auto fit = fit_ground_plane(pc.points, prior);
  REQUIRE(fit.has_value());
  CHECK(fit->normal.dot(g.normal) > 0.999f);
  CHECK(fit->offset == doctest::Approx(1.3f).epsilon(0.02));
  // No floor in view: a camera looking up at the wall only.
  Scene wall_only;
  wall_only.floor = false;
  const auto up = wall_only.render(K, test::robot_camera(1.3f, -0.3f));
  CHECK_FALSE(fit_ground_plane(back_project(up.depth.view(), K).points, prior).has_value());
  GroundFitOptions bad;
  bad.iterations = 0;
  CHECK_THROWS_AS(fit_ground_plane(pc.points, prior, bad), ConfigError);
}

TEST_CASE("connected components with a link predicate") {
  const int W = 6, H = 3;
  const int grid[H][W] = {{1, 1, 0, 2, 2, 2}, {1, 1, 0, 2, 0, 0}, {0, 0, 0, 0, 0, 3}};
  auto c = label_components(
      W, H, [&](int u, int v) { return grid[v][u] != 0; },
      [&](int a, int b, int x, int y) { return grid[b][a] == grid[y][x]; }, 2);
  REQUIRE(c.list.size() == 2);  // the single pixel of 3 is below min_area
  CHECK(c.list[0].area == 4);
  CHECK(c.list[1].area == 4);
  CHECK(c.labels(5, 2) == 0);
  CHECK(c.labels(0, 0) != c.labels(3, 0));
  CHECK(c.list[1].u_max == 5);
}

TEST_CASE("single-image detector: a standing person among furniture") {
  Scene s;
  s.add_standing(3.0f, 0.3f, 2.5f, 1);
  s.add_box({3.5f, -1.6f, 0.0f}, {4.0f, -0.8f, 1.9f}, 100);  // a tall cupboard
  s.add_box({2.2f, 0.9f, 0.0f}, {3.0f, 1.6f, 0.75f}, 101);   // a table
  const auto cam = test::robot_camera();
  const auto r = s.render(K, cam, 1.5f);
  const auto ground = GroundPlane::from_world_pose(cam);

  HeadDetector heads;
  const auto det = heads(r.depth.view(), K, ground);
  REQUIRE_FALSE(det.candidates.empty());
  bool near_head = false;
  for (const auto& c : det.candidates) {
    const Eigen::Vector3f w = cam * c.head_camera;
    near_head |= (w - Eigen::Vector3f(3.0f, 0.3f, 1.74f)).norm() < 0.12f;
  }
  CHECK(near_head);

  SingleImageDetector detector;
  const auto res = detector(r.depth.view(), K, ground);
  CHECK(res.status == DetectStatus::ok);
  REQUIRE(res.people.size() == 1);
  const auto& p = res.people[0];
  CHECK(p.kind == BlobKind::upright);
  CHECK(p.geometry.top_m == doctest::Approx(1.745f).epsilon(0.03));
  CHECK(test::mask_accuracy(r.mask(1), p.mask) > 0.85);
}

TEST_CASE("single-image detector: still, sitting, two people, and next to a cupboard") {
  const auto cam = test::robot_camera(1.25f, 0.2f);
  const auto ground = GroundPlane::from_world_pose(cam);
  SingleImageDetector detector;
  SUBCASE("sitting at a table") {
    Scene s;
    s.add_sitting(2.8f, 0.2f, -1.2f, 1);
    s.add_box({2.4f, 0.5f, 0.0f}, {3.2f, 1.3f, 0.74f}, 101);
    const auto r = s.render(K, cam, 1.5f);
    const auto res = detector(r.depth.view(), K, ground);
    REQUIRE(res.people.size() == 1);
    // The seat the person sits on touches the thighs and joins the mask (a
    // known limit of geometric segmentation, see docs/detect.md).
    CHECK(test::mask_accuracy(r.mask(1), res.people[0].mask) > 0.65);
  }
  SUBCASE("two people") {
    Scene s;
    s.add_standing(3.0f, -0.6f, 3.0f, 1);
    s.add_standing(3.6f, 0.7f, 2.0f, 2, 0.92f);
    const auto r = s.render(K, cam, 1.5f);
    const auto res = detector(r.depth.view(), K, ground);
    REQUIRE(res.people.size() == 2);
    double best1 = 0, best2 = 0;
    for (const auto& p : res.people) {
      best1 = std::max(best1, test::mask_accuracy(r.mask(1), p.mask));
      best2 = std::max(best2, test::mask_accuracy(r.mask(2), p.mask));
    }
    CHECK(best1 > 0.85);
    CHECK(best2 > 0.85);
  }
  SUBCASE("beside a tall cupboard: the mask stays on the person") {
    // The occupancy peak is the cupboard's; the height peak finds the head.
    // (Touching the cupboard level with its front is the seed's failure case
    // "next to a tall object"; docs/detect.md reports it separately.)
    Scene s;
    s.add_standing(3.0f, 0.0f, 3.14f, 1);
    s.add_box({2.85f, 0.38f, 0.0f}, {3.5f, 1.2f, 2.0f}, 100);  // 10 cm from the arm
    const auto r = s.render(K, cam, 1.5f);
    const auto res = detector(r.depth.view(), K, ground);
    REQUIRE(res.people.size() == 1);
    const Eigen::Vector3f head_w = cam * res.people[0].head_camera;
    CHECK((head_w - Eigen::Vector3f(3.0f, 0.0f, 1.745f)).norm() < 0.15f);
    CHECK(test::mask_accuracy(r.mask(1), res.people[0].mask) > 0.8);
  }
  SUBCASE("sitting: the seat is a horizontal plane and stays out") {
    Scene s;
    s.add_sitting(2.8f, 0.2f, -1.2f, 1);
    const auto r = s.render(K, cam, 1.5f);
    SingleImageOptions no_planes;
    no_planes.remove_planes = false;
    const auto with = detector(r.depth.view(), K, ground), without = SingleImageDetector(no_planes)(r.depth.view(), K, ground);
    REQUIRE(with.people.size() == 1);
    REQUIRE(without.people.size() == 1);
    CHECK(test::mask_accuracy(r.mask(1), with.people[0].mask) > test::mask_accuracy(r.mask(1), without.people[0].mask));
  }
  SUBCASE("an empty room with furniture gives no detection") {
    Scene s;
    s.add_box({3.5f, -1.6f, 0.0f}, {4.0f, -0.8f, 1.9f}, 100);
    s.add_box({2.2f, 0.0f, 0.0f}, {3.0f, 1.0f, 0.75f}, 101);
    s.add_capsule({3.0f, -0.5f, 0.0f}, {3.0f, -0.5f, 1.6f}, 0.03f, 102);  // a floor lamp's pole
    s.add_sphere({3.0f, -0.5f, 1.65f}, 0.15f, 102);                      // and its shade
    s.add_box({4.0f, 1.0f, 0.0f}, {4.3f, 1.6f, 1.1f}, 103);              // a chair-high box
    const auto r = s.render(K, cam, 1.5f);
    const auto res = detector(r.depth.view(), K, ground);
    CHECK(res.people.empty());
  }
}

TEST_CASE("head-and-shoulders test: a person cut by the image border") {
  // A seated person at the left edge of the view, the head's centre 4 cm
  // outside it: the visible head slab is narrower than any whole head.
  const auto cam = test::robot_camera(1.25f, 0.2f);
  const auto ground = GroundPlane::from_world_pose(cam);
  const Transformf c_T_w = cam.inverse();
  float y = 1.0f;  // world +y is the image's left
  while (K.project<float>(c_T_w * Eigen::Vector3f(2.8f, y - 0.04f, 1.22f)).x() > 0.5f) y += 0.005f;
  Scene s;
  s.add_sitting(2.8f, y, -1.2f, 1);
  const auto r = s.render(K, cam, 1.5f);
  const Mask m = r.mask(1);
  REQUIRE(std::count(m.pixels().begin(), m.pixels().end(), 255) > 300);
  const auto cut = verify_blob(r.depth.view(), K, ground, m.view());
  CHECK(cut.head_truncated);
  MESSAGE("head " << cut.head_width_m << " m, shoulders " << cut.shoulder_width_m << " m at the border");
  CHECK(cut.head_width_m < 0.09f);  // under the whole-head minimum
  CHECK(cut.ok);
  HeadShoulderOptions no_border;
  no_border.border_px = 0;
  const auto strict = verify_blob(r.depth.view(), K, ground, m.view(), no_border);
  CHECK_FALSE(strict.head_truncated);
  CHECK_FALSE(strict.ok);
  // The same person in full view is not marked, and passes either way.
  Scene whole;
  whole.add_sitting(2.8f, 0.2f, -1.2f, 1);
  const auto rw = whole.render(K, cam, 1.5f);
  const auto full = verify_blob(rw.depth.view(), K, ground, rw.mask(1).view(), no_border);
  CHECK(full.ok);
  CHECK_FALSE(verify_blob(rw.depth.view(), K, ground, rw.mask(1).view()).head_truncated);
  // A pole with a ball at the border is still too narrow below the ball.
  Scene pole;
  pole.add_capsule({3.0f, y + 0.05f, 0.0f}, {3.0f, y + 0.05f, 1.5f}, 0.03f, 102);
  pole.add_sphere({3.0f, y + 0.05f, 1.6f}, 0.11f, 102);
  const auto rp = pole.render(K, cam, 1.5f);
  CHECK_FALSE(verify_blob(rp.depth.view(), K, ground, rp.mask(102).view()).ok);
}

TEST_CASE("single-image detector: bad input gives a status") {
  SingleImageDetector detector;
  DepthImageMm empty(K.width, K.height, 0);
  CHECK(detector(empty.view(), K, GroundPlane{}).status == DetectStatus::no_depth);
  DepthImageMm small(10, 10, 1000);
  CHECK_THROWS_AS((void)detector(small.view(), K, GroundPlane{}), AssertionError);
  HeadDetectorOptions bad;
  bad.cell_m = 0;
  CHECK_THROWS_AS(HeadDetector{bad}, ConfigError);
}

TEST_CASE("fallen person: a person lying on the floor is a fall, a box is not") {
  const auto cam = test::robot_camera(1.3f, 0.35f);
  const auto ground = GroundPlane::from_world_pose(cam);
  Scene s;
  s.add_lying(2.6f, 0.0f, 0.4f, 1);
  s.add_box({2.3f, 1.0f, 0.0f}, {3.5f, 1.45f, 0.3f}, 100);  // a body-sized box lying on the floor
  const auto r = s.render(K, cam, 1.5f);
  // Both blobs as a background removal would give them.
  DetectResult blobs;
  for (int label : {1, 100}) {
    PersonDetection p;
    p.mask = r.mask(label);
    p.geometry = measure_blob(r.depth.view(), K, p.mask.view(), ground);
    p.kind = classify_blob(p.geometry);
    blobs.people.push_back(p);
  }
  CHECK(blobs.people[0].kind == BlobKind::lying);
  CHECK(blobs.people[1].kind == BlobKind::lying);  // the box has a person's size...
  FallenPersonDetector falls;
  const auto f = falls(blobs, r.depth.view(), K, ground);
  REQUIRE(f.size() == 1);  // ...but not a person's shape
  CHECK((f[0].position_ground.head<2>() - Eigen::Vector2f(2.6f, 0.0f)).norm() < 0.4f);
  // A hook (e.g. identification) can confirm what the shape test rejects.
  FallenPersonDetector with_hook({}, [](const PersonDetection& p) { return p.geometry.major_m > 1.0f; });
  CHECK(with_hook(blobs, r.depth.view(), K, ground).size() == 2);
}
