// The forest orientation estimator as DetectionLoop's orientation step.
#include <cmath>
#include <filesystem>
#include <hamon/pipeline/detection_loop.hpp>
#include <hamon/pipeline/forest_orientation.hpp>

#include "test_support.hpp"

using namespace hamon;

namespace {
std::filesystem::path committed_body_model() {
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "models" / "body_parts.hbp";
}
detect::PersonDetection person_of(const render::SyntheticFrame& f) {
  detect::PersonDetection p;
  p.mask = f.mask;
  return p;
}
}  // namespace

static_assert(pipeline::OrientationFor<pipeline::ForestOrientation>);

TEST_CASE("forest orientation step: radians of rendered people at QVGA and VGA, bad input") {
  const auto path = committed_body_model();
  if (!std::filesystem::exists(path)) {
    MESSAGE("skipped: no committed model at " << path.string());
    return;
  }
  const auto clf = forest::BodyPartClassifier::load(path);
  const pipeline::ForestOrientation step(clf);
  for (const auto& K : {Intrinsics::kinect_qvga(), Intrinsics::kinect_vga()}) {
    forest::BodyPartDataOptions o;
    o.seed = 5151;  // not a training or evaluation seed
    o.num_shapes = 2;
    o.occluder_probability = 0;
    o.yaw_min_deg = -50;
    o.yaw_max_deg = 50;
    o.intrinsics = K;
    const forest::BodyPartDataGenerator gen(o);
    double err = 0;
    int n = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      const auto s = gen.sample(i);
      const auto r = step(s.frame.depth_mm.view(), s.frame.intrinsics, person_of(s.frame));
      REQUIRE(r.has_value());
      err += std::abs(double(*r) * 180.0 / M_PI - s.orientation_deg);
      ++n;
    }
    MESSAGE(K.width << "x" << K.height << ": mean error " << err / n << " deg");
    CHECK(err / n < 20);
  }
  // an empty mask gives nothing; sizes that differ are refused
  forest::BodyPartDataOptions o;
  o.seed = 5152;
  o.num_shapes = 1;
  const auto s = forest::BodyPartDataGenerator(o).sample(0);
  detect::PersonDetection empty;
  empty.mask = Mask(s.frame.mask.width(), s.frame.mask.height(), 0);
  CHECK_FALSE(step(s.frame.depth_mm.view(), s.frame.intrinsics, empty).has_value());
  detect::PersonDetection small;
  small.mask = Mask(10, 10, 255);
  CHECK_THROWS_AS((void)step(s.frame.depth_mm.view(), s.frame.intrinsics, small), InputError);
  CHECK_THROWS_AS((void)step(s.frame.depth_mm.view(), Intrinsics::kinect_vga(), person_of(s.frame)), InputError);
  pipeline::ForestOrientationOptions strict;
  strict.min_confidence = 1.0f;  // no estimate has every vote in its peak window
  CHECK_FALSE(pipeline::ForestOrientation(clf, strict)(s.frame.depth_mm.view(), s.frame.intrinsics, person_of(s.frame)).has_value());
  pipeline::ForestOrientationOptions bad;
  bad.min_confidence = 2;
  CHECK_THROWS_AS(pipeline::ForestOrientation(clf, bad), ConfigError);
  auto without = clf.model();
  without.orientation = {};
  const forest::BodyPartClassifier no_orientation(std::move(without));
  CHECK_THROWS_AS(pipeline::ForestOrientation{no_orientation}, ConfigError);
}
