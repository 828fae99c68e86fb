// The forest orientation estimator as DetectionLoop's orientation step.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <hamon/pipeline/detection_loop.hpp>
#include <hamon/pipeline/forest_input.hpp>
#include <hamon/pipeline/forest_orientation.hpp>

#include "test_support.hpp"

using namespace hamon;

namespace {
std::filesystem::path committed_body_model() {
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "models" / "body_parts.hbp";
}
// The committed body-part model, or nothing (and a message) when it is absent.
std::optional<forest::BodyPartClassifier> committed_classifier() {
  const auto path = committed_body_model();
  if (!std::filesystem::exists(path)) {
    MESSAGE("skipped: no committed model at " << path.string());
    return std::nullopt;
  }
  return forest::BodyPartClassifier::load(path);
}
// Two body shapes without occluders, turned up to +-yaw_deg, seen with K;
// the seeds are not training or evaluation seeds.
forest::BodyPartDataOptions people(std::uint64_t seed, double yaw_deg, const Intrinsics& K) {
  forest::BodyPartDataOptions o;
  o.seed = seed;
  o.num_shapes = 2;
  o.occluder_probability = 0;
  o.yaw_min_deg = -yaw_deg;
  o.yaw_max_deg = yaw_deg;
  o.intrinsics = K;
  return o;
}
detect::PersonDetection person_of(const render::SyntheticFrame& f) {
  detect::PersonDetection p;
  p.mask = f.mask;
  return p;
}
}  // namespace

static_assert(pipeline::OrientationFor<pipeline::ForestOrientation>);

TEST_CASE("forest orientation step: radians of rendered people at QVGA and VGA, bad input") {
  const auto loaded = committed_classifier();
  if (!loaded) return;
  const auto& clf = *loaded;
  const pipeline::ForestOrientation step(clf);
  for (const auto& K : {Intrinsics::kinect_qvga(), Intrinsics::kinect_vga()}) {
    const forest::BodyPartDataGenerator gen(people(5151, 50, K));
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

namespace {
// Mean error (m) over the joints the estimate knows, and how many it knows.
std::pair<double, int> joint_error(const Skeleton& est, const Skeleton& truth) {
  double e = 0;
  int n = 0;
  for (std::size_t j = 0; j < kJointCount; ++j)
    if (est.known(Joint(j))) e += (est.positions[j] - truth.positions[j]).norm(), ++n;
  return {n ? e / n : 1e9, n};
}
// Whether forest_view() accepts a ForestInput of this value category.
template <class T>
concept forest_view_accepts = requires(T&& small) {
  pipeline::forest_view(std::forward<T>(small), DepthViewMm{}, MaskView{}, Intrinsics{});
};

}  // namespace

TEST_CASE("forest input: a VGA frame subsampled to the forest's width gives QVGA-quality joints, the raw VGA frame does not") {
  const auto loaded = committed_classifier();
  if (!loaded) return;
  const auto& clf = *loaded;
  const forest::BodyPartDataGenerator gen(people(5153, 40, Intrinsics::kinect_vga()));
  double sub = 0, raw = 0;
  int n = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto s = gen.sample(i);
    const auto& f = s.frame;
    const auto in = pipeline::forest_input(f.depth_mm.view(), f.mask.view(), f.intrinsics, 320);
    REQUIRE(in.has_value());
    CHECK(in->factor == 2);
    CHECK(in->depth.width() == 320);
    CHECK(in->depth.height() == 240);
    CHECK(in->mask.width() == 320);
    CHECK(in->intrinsics.width == 320);
    CHECK(in->intrinsics.fx == doctest::Approx(f.intrinsics.fx / 2));
    // A joint projects to the pixel of the subsampled image that samples it.
    const Eigen::Vector3f head = f.joints_cam[Joint::head];
    const Eigen::Vector2f a = f.intrinsics.project<float>(head), b = in->intrinsics.project<float>(head);
    CHECK(b.x() == doctest::Approx(a.x() / 2).epsilon(1e-4));
    CHECK(b.y() == doctest::Approx(a.y() / 2).epsilon(1e-4));
    const auto e_sub = clf.estimate_joints(in->depth.view(), in->mask.view(), in->intrinsics);
    const auto e_raw = clf.estimate_joints(f.depth_mm.view(), f.mask.view(), f.intrinsics);
    REQUIRE(e_sub.has_value());
    const auto [es, ks] = joint_error(e_sub->skeleton, f.joints_cam);
    const auto [er, kr] = e_raw ? joint_error(e_raw->skeleton, f.joints_cam) : std::pair<double, int>{1e9, 0};
    MESSAGE("person " << i << ": subsampled " << es << " m over " << ks << " joints, raw VGA " << er << " m over " << kr);
    sub += es, raw += std::min(er, 1.0), ++n;
  }
  CHECK(sub / n < 0.15);
  CHECK(raw / n > 1.5 * sub / n);
  // QVGA frames, other sizes and a zero width are used as they are; an empty mask stays empty.
  const DepthImageMm qvga(320, 240, 1000), odd(500, 400, 1000), vga(640, 480, 1000);
  CHECK_FALSE(pipeline::forest_input(qvga.view(), {}, Intrinsics::kinect_qvga(), 320).has_value());
  Intrinsics k500 = Intrinsics::kinect_vga();
  k500.width = 500, k500.height = 400;
  CHECK_FALSE(pipeline::forest_input(odd.view(), {}, k500, 320).has_value());
  CHECK_FALSE(pipeline::forest_input(vga.view(), {}, Intrinsics::kinect_vga(), 0).has_value());
  const auto no_mask = pipeline::forest_input(vga.view(), {}, Intrinsics::kinect_vga(), 320);
  REQUIRE(no_mask.has_value());
  CHECK(no_mask->mask.empty());
  CHECK(no_mask->depth(10, 10) == 1000);
  // forest_view(): the subsampled images when there are some, else the frame's own.
  const Mask vga_mask(640, 480, 255);
  const auto sub_in = pipeline::forest_input(vga.view(), vga_mask.view(), Intrinsics::kinect_vga(), 320);
  REQUIRE(sub_in.has_value());
  const auto v_sub = pipeline::forest_view(sub_in, vga.view(), vga_mask.view(), Intrinsics::kinect_vga());
  CHECK(v_sub.depth.width() == 320);
  CHECK(&v_sub.depth(0, 0) == &sub_in->depth(0, 0));
  CHECK(&v_sub.mask(0, 0) == &sub_in->mask(0, 0));
  CHECK(v_sub.intrinsics.fx == doctest::Approx(Intrinsics::kinect_vga().fx / 2));
  const auto none = pipeline::forest_input(qvga.view(), {}, Intrinsics::kinect_qvga(), 320);
  const auto v_own = pipeline::forest_view(none, qvga.view(), {}, Intrinsics::kinect_qvga());
  CHECK(&v_own.depth(0, 0) == &qvga(0, 0));
  CHECK(v_own.mask.empty());
  CHECK(v_own.intrinsics.width == 320);
  static_assert(!forest_view_accepts<std::optional<pipeline::ForestInput>>, "a temporary ForestInput would dangle");
  static_assert(forest_view_accepts<const std::optional<pipeline::ForestInput>&>);
  // Sizes that differ are refused.
  const Mask small(10, 10, 255);
  CHECK_THROWS_AS((void)pipeline::forest_input(vga.view(), small.view(), Intrinsics::kinect_vga(), 320), InputError);
  CHECK_THROWS_AS((void)pipeline::forest_input(vga.view(), {}, Intrinsics::kinect_qvga(), 320), InputError);
}
