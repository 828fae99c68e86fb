// Tests of the 2D distance transforms and their bilinear lookup (seed 5.3.1.3).
#include <cmath>
#include <limits>

#include "hamon/core/random.hpp"
#include "hamon/sdf/distance_transform_2d.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::sdf;

namespace {

Mask random_mask(int w, int h, double density, std::uint64_t seed) {
  Rng rng(seed);
  Mask m(w, h, 0);
  for (auto& p : m.pixels()) p = rng.bernoulli(density) ? 255 : 0;
  return m;
}

float brute_force(const Mask& m, int x, int y) {
  float best = std::numeric_limits<float>::infinity();
  for (int v = 0; v < m.height(); ++v)
    for (int u = 0; u < m.width(); ++u)
      if (m(u, v)) best = std::min(best, std::hypot(float(u - x), float(v - y)));
  return best;
}

Mask disc(int w, int h, float cx, float cy, float r) {
  Mask m(w, h, 0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) m(u, v) = std::hypot(u - cx, v - cy) <= r ? 255 : 0;
  return m;
}

}  // namespace

TEST_CASE("distance_transform is exact (brute force on random masks)") {
  for (double density : {0.002, 0.02, 0.3}) {
    const Mask m = random_mask(37, 23, density, std::uint64_t(density * 1000) + 1);
    const auto d = distance_transform(m);
    const auto d2 = squared_distance_transform(m);
    for (int y = 0; y < m.height(); ++y)
      for (int x = 0; x < m.width(); ++x) {
        const float truth = brute_force(m, x, y);
        if (std::isinf(truth)) {
          CHECK(std::isinf(d(x, y)));
          continue;
        }
        CHECK(d(x, y) == doctest::Approx(truth).epsilon(1e-6));
        CHECK(d2(x, y) == doctest::Approx(truth * truth).epsilon(1e-6));
      }
  }
}

TEST_CASE("no feature pixel: +inf, and a DistanceField2D refuses it") {
  const Mask m(8, 6, 0);
  const auto d = distance_transform(m);
  CHECK(std::isinf(d(3, 3)));
  CHECK_THROWS_AS(DistanceField2D<float>{d}, InputError);
  CHECK_THROWS_AS(signed_distance_transform(m), InputError);
  CHECK_THROWS_AS(signed_distance_transform(Mask{}), InputError);
}

TEST_CASE("signed distance of a disc silhouette") {
  const float cx = 40.3f, cy = 31.7f, r = 15.2f;
  const Mask m = disc(80, 60, cx, cy, r);
  const auto s = signed_distance_transform(m);
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x) {
      const float truth = std::hypot(x - cx, y - cy) - r;
      CHECK((s(x, y) < 0) == (m(x, y) != 0));
      CHECK(std::abs(s(x, y) - truth) < 1.0f);  // pixelisation of the boundary
    }
  // Full-image silhouette: pixels beyond the border are background.
  const Mask full(10, 8, 1);
  const auto f = signed_distance_transform(full);
  CHECK(f(0, 0) == doctest::Approx(-0.5f));
  CHECK(f(4, 3) == doctest::Approx(-3.5f));
}

TEST_CASE("bilinear lookup: values at pixel centres, gradient, outside rule") {
  const Mask m = disc(64, 48, 30.f, 20.f, 9.f);
  const DistanceField2D<float> field(signed_distance_transform(m));
  Rng rng(4);
  for (int n = 0; n < 300; ++n) {
    const int u = int(rng.uniform_int(0, 63)), v = int(rng.uniform_int(0, 47));
    CHECK(field.value(float(u), float(v)) == field.field()(u, v));
    const float pu = float(rng.uniform(1, 62)), pv = float(rng.uniform(1, 46));
    if (std::abs(pu - std::round(pu)) < 0.02f || std::abs(pv - std::round(pv)) < 0.02f) continue;
    Eigen::Vector2f g;
    field.value_and_gradient(pu, pv, g);
    const float e = 1e-3f;
    CHECK((field.value(pu + e, pv) - field.value(pu - e, pv)) / (2 * e) == doctest::Approx(g.x()).epsilon(0.02));
    CHECK((field.value(pu, pv + e) - field.value(pu, pv - e)) / (2 * e) == doctest::Approx(g.y()).epsilon(0.02));
  }
  // Near the disc's edge the field gradient points radially out.
  Eigen::Vector2f g;
  field.value_and_gradient(39.5f, 20.f, g);
  CHECK(g.x() > 0.8f);
  // Outside the image: clamped value plus the distance to the image box.
  const float inside = field.value(63.f, 10.f);
  CHECK(field.value_and_gradient(73.f, 10.f, g) == doctest::Approx(inside + 10.f));
  CHECK(g.x() == doctest::Approx(1.f));
  CHECK(std::isnan(field.value(std::numeric_limits<float>::quiet_NaN(), 3.f)));
}
