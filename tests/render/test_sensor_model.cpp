// Sensor model statistics: noise and quantisation growing with distance,
// range limits, grazing angles, projector shadow, determinism per seed.
#include <algorithm>
#include <cmath>
#include <set>

#include "render_fixtures.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::render;

namespace {

RenderResult plane_at(float z, float tilt_rad = 0.0f) {
  RenderScene s;
  SceneObject q = rtest::camera_facing_quad(0.0f, 30.0f, 30.0f);
  q.world_T_object = Transformf(Eigen::Quaternionf(Eigen::AngleAxisf(tilt_rad, Eigen::Vector3f::UnitY())), {0, 0, z});
  s.scene.add(q);
  return Renderer().render(s, rtest::camera_at_origin());
}

struct Stats {
  double mean = 0, sd = 0;
  int n = 0, total = 0;
  std::set<int> values;
};
// Error statistics (mm) of sensor depth against the ideal depth over the image centre.
Stats error_stats(const DepthImageMm& noisy, const RenderResult& ideal, int half = 60) {
  Stats s;
  double sum = 0, sum2 = 0;
  for (int v = 120 - half; v < 120 + half; ++v)
    for (int u = 160 - half; u < 160 + half; ++u) {
      ++s.total;
      if (noisy(u, v) == 0) continue;
      const double e = double(noisy(u, v)) - 1000.0 * ideal.depth_m(u, v);
      sum += e;
      sum2 += e * e;
      ++s.n;
      s.values.insert(noisy(u, v));
    }
  s.mean = sum / s.n;
  s.sd = std::sqrt(sum2 / s.n - s.mean * s.mean);
  return s;
}

}  // namespace

TEST_CASE("sensor: noise and depth steps grow with distance (disparity quantisation)") {
  const SensorModel sensor;
  const auto near = plane_at(1.0f), far = plane_at(3.0f);
  const auto sn = error_stats(sensor.apply(near.depth_m, near.normals, near.intrinsics, 7), near);
  const auto sf = error_stats(sensor.apply(far.depth_m, far.normals, far.intrinsics, 7), far);
  MESSAGE("sd at 1 m: " << sn.sd << " mm, at 3 m: " << sf.sd << " mm; levels " << sn.values.size() << ", " << sf.values.size());
  // Theory: sigma_z = z^2 / (f b) * sqrt(sigma_d^2 + step^2 / 12): ~1.8 mm at 1 m, ~16 mm at 3 m.
  CHECK(sn.sd > 0.8);
  CHECK(sn.sd < 3.5);
  CHECK(sf.sd > 10.0);
  CHECK(sf.sd < 25.0);
  CHECK(sf.sd / sn.sd > 5.0);
  // Unbiased to within a fraction of a depth step.
  CHECK(std::abs(sn.mean) < 0.5 * 1000 * sensor.depth_resolution_m(1.0));
  CHECK(std::abs(sf.mean) < 0.5 * 1000 * sensor.depth_resolution_m(3.0));
  // Depth comes in disparity steps: neighbouring levels at 3 m are ~26 mm apart.
  std::vector<int> lv(sf.values.begin(), sf.values.end());
  const double step = 1000 * sensor.depth_resolution_m(3.0);
  for (std::size_t i = 1; i < lv.size(); ++i) CHECK(std::abs((lv[i] - lv[i - 1]) - step) < 0.25 * step);
  // Nearly every fronto-parallel pixel reads (only the 0.2 % random loss).
  CHECK(sn.n > 0.99 * sn.total);
}

TEST_CASE("sensor: the same seed gives the same image, another seed another") {
  const SensorModel sensor;
  const auto r = plane_at(2.0f);
  const auto a = sensor.apply(r.depth_m, r.normals, r.intrinsics, 42);
  const auto b = sensor.apply(r.depth_m, r.normals, r.intrinsics, 42);
  const auto c = sensor.apply(r.depth_m, r.normals, r.intrinsics, 43);
  CHECK(a.pixels() == b.pixels());
  CHECK(a.pixels() != c.pixels());
  ColorImage ca(64, 64, Rgb8{100, 150, 200}), cb = ca, cc = ca;
  sensor.apply_color(ca, 5);
  sensor.apply_color(cb, 5);
  sensor.apply_color(cc, 6);
  CHECK(ca.pixels() == cb.pixels());
  CHECK(ca.pixels() != cc.pixels());
  double m = 0, m2 = 0;
  for (const auto& p : ca.pixels()) m += p.g, m2 += double(p.g) * p.g;
  m /= double(ca.size());
  const double sd = std::sqrt(m2 / double(ca.size()) - m * m);
  CHECK(m == doctest::Approx(150.0).epsilon(0.01));
  CHECK(sd == doctest::Approx(sensor.options().color_noise).epsilon(0.15));
}

TEST_CASE("sensor: nothing is read outside the range or at grazing incidence") {
  const SensorModel sensor;
  auto valid = [](const DepthImageMm& d) { return int(std::count_if(d.pixels().begin(), d.pixels().end(), [](auto x) { return x > 0; })); };
  const auto too_far = plane_at(6.0f), too_near = plane_at(0.4f);
  CHECK(valid(sensor.apply(too_far.depth_m, too_far.normals, too_far.intrinsics, 1)) == 0);
  CHECK(valid(sensor.apply(too_near.depth_m, too_near.normals, too_near.intrinsics, 1)) == 0);
  // A plane seen at 86 degrees incidence in the image centre: no reading there.
  const auto graze = plane_at(3.0f, float(86.0 * M_PI / 180.0));
  const auto g = sensor.apply(graze.depth_m, graze.normals, graze.intrinsics, 1);
  int ideal = 0, read = 0;
  for (int v = 100; v < 140; ++v)
    for (int u = 150; u < 170; ++u) {
      ideal += graze.depth_m(u, v) > 0;
      read += g(u, v) > 0;
    }
  CHECK(ideal > 700);
  CHECK(read == 0);
  // At 60 degrees readings survive (below the 70 degree start of the ramp).
  const auto oblique = plane_at(3.0f, float(60.0 * M_PI / 180.0));
  const auto o = sensor.apply(oblique.depth_m, oblique.normals, oblique.intrinsics, 1);
  CHECK(o(160, 120) > 0);
}

TEST_CASE("sensor: the projector shadow is a band left of a foreground object") {
  SensorOptions opt;
  opt.edge_dropout = 0;
  opt.random_dropout = 0;
  const SensorModel sensor(opt);
  RenderScene s;
  s.scene.add(rtest::camera_facing_quad(3.0f, 10.0f, 10.0f));
  s.scene.add(rtest::camera_facing_quad(1.0f, 0.2f, 0.2f, 200));
  const auto r = Renderer().render(s, rtest::camera_at_origin());
  const auto d = sensor.apply(r.depth_m, r.normals, r.intrinsics, 3);
  // The box spans u in [160 - 52.5, 160 + 52.5]; expected band f b (1/z1 - 1/z2) px.
  const double band = r.intrinsics.fx * opt.baseline_m * (1.0 / 1.0 - 1.0 / 3.0);
  int left = 0, right = 0;
  const int v = 120;
  for (int u = 0; u < 107; ++u) left += r.depth_m(u, v) > 0 && d(u, v) == 0;
  for (int u = 214; u < 320; ++u) right += r.depth_m(u, v) > 0 && d(u, v) == 0;
  MESSAGE("shadow band " << left << " px, expected " << band);
  CHECK(std::abs(left - band) <= 1.5);
  CHECK(right == 0);
  // The shadowed pixels are the ones just left of the box.
  CHECK(d(100, v) == 0);
  CHECK(d(80, v) > 0);
  opt.projector_shadow = false;
  const auto d2 = SensorModel(opt).apply(r.depth_m, r.normals, r.intrinsics, 3);
  CHECK(d2(100, v) > 0);
}

TEST_CASE("sensor: edges lose readings, bad options are refused") {
  const SensorModel sensor;
  RenderScene s;
  s.scene.add(rtest::camera_facing_quad(3.0f, 10.0f, 10.0f));
  s.scene.add(rtest::camera_facing_quad(1.5f, 0.3f, 0.3f, 200));
  const auto r = Renderer().render(s, rtest::camera_at_origin());
  const auto d = sensor.apply(r.depth_m, r.normals, r.intrinsics, 9);
  // The box's right border (no shadow there): about half its edge pixels lost on each side of the jump.
  const int ub = int(std::floor(160 + 0.3 * r.intrinsics.fx / 1.5 - 0.5));
  int lost = 0, n = 0;
  for (int v = 90; v < 150; ++v) {
    for (int u : {ub, ub + 1}) {
      lost += d(u, v) == 0;
      ++n;
    }
  }
  CHECK(lost > n / 4);
  CHECK(lost < 3 * n / 4);
  SensorOptions bad;
  bad.subpixel_steps = 0;
  CHECK_THROWS_AS(SensorModel{bad}, ConfigError);
  bad = {};
  bad.max_range_m = 0.1;
  CHECK_THROWS_AS(SensorModel{bad}, ConfigError);
  bad = {};
  bad.edge_dropout = 2;
  CHECK_THROWS_AS(SensorModel{bad}, ConfigError);
}

TEST_CASE("sensor: the per-pixel normal draws are standard normal") {
  render::detail::FastRandom r(123);
  const auto& g = render::detail::normal_table();
  double m = 0, m2 = 0, m4 = 0;
  int within1 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = g.draw(r);
    m += x, m2 += x * x, m4 += x * x * x * x;
    within1 += std::abs(x) < 1.0;
  }
  m /= n, m2 /= n, m4 /= n;
  CHECK(std::abs(m) < 0.01);
  CHECK(m2 == doctest::Approx(1.0).epsilon(0.01));
  CHECK(m4 == doctest::Approx(3.0).epsilon(0.05));  // kurtosis of a normal
  CHECK(double(within1) / n == doctest::Approx(0.6827).epsilon(0.01));
}
