#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <hamon/core.hpp>
#include <limits>
#include <numbers>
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

  // A padded image: every point projects to the same pixel shifted by the margin.
  const auto big = qvga.padded(16);
  CHECK(big.width == 352);
  CHECK(big.height == 272);
  const Eigen::Vector3f p(0.4f, -0.3f, 2.0f);
  CHECK((big.project(p) - qvga.project(p) - Eigen::Vector2f(16, 16)).norm() < 1e-4f);
  CHECK(qvga.padded(16).padded(-16) == qvga);
}

TEST_CASE("round_to_pixel: std::lround's results without the library call") {
  Rng rng(5);
  int differ = 0;
  for (int k = 0; k < 200000; ++k) {
    const double x = rng.uniform(-2000.0, 2000.0);
    const float f = float(x);
    differ += round_to_pixel(x) != std::lround(x);
    differ += round_to_pixel(f) != std::lround(f);
  }
  CHECK(differ == 0);
  for (float h : {0.5f, 1.5f, 2.5f, -0.5f, -1.5f, -2.5f, 0.49999997f, -0.49999997f, 1e7f + 0.5f, 0.f, -0.f})
    CHECK(round_to_pixel(h) == std::lround(h));
  for (double h : {0.5, -0.5, 0.49999999999999994, 319.5, -319.5, 4503599627370495.0 / 8388608.0})
    CHECK(round_to_pixel(h) == std::lround(h));
  CHECK(round_to_pixel(std::numeric_limits<float>::quiet_NaN()) == -536870912);
  CHECK(round_to_pixel(std::numeric_limits<double>::infinity()) == 536870912);
  CHECK(round_to_pixel(-1e30f) == -536870912);
  CHECK(round_to_pixel(1e30) == 536870912);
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

TEST_CASE("rotation_between: FromTwoVectors' rotation, and a half turn for opposite directions") {
  Rng rng(5);
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d a(rng.normal(), rng.normal(), rng.normal()), b(rng.normal(), rng.normal(), rng.normal());
    const Eigen::Quaterniond q = rotation_between(a, b);
    CHECK(std::abs(q.norm() - 1) < 1e-12);
    CHECK((q * a.normalized() - b.normalized()).norm() < 1e-12);
    CHECK(q.angularDistance(Eigen::Quaterniond::FromTwoVectors(a, b)) < 1e-9);
    const Eigen::Quaternionf qf = rotation_between(a.cast<float>(), b.cast<float>());
    CHECK((qf * a.cast<float>().normalized() - b.cast<float>().normalized()).norm() < 1e-5f);
  }
  // The shortest arc: the axis is perpendicular to both directions.
  const Eigen::Quaterniond q = rotation_between(Eigen::Vector3d::UnitX(), Eigen::Vector3d(1, 1, 0));
  CHECK(std::abs(Eigen::AngleAxisd(q).angle() - std::numbers::pi / 4) < 1e-12);
  CHECK(std::abs(std::abs(Eigen::AngleAxisd(q).axis().z()) - 1) < 1e-12);
  for (const Eigen::Vector3d& a : {Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(1, -2, 0.5), Eigen::Vector3d(-1, 0, 0)}) {
    const Eigen::Quaterniond h = rotation_between(a, Eigen::Vector3d(-a));
    CHECK((h * a + a).norm() < 1e-12 * a.norm());
    CHECK(std::abs(h.norm() - 1) < 1e-12);
  }
  CHECK(rotation_between(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()).isApprox(Eigen::Quaterniond::Identity()));
  CHECK(rotation_between(Eigen::Vector3f(0, 1, 0), Eigen::Vector3f(0, 3, 0)).isApprox(Eigen::Quaternionf::Identity()));
}

TEST_CASE("symmetric_eigen2: matches the general solver, ascending, unit vectors") {
  Rng rng(6);
  for (int k = 0; k < 100; ++k) {
    Eigen::Matrix2d m;
    m << rng.normal(), rng.normal(), 0, rng.normal();
    m(1, 0) = m(0, 1);
    if (k % 10 == 0) m(0, 1) = m(1, 0) = 0;  // already diagonal
    const auto e = symmetric_eigen2(m);
    CHECK(e.values(0) <= e.values(1));
    for (int i = 0; i < 2; ++i) {
      CHECK(std::abs(e.vectors.col(i).norm() - 1) < 1e-12);
      CHECK((m * e.vectors.col(i) - e.values(i) * e.vectors.col(i)).norm() < 1e-12);
    }
    CHECK(std::abs(e.vectors.col(0).dot(e.vectors.col(1))) < 1e-12);
    const Eigen::Vector2d ev = m.eigenvalues().real();  // the general (non-symmetric) solver as the reference
    CHECK(std::abs(e.values.sum() - ev.sum()) < 1e-12);
    CHECK(std::abs(e.values(1) - ev.maxCoeff()) < 1e-12);
  }
  // a floor scatter elongated along (1, 1): the major axis is that diagonal
  Eigen::Matrix2f s;
  s << 5, 4, 4, 5;
  const auto e = symmetric_eigen2(s);
  CHECK(e.values(0) == doctest::Approx(1));
  CHECK(e.values(1) == doctest::Approx(9));
  CHECK(std::abs(std::abs(e.vectors.col(1).dot(Eigen::Vector2f(1, 1).normalized())) - 1) < 1e-6f);
  // isotropic and zero matrices: coordinate axes
  CHECK(symmetric_eigen2(Eigen::Matrix2d::Identity()).vectors.isApprox(Eigen::Matrix2d({{0, 1}, {1, 0}})));
  CHECK(symmetric_eigen2(Eigen::Matrix2d::Zero()).values.isZero());
  CHECK_FALSE(symmetric_eigen2(Eigen::Matrix2d::Constant(std::nan(""))).values.allFinite());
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
