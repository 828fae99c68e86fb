// Shotton's depth-comparison feature on small synthetic depth images of two
// kinds of shapes: spheres (class 0) and flat upright boxes (class 1).
#include <cmath>
#include <cstdlib>

#include "hamon/forest.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::forest;

namespace {

struct Scene {
  DepthImageMm depth;
  LabelImage labels;  // 0 sphere, 1 box, 255 background
};

// A QQVGA-like camera (f = 140 px) looking at one sphere and one box at
// random depths, positions and sizes; the rest has no depth (0).
Scene make_scene(Rng& rng, int w = 160, int h = 120) {
  const double f = 140, cx = w / 2.0, cy = h / 2.0;
  Scene s{DepthImageMm(w, h, 0), LabelImage(w, h, 255)};
  for (int k = 0; k < 2; ++k) {
    const double z = rng.uniform(1.2, 3.5), r = rng.uniform(0.15, 0.25);
    const double x = (k == 0 ? -1 : 1) * rng.uniform(0.1, 0.3) * z, y = rng.uniform(-0.3, 0.3) * z;
    const bool sphere = (k == 0) == rng.bernoulli(0.5);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const double rx = (u - cx) / f, ry = (v - cy) / f;  // ray direction (z = 1)
        double d = 0;
        if (sphere) {
          // ray-sphere intersection, nearest root
          const double a = rx * rx + ry * ry + 1, b = -2 * (rx * x + ry * y + z), c = x * x + y * y + z * z - r * r;
          const double disc = b * b - 4 * a * c;
          if (disc >= 0) d = (-b - std::sqrt(disc)) / (2 * a);
        } else if (std::abs(rx * z - x) < r && std::abs(ry * z - y) < r) {
          d = z - 0.05;  // the box front face
        }
        if (d <= 0) continue;
        const auto mm = std::uint16_t(std::lround(d * 1000));
        if (s.depth(u, v) == 0 || mm < s.depth(u, v)) {
          s.depth(u, v) = mm;
          s.labels(u, v) = sphere ? 0 : 1;
        }
      }
  }
  return s;
}

}  // namespace

TEST_CASE("depth feature: offsets scale with 1/depth, background reads as the constant") {
  const DepthFeature f({.max_offset_pxm = 100.f, .background_mm = 8000, .unary_probability = 0.f});
  DepthImageMm raw(40, 30, 0);
  for (int v = 0; v < 30; ++v)
    for (int u = 0; u < 20; ++u) raw(u, v) = 2000;  // left half at 2 m, right half missing
  const auto img = f.prepare_depth(raw);
  CHECK(img(30, 5) == 8000);
  // 20 pixel·metres at 2 m is 10 pixels: from (5, 5) to (15, 5) stays inside (2000), to (25, 5) outside.
  const DepthFeature::Params inside{20, 0, 0, 0}, outside{40, 0, 0, 0}, off_image{-20, 0, 0, 0};
  const auto q = f.query(img.view(), 5, 5);
  CHECK(f.response(inside, q) == 0.f);
  CHECK(f.response(outside, q) == 8000.f - 2000.f);
  CHECK(f.response(off_image, q) == 8000.f - 2000.f);  // outside the image = background
  // the same offset at 1 m moves twice as far
  DepthImageMm near(40, 30, 1000);
  const auto qn = f.query(f.prepare_depth(near).view(), 5, 5);
  CHECK(qn.scale == doctest::Approx(1.0));
  CHECK(q.scale == doctest::Approx(0.5));
  // mask: unmasked pixels become background
  Mask m(40, 30, 0);
  m(1, 1) = 1;
  const auto masked = f.prepare_depth(raw, m);
  CHECK(masked(1, 1) == 2000);
  CHECK(masked(2, 1) == 8000);
  CHECK_THROWS_AS(DepthFeature({.max_offset_pxm = 0.f}), ConfigError);
}

TEST_CASE("depth-comparison forest separates spheres from boxes at unseen depths") {
  Rng rng(11);
  DepthPixelSamples train;
  train.feature = DepthFeature({.max_offset_pxm = 60.f, .background_mm = 10000, .unary_probability = 0.5f});
  std::vector<std::uint16_t> labels;
  const int n_train = (std::getenv("HAMON_SANITIZED") != nullptr) ? 12 : 30;
  for (int i = 0; i < n_train; ++i) {
    auto s = make_scene(rng);
    train.images.push_back(train.feature.prepare_depth(s.depth));
    // 300 random foreground pixels per image
    std::vector<DepthPixelSamples::Pixel> fg;
    for (int v = 0; v < s.depth.height(); ++v)
      for (int u = 0; u < s.depth.width(); ++u)
        if (s.labels(u, v) != 255) fg.push_back({std::uint32_t(i), std::uint16_t(u), std::uint16_t(v)});
    for (int k = 0; k < 300 && !fg.empty(); ++k) {
      const auto& p = fg[std::size_t(rng.uniform_int(0, std::int64_t(fg.size()) - 1))];
      train.pixels.push_back(p);
      labels.push_back(s.labels(p.u, p.v));
    }
  }
  TrainOptions o;
  o.num_trees = 3;
  o.max_depth = 12;
  o.num_features = 60;
  o.num_thresholds = 12;
  o.min_samples_split = 10;
  o.seed = 5;
  const auto forest = train_forest(train.feature, train, ClassHistogramObjective(labels, 2), o);
  std::size_t correct = 0, total = 0;
  for (int i = 0; i < 6; ++i) {
    auto s = make_scene(rng);
    const auto img = forest.feature().prepare_depth(s.depth);
    const auto out = label_depth_image(forest, img.view(), 255);
    for (int v = 0; v < s.depth.height(); ++v)
      for (int u = 0; u < s.depth.width(); ++u) {
        if (s.labels(u, v) == 255) {
          CHECK_MESSAGE(out(u, v) == 255, "background must stay background");
          continue;
        }
        correct += out(u, v) == s.labels(u, v);
        ++total;
      }
  }
  const double acc = double(correct) / double(total);
  MESSAGE("sphere/box per-pixel accuracy " << acc << " over " << total << " pixels");
  CHECK(acc > 0.85);
  // serialised depth forest keeps its feature options
  const auto dir = test::temp_dir("depth-forest");
  forest.save(dir / "d.hrf");
  const auto back = Forest<DepthFeature>::load(dir / "d.hrf");
  CHECK(back.feature().options().background_mm == 10000);
  CHECK(back.feature().options().max_offset_pxm == 60.f);
}
