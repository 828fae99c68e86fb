#include <doctest/doctest.h>

#include <hamon/core.hpp>
#include <sstream>

using namespace hamon;

TEST_CASE("intrinsics: presets, scaling and validation") {
  const auto vga = Intrinsics::kinect_vga();
  const auto qvga = Intrinsics::kinect_qvga();
  CHECK(qvga.width == 320);
  CHECK(qvga.height == 240);
  CHECK(qvga.fx == doctest::Approx(262.5));
  CHECK(qvga.cx == doctest::Approx(159.5));  // pixel centres stay consistent when halving
  vga.validate();
  Intrinsics bad = vga;
  bad.fx = 0;
  CHECK_THROWS_AS(bad.validate(), ConfigError);
  bad = vga;
  bad.height = -1;
  CHECK_THROWS_WITH_AS(bad.validate(), doctest::Contains("height"), ConfigError);
}

TEST_CASE("intrinsics: projection inverts back-projection") {
  const auto K = Intrinsics::xtion_vga();
  for (double u : {0.0, 100.5, 639.0})
    for (double v : {0.0, 240.0, 479.0}) {
      const Eigen::Vector3d p = K.back_project(u, v, 2.5);
      CHECK(p.z() == doctest::Approx(2.5));
      const Eigen::Vector2d uv = K.project(p);
      CHECK(uv.x() == doctest::Approx(u));
      CHECK(uv.y() == doctest::Approx(v));
    }
}

TEST_CASE("image views share pixels and map to Eigen without copies") {
  Image<std::uint16_t> img(4, 3, 7);
  img(2, 1) = 1000;
  auto view = img.view();
  CHECK(view(2, 1) == 1000);
  auto m = view.eigen();
  CHECK(m.rows() == 3);
  CHECK(m.cols() == 4);
  CHECK(m(1, 2) == 1000);
  m(0, 0) = 5;
  CHECK(img(0, 0) == 5);  // same memory
  // a strided sub-view of the right half
  ImageView<std::uint16_t> half(img.data() + 2, 2, 3, 4);
  CHECK(half(0, 1) == 1000);
  CHECK(half.eigen()(1, 0) == 1000);
  CHECK_THROWS_AS((void)half.at(2, 0), AssertionError);
  CHECK_THROWS_AS(ImageView<std::uint16_t>(img.data(), 5, 3, 4), AssertionError);
}

TEST_CASE("back-projection: plane, mask, stride and no-reading pixels") {
  const auto K = Intrinsics::kinect_qvga();
  DepthImageMm depth(K.width, K.height, 2000);
  depth(10, 10) = 0;  // no reading
  auto pc = back_project(depth.view(), K);
  CHECK(pc.points.cols() == K.width * K.height - 1);
  CHECK(pc.points.row(2).minCoeff() == doctest::Approx(2.0f));
  CHECK(pc.points.row(2).maxCoeff() == doctest::Approx(2.0f));
  // the principal point lies on the optical axis
  const int centre = 120 * K.width + 160;
  const auto it = std::find(pc.pixels.begin(), pc.pixels.end(), centre);
  REQUIRE(it != pc.pixels.end());
  const auto col = pc.points.col(it - pc.pixels.begin());
  CHECK(col.x() == doctest::Approx((160 - 159.5) * 2.0 / 262.5));

  Mask mask(K.width, K.height, 0);
  for (int v = 100; v < 110; ++v)
    for (int u = 50; u < 60; ++u) mask(u, v) = 255;
  auto masked = back_project(depth.view(), K, mask.view());
  CHECK(masked.points.cols() == 100);

  BackProjectOptions opt;
  opt.stride = 2;
  auto strided = back_project(depth.view(), K, {}, opt);
  CHECK(strided.points.cols() == (K.width / 2) * (K.height / 2) - 1);  // (10, 10) has no reading
  opt.stride = 0;
  CHECK_THROWS_AS(back_project(depth.view(), K, {}, opt), ConfigError);

  DepthImageM metres(K.width, K.height, std::nanf(""));
  metres(3, 4) = 1.5f;
  auto pm = back_project<double>(metres.view(), K);
  CHECK(pm.points.cols() == 1);  // NaN is no reading
  CHECK(pm.pixels[0] == 4 * K.width + 3);

  DepthImageMm wrong(10, 10, 1000);
  CHECK_THROWS_AS(back_project(wrong.view(), K), AssertionError);
}

TEST_CASE("projection of clouds") {
  const auto K = Intrinsics::kinect_vga();
  Cloudf pts(3, 2);
  pts << 0, 1, 0, 0, 1, -1;
  auto uv = project(pts, K);
  CHECK(uv(0, 0) == doctest::Approx(319.5f));
  CHECK(std::isnan(uv(0, 1)));
}

TEST_CASE("skeleton: names, bones, mirror and errors") {
  CHECK(kJointNames.size() == 15);
  CHECK(joint_name(Joint::head) == "head");
  CHECK(joint_name(Joint::right_foot) == "right_foot");
  CHECK(mirror(Joint::left_elbow) == Joint::right_elbow);
  CHECK(mirror(Joint::right_knee) == Joint::left_knee);
  CHECK(mirror(Joint::torso) == Joint::torso);
  // every joint but the torso is the child of exactly one bone
  std::array<int, 15> parents{};
  for (auto [p, c] : kBones) ++parents[index(c)];
  for (std::size_t i = 0; i < 15; ++i) CHECK(parents[i] == (i == index(Joint::torso) ? 0 : 1));

  Skeleton a, b;
  CHECK(a.known_count() == 0);
  CHECK(std::isnan(mean_joint_error(a, b)));
  a[Joint::head] = {0, 0, 1};
  a.confidence_of(Joint::head) = 1;
  b[Joint::head] = {0, 0.1f, 1};
  b.confidence_of(Joint::head) = 1;
  CHECK(mean_joint_error(a, b) == doctest::Approx(0.1f));
  a[Joint::head].x() = std::nanf("");
  CHECK_FALSE(a.known(Joint::head));
}

TEST_CASE("rigid transforms compose and invert") {
  Rng rng(3);
  for (int k = 0; k < 20; ++k) {
    Eigen::Quaterniond q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    Transformd a_T_b(q, Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()));
    Eigen::Quaterniond q2(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    Transformd b_T_c(q2, Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()));
    const Eigen::Vector3d p(rng.normal(), rng.normal(), rng.normal());
    CHECK(((a_T_b * b_T_c) * p - a_T_b * (b_T_c * p)).norm() < 1e-12);
    CHECK((a_T_b.inverse() * (a_T_b * p) - p).norm() < 1e-12);
    CHECK((a_T_b.matrix() * p.homogeneous() - (a_T_b * p).homogeneous()).norm() < 1e-12);
    CHECK((Transformd::from_matrix(a_T_b.matrix()) * p - a_T_b * p).norm() < 1e-12);
  }
}

TEST_CASE("rng: deterministic for a seed, sane moments") {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform();
    CHECK(x == b.uniform());
    differs |= x != c.uniform();
    CHECK(x >= 0.0);
    CHECK(x < 1.0);
  }
  CHECK(differs);
  Rng r(7);
  double sum = 0, sq = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double z = r.normal();
    sum += z;
    sq += z * z;
  }
  CHECK(std::abs(sum / n) < 0.03);
  CHECK(std::abs(sq / n - 1.0) < 0.05);
  for (int i = 0; i < 1000; ++i) {
    const auto k = r.uniform_int(-3, 3);
    CHECK(k >= -3);
    CHECK(k <= 3);
  }
}

TEST_CASE("assertions throw in tests and carry the message") {
  CHECK_THROWS_WITH_AS(HAMON_ASSERT(1 + 1 == 3, "arithmetic " << 42), doctest::Contains("arithmetic 42"),
                       AssertionError);
}

TEST_CASE("progress bar reports to a non-terminal stream by deciles") {
  std::FILE* f = std::tmpfile();
  REQUIRE(f);
  TerminalProgressBar bar(f);
  Progress p = std::ref(bar);
  for (std::size_t i = 0; i <= 100; ++i) report(p, i, 100, "training");
  std::rewind(f);
  char buf[4096] = {};
  const auto n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  const std::string out(buf, n);
  CHECK(out.find("training: 100/100 (100%)") != std::string::npos);
  CHECK(std::count(out.begin(), out.end(), '\n') <= 12);
  report(Progress{}, 1, 2, "nobody listens");  // an empty callback is fine
}
