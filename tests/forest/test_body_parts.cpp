// Body-part classifier, mean-shift joints, orientation estimator (seed 3.5,
// 5.2.1) on rendered people; PCL's trees on a rendered person.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>

#include "hamon/forest.hpp"
#include "hamon/forest/body_parts.hpp"
#include "hamon/forest/pcl_people_forest.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::forest;

namespace {

BodyPartDataOptions small_data() {
  BodyPartDataOptions o;
  o.num_shapes = 3;
  o.seed = 7;
  o.occluder_probability = 0.0;
  return o;
}

BodyPartTrainOptions tiny_training() {
  BodyPartTrainOptions t;
  t.frames = 90;  // the whole file runs in about 50 s under ASan
  t.calibration_frames = 12;
  t.pixels_per_frame = 300;
  t.parts.num_trees = 2;
  t.parts.max_depth = 14;
  t.parts.num_features = 40;
  t.parts.num_thresholds = 10;
  t.orientation.num_trees = 1;
  t.orientation.max_depth = 10;
  t.orientation.num_features = 30;
  t.orientation.num_thresholds = 8;
  t.orientation_frames = 90;
  t.orientation_pixels_per_frame = 150;
  t.direction_frames = 90;
  t.side_frames = 60;
  t.threads = 2;
  t.seed = 3;
  return t;
}

// One tiny model shared by the test cases (trained once, a few seconds).
const BodyPartDataGenerator& generator() {
  static const BodyPartDataGenerator g(small_data());
  return g;
}
const BodyPartModel& tiny_model() {
  static const BodyPartModel m = train_body_part_model(generator(), tiny_training());
  return m;
}

// A one-node tree whose leaf is `leaf`: a forest that says the same for every pixel.
Tree<DepthFeature::Params> single_leaf_tree(std::vector<float> leaf) {
  Tree<DepthFeature::Params> t;
  t.nodes.resize(1);
  t.nodes[0].child = -1;
  t.leaves = std::move(leaf);
  return t;
}

// A 20 x 20 pixel person whose torso histogram peaks at -90 (mass 0.5) and,
// a little less, at its front / back mirror +90 (0.4).
struct MirroredProfile {
  int minus90 = OrientationBins::bin(-90.f), plus90 = OrientationBins::bin(90.f);
  Forest<DepthFeature> orientation;
  DepthImageMm depth{40, 30, 10000};
  MirroredProfile() {
    constexpr int B = OrientationBins::kCount;
    std::vector<float> joint(std::size_t(kNumOrientationGroups * B), 0.f);
    joint[std::size_t(0 * B + minus90)] = 0.5f;
    joint[std::size_t(0 * B + plus90)] = 0.4f;
    orientation = Forest<DepthFeature>(DepthFeature{}, kNumOrientationGroups * B, {single_leaf_tree(joint)});
    for (int v = 5; v < 25; ++v)
      for (int u = 10; u < 30; ++u) depth(u, v) = 2500;
  }
};


// MirroredProfile with a 3-part classifier (80 % part 0 of group 0, sign +1;
// 20 % part 1 of group 1, -1) and a direction forest that says p(left) = 0.4
// everywhere (vote -0.1): the side features are direction_g = p_g x -0.1 and
// parts_g = the signed part probability of g.
struct ProfileWithSides {
  MirroredProfile pm;
  Forest<DepthFeature> parts{DepthFeature{}, 3, {single_leaf_tree({0.8f, 0.2f, 0.f})}};
  Forest<DepthFeature> weak_right{DepthFeature{}, 2, {single_leaf_tree({0.6f, 0.4f})}};
  std::array<float, 3> sign = {1, -1, 0};
  std::array<int, 3> group = {0, 1, 1};
  float minus90 = OrientationBins::centre_deg(pm.minus90), plus90 = OrientationBins::centre_deg(pm.plus90);
  [[nodiscard]] OrientationEstimate run(const SideModel* m, const OrientationOptions& o = {}) const {
    return estimate_orientation(pm.orientation, pm.depth.view(), kTorsoGroups, o, &weak_right, PartSideEvidence{&parts, sign, group, m});
  }
};
}  // namespace

TEST_CASE("fine part labels split the rendered parts at the joints") {
  const auto s = generator().sample(1000);
  int n[kNumBodyParts] = {};
  int person = 0;
  for (int v = 0; v < s.parts.height(); ++v)
    for (int u = 0; u < s.parts.width(); ++u)
      if (s.parts(u, v) != kNotPerson) {
        ++n[s.parts(u, v)];
        ++person;
        // every fine part belongs to the rendered coarse part
        CHECK(render::part_of_label(s.frame.labels(u, v)) == kCoarsePartOf[s.parts(u, v)]);
      }
  REQUIRE(person > 300);
  int present = 0;
  for (int k = 0; k < kNumBodyParts; ++k) present += n[k] > 0;
  MESSAGE("fine parts present: " << present << " of 22, orientation " << s.orientation_deg << " deg, motion " << s.motion);
  CHECK(present >= 14);
  CHECK(n[int(BodyPart::torso_upper_left)] + n[int(BodyPart::torso_upper_right)] > 0);
  // the head part's pixels are above (smaller v) the shin pixels
  double vh = 0, vs = 0;
  int ch = 0, cs = 0;
  for (int v = 0; v < s.parts.height(); ++v)
    for (int u = 0; u < s.parts.width(); ++u) {
      const auto l = s.parts(u, v);
      if (l == 0 || l == 1) vh += v, ++ch;
      if (l == 17 || l == 21) vs += v, ++cs;
    }
  if (ch && cs) CHECK(vh / ch < vs / cs);
  // determinism: the same index gives the same person
  const auto t = generator().sample(1000);
  CHECK(t.frame.depth_mm.pixels() == s.frame.depth_mm.pixels());
  CHECK(t.parts.pixels() == s.parts.pixels());
  CHECK(t.orientation_deg == s.orientation_deg);
}

TEST_CASE("orientation definition: 0 facing the camera, positive turned to the left") {
  const Eigen::Vector3d cam(0, 0, 1.3), pos(3, 0, 1.0);
  CHECK(body_orientation_deg({-1, 0, 0}, pos, cam) == doctest::Approx(0).epsilon(1e-9));
  // forward turned counter-clockwise (seen from above) from "towards the camera"
  CHECK(body_orientation_deg({-1, -1, 0}, pos, cam) == doctest::Approx(45));
  CHECK(body_orientation_deg({-1, 1, 0}, pos, cam) == doctest::Approx(-45));
  CHECK(std::abs(body_orientation_deg({1, 0, 0}, pos, cam)) == doctest::Approx(180));
  CHECK(OrientationBins::bin(-120) == 0);
  CHECK(OrientationBins::bin(119.9f) == 31);
  CHECK(OrientationBins::bin(500) == 31);
  CHECK(OrientationBins::centre_deg(16) == doctest::Approx(3.75));
  // the generator's people have the orientation they were drawn with
  for (std::size_t i = 0; i < 4; ++i) {
    const auto s = generator().sample(2000 + i);
    CHECK(s.orientation_deg >= -120.5);
    CHECK(s.orientation_deg <= 120.5);
  }
}

TEST_CASE("mean shift finds the densest of two weighted clusters") {
  Rng rng(5);
  std::vector<Eigen::Vector3f> pts;
  std::vector<float> w;
  const Eigen::Vector3f a(0.2f, -0.1f, 2.0f), b(-0.3f, 0.2f, 2.5f);
  for (int i = 0; i < 300; ++i) {
    pts.push_back(a + 0.02f * Eigen::Vector3f(float(rng.normal(0, 1)), float(rng.normal(0, 1)), float(rng.normal(0, 1))));
    w.push_back(1.0f);
  }
  for (int i = 0; i < 200; ++i) {
    pts.push_back(b + 0.02f * Eigen::Vector3f(float(rng.normal(0, 1)), float(rng.normal(0, 1)), float(rng.normal(0, 1))));
    w.push_back(2.0f);  // heavier: 400 vs 300
  }
  const auto m = mean_shift_mode(pts, w);
  REQUIRE(m.has_value());
  CHECK((m->position - b).norm() < 0.01f);
  CHECK(m->total_weight == doctest::Approx(700).epsilon(1e-3));
  // the weighted mean (between the clusters) is not a mode
  CHECK((m->position - a).norm() > 0.3f);
  CHECK_FALSE(mean_shift_mode({}, {}).has_value());
  CHECK_FALSE(mean_shift_mode({a}, {0.f}).has_value());
  CHECK_THROWS_AS((void)mean_shift_mode({a}, {1.f, 2.f}), InputError);
  CHECK_THROWS_AS((void)mean_shift_mode({a}, {-1.f}), InputError);
  MeanShiftOptions bad;
  bad.bandwidth_m = 0;
  CHECK_THROWS_AS((void)mean_shift_mode({a}, {1.f}, bad), ConfigError);
}

TEST_CASE("a tiny classifier labels a held-out rendered person better than chance") {
  const BodyPartClassifier clf(tiny_model());
  // held-out people: indices beyond the training and calibration frames
  int head_px = 0, head_ok = 0, torso_px = 0, torso_ok = 0, legs_px = 0, legs_ok = 0, all = 0, ok = 0;
  for (std::size_t i = 0; i < 6; ++i) {
    const auto s = generator().sample(5000 + i);
    const auto lab = clf.label(s.frame.depth_mm.view(), s.frame.mask.view());
    for (int v = 0; v < lab.height(); ++v)
      for (int u = 0; u < lab.width(); ++u) {
        const auto g = s.parts(u, v), p = lab(u, v);
        if (g == kNotPerson || p == kNotPerson) continue;
        ++all;
        ok += g == p;
        const int gc = kCoarsePartOf[g], pc = kCoarsePartOf[p];
        if (gc == 1) ++head_px, head_ok += pc == 1;
        if (gc == 0) ++torso_px, torso_ok += pc == 0;
        if (gc >= 6) ++legs_px, legs_ok += pc >= 6;
      }
  }
  REQUIRE(all > 2000);
  const double acc = double(ok) / all;
  MESSAGE("fine-part accuracy " << acc << ", head " << double(head_ok) / head_px << ", torso " << double(torso_ok) / torso_px
                                << ", legs " << double(legs_ok) / legs_px);
  CHECK(acc > 3.0 / kNumBodyParts);  // chance is 1/22
  CHECK(double(head_ok) / head_px > 0.5);
  CHECK(double(torso_ok) / torso_px > 0.5);
  CHECK(double(legs_ok) / legs_px > 0.6);
}

TEST_CASE("mean-shift joints of a held-out rendered person land near the truth") {
  const BodyPartClassifier clf(tiny_model());
  double err_sum = 0;
  int n = 0, near = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto s = generator().sample(6000 + i);
    const auto est = clf.estimate_joints(s.frame.depth_mm.view(), s.frame.mask.view(), s.frame.intrinsics);
    REQUIRE(est.has_value());
    for (std::size_t j = 0; j < kJointCount; ++j) {
      if (!est->skeleton.known(Joint(j))) continue;
      CHECK(est->skeleton.confidence[j] <= 1.0f);
      const double e = (est->skeleton.positions[j] - s.frame.joints_cam.positions[j]).norm();
      err_sum += e;
      near += e < 0.15;
      ++n;
    }
    // the torso and head are always seen
    CHECK(est->skeleton.known(Joint::torso));
    CHECK(est->skeleton.known(Joint::head));
    CHECK((est->skeleton[Joint::torso] - s.frame.joints_cam[Joint::torso]).norm() < 0.15f);
  }
  MESSAGE("tiny model: mean joint error " << err_sum / n << " m over " << n << " joints, " << near << " within 0.15 m");
  CHECK(n >= 40);
  CHECK(err_sum / n < 0.2);
  CHECK(near > n / 3);
}

TEST_CASE("orientation: marginal over torso groups of a known joint histogram") {
  // One tree, one leaf: torso group 1 peaks at bin 20, the arms group at bin 3 (ignored).
  constexpr int B = OrientationBins::kCount;
  Tree<DepthFeature::Params> t;
  t.nodes.resize(1);
  t.nodes[0].child = -1;
  t.leaves.assign(std::size_t(kNumOrientationGroups * B), 0.f);
  t.leaves[1 * B + 20] = 0.3f;
  t.leaves[1 * B + 21] = 0.1f;
  t.leaves[5 * B + 3] = 0.6f;
  const Forest<DepthFeature> f(DepthFeature{}, kNumOrientationGroups * B, {t});
  DepthImageMm d(40, 30, 10000);
  for (int v = 10; v < 20; ++v)
    for (int u = 10; u < 30; ++u) d(u, v) = 2000;
  // the window's weighted mean (no mean shift)
  OrientationOptions window;
  window.peak_kernel_bins = 0;
  const auto mean = estimate_orientation(f, d.view(), kTorsoGroups, window);
  REQUIRE(mean.valid);
  const double expect = (0.3 * OrientationBins::centre_deg(20) + 0.1 * OrientationBins::centre_deg(21)) / 0.4;
  CHECK(mean.orientation_deg == doctest::Approx(expect).epsilon(1e-4));
  CHECK(mean.confidence == doctest::Approx(1.0));
  // the default: mean shift from there to the mode, a fixed point of the
  // Gaussian-weighted mean of the bins, between bin 20's centre and the window mean
  const auto est = estimate_orientation(f, d.view(), kTorsoGroups);
  REQUIRE(est.valid);
  CHECK(est.orientation_deg >= OrientationBins::centre_deg(20));
  CHECK(est.orientation_deg < expect - 0.1);
  const double x = (double(est.orientation_deg) - OrientationBins::kMinDeg) / OrientationBins::kWidthDeg - 0.5, sigma = OrientationOptions{}.peak_kernel_bins;
  const double w20 = 0.3 * std::exp(-0.5 * (20 - x) * (20 - x) / (sigma * sigma)), w21 = 0.1 * std::exp(-0.5 * (21 - x) * (21 - x) / (sigma * sigma));
  CHECK((20 * w20 + 21 * w21) / (w20 + w21) == doctest::Approx(x).epsilon(1e-3));
  CHECK(est.confidence == doctest::Approx(1.0));
  OrientationOptions bad;
  bad.peak_kernel_bins = -1;
  CHECK_THROWS_AS((void)estimate_orientation(f, d.view(), kTorsoGroups, bad), ConfigError);
  // too few pixels: no estimate
  DepthImageMm few(40, 30, 10000);
  few(5, 5) = 2000;
  CHECK_FALSE(estimate_orientation(f, few.view(), kTorsoGroups).valid);
  // a forest of other leaves is refused
  const Forest<DepthFeature> wrong(DepthFeature{}, 10, {[] {
                                     Tree<DepthFeature::Params> x;
                                     x.nodes.resize(1);
                                     x.leaves.assign(10, 0.1f);
                                     return x;
                                   }()});
  CHECK_THROWS_AS((void)estimate_orientation(wrong, d.view(), kTorsoGroups), InputError);
}

TEST_CASE("orientation: the direction forest picks between a profile and its mirror") {
  // The joint histogram peaks at -90 (bins 3..4 around bin 4) and, a little
  // less, at +90 (bin 27): without a direction forest the estimate is -90;
  // a direction forest whose every leaf says "turned left" moves it to +90.
  constexpr int B = OrientationBins::kCount;
  const MirroredProfile pm;
  const auto& orientation = pm.orientation;
  const auto& d = pm.depth;
  const int minus90 = pm.minus90, plus90 = pm.plus90;
  const auto one_leaf = single_leaf_tree;
  const auto plain = estimate_orientation(orientation, d.view(), kTorsoGroups);
  REQUIRE(plain.valid);
  CHECK(plain.orientation_deg == doctest::Approx(OrientationBins::centre_deg(minus90)));
  CHECK_FALSE(plain.direction_used);
  const Forest<DepthFeature> left(DepthFeature{}, 2, {one_leaf({0.1f, 0.9f})});
  const auto resolved = estimate_orientation(orientation, d.view(), kTorsoGroups, {}, &left);
  CHECK(resolved.direction_used);
  CHECK(resolved.direction_log_odds > 0);
  CHECK(resolved.orientation_deg == doctest::Approx(OrientationBins::centre_deg(plus90)));
  // a "turned right" forest keeps -90; the option turns the forest off
  const Forest<DepthFeature> right(DepthFeature{}, 2, {one_leaf({0.9f, 0.1f})});
  CHECK(estimate_orientation(orientation, d.view(), kTorsoGroups, {}, &right).orientation_deg == doctest::Approx(plain.orientation_deg));
  OrientationOptions off;
  off.use_direction = false;
  CHECK(estimate_orientation(orientation, d.view(), kTorsoGroups, off, &left).orientation_deg == doctest::Approx(plain.orientation_deg));
  // a person facing the camera is not asked about its direction
  std::vector<float> facing(std::size_t(kNumOrientationGroups * B), 0.f);
  facing[std::size_t(0 * B + OrientationBins::bin(-10.f))] = 1.f;
  const Forest<DepthFeature> facing_forest(DepthFeature{}, kNumOrientationGroups * B, {one_leaf(facing)});
  CHECK_FALSE(estimate_orientation(facing_forest, d.view(), kTorsoGroups, {}, &left).direction_used);
  // a direction forest with other leaves is refused, a bad option too
  const Forest<DepthFeature> wrong(DepthFeature{}, 3, {one_leaf({0.3f, 0.3f, 0.4f})});
  CHECK_THROWS_AS((void)estimate_orientation(orientation, d.view(), kTorsoGroups, {}, &wrong), InputError);
  OrientationOptions bad;
  bad.direction_min_deg = 130;
  CHECK_THROWS_AS((void)estimate_orientation(orientation, d.view(), kTorsoGroups, bad, &left), ConfigError);
}

TEST_CASE("orientation: the part classifier's side evidence joins the direction forest's") {
  // The same -90 / +90 histogram. A 3-part classifier whose every pixel is
  // 80 % part 0 (+1: turned left), 20 % part 1 (-1), part 2 neutral: mean side
  // evidence +0.6.
  const MirroredProfile pm;
  const auto& orientation = pm.orientation;
  const auto& d = pm.depth;
  const int minus90 = pm.minus90, plus90 = pm.plus90;
  const auto one_leaf = single_leaf_tree;
  const Forest<DepthFeature> parts(DepthFeature{}, 3, {one_leaf({0.8f, 0.2f, 0.f})});
  const std::array<float, 3> sign = {1, -1, 0};
  const PartSideEvidence sides{&parts, sign};
  // alone, it moves the estimate to +90
  const auto alone = estimate_orientation(orientation, d.view(), kTorsoGroups, {}, nullptr, sides);
  CHECK(alone.direction_used);
  CHECK(alone.part_side == doctest::Approx(0.6));
  CHECK(alone.orientation_deg == doctest::Approx(OrientationBins::centre_deg(plus90)));
  // against a direction forest: the mean log odds of p(left) = 0.4 is
  // log(0.42 / 0.62) = -0.39 per pixel, and 0.75 x 0.6 = 0.45 outweighs it;
  // with half the weight it does not
  const Forest<DepthFeature> weak_right(DepthFeature{}, 2, {one_leaf({0.6f, 0.4f})});
  CHECK(estimate_orientation(orientation, d.view(), kTorsoGroups, {}, &weak_right, sides).orientation_deg ==
        doctest::Approx(OrientationBins::centre_deg(plus90)));
  OrientationOptions half;
  half.part_side_weight = 0.375f;
  CHECK(estimate_orientation(orientation, d.view(), kTorsoGroups, half, &weak_right, sides).orientation_deg ==
        doctest::Approx(OrientationBins::centre_deg(minus90)));
  // weight 0 ignores it (and leaves part_side at 0)
  OrientationOptions off;
  off.part_side_weight = 0;
  const auto ignored = estimate_orientation(orientation, d.view(), kTorsoGroups, off, nullptr, sides);
  CHECK_FALSE(ignored.direction_used);
  CHECK(ignored.part_side == 0);
  // signs that do not match the leaves, or a bad weight, are refused
  const std::array<float, 2> short_sign = {1, -1};
  CHECK_THROWS_AS((void)estimate_orientation(orientation, d.view(), kTorsoGroups, {}, nullptr, PartSideEvidence{&parts, short_sign}), InputError);
  OrientationOptions bad;
  bad.part_side_weight = -1;
  CHECK_THROWS_AS((void)estimate_orientation(orientation, d.view(), kTorsoGroups, bad, nullptr, sides), ConfigError);
  // the body-part signs: right parts +1, left parts -1, by name
  for (int k = 0; k < kNumBodyParts; ++k) {
    const auto name = kBodyPartNames[std::size_t(k)];
    CHECK(kPartTurnedLeftSign[std::size_t(k)] == (name.find("right") != std::string_view::npos ? 1.f : -1.f));
  }
}

TEST_CASE("orientation: a side model decides a profile's side from per-group evidence") {
  // The -90 / +90 histogram again, with part sides (ProfileWithSides).
  const ProfileWithSides f;
  const auto& [pm, parts, weak_right, sign, group, minus90, plus90] = f;
  auto run = [&](const SideModel* m, const OrientationOptions& o = {}) { return f.run(m, o); };
  const auto features_only = run(nullptr);
  REQUIRE(features_only.side_features.size() == 4);
  CHECK(features_only.side_features[0] == doctest::Approx(-0.08));
  CHECK(features_only.side_features[1] == doctest::Approx(-0.02));
  CHECK(features_only.side_features[2] == doctest::Approx(0.8));
  CHECK(features_only.side_features[3] == doctest::Approx(-0.2));
  CHECK(features_only.orientation_deg == doctest::Approx(plus90));  // the fixed rule: 0.75 x 0.6 outweighs -0.39
  // a model that reads the direction forest only goes with it; one that
  // reads group 0's part side, or only a bias, goes the other way
  const SideModel by_direction{{1, 1, 0, 0}, 0};
  const SideModel by_parts{{0, 0, 1, 0}, 0};
  const SideModel by_bias{{0, 0, 0, 0}, 1};
  const auto d = run(&by_direction);
  CHECK(d.side_score == doctest::Approx(-0.1));
  CHECK(d.orientation_deg == doctest::Approx(minus90));
  CHECK(run(&by_parts).orientation_deg == doctest::Approx(plus90));
  CHECK(run(&by_parts).side_score == doctest::Approx(0.8));
  CHECK(run(&by_bias).orientation_deg == doctest::Approx(plus90));
  // the model is used even when the fixed rule's part weight is 0
  OrientationOptions off;
  off.part_side_weight = 0;
  CHECK(run(&by_direction, off).orientation_deg == doctest::Approx(minus90));
  CHECK(run(&by_parts, off).orientation_deg == doctest::Approx(plus90));
  // a model for other groups, groups that do not match the parts, or a model without a part forest are refused
  const SideModel three{{0, 0, 0, 0, 0, 0}, 0};
  CHECK_THROWS_AS((void)run(&three), InputError);
  const std::array<int, 2> short_group = {0, 1};
  CHECK_THROWS_AS((void)estimate_orientation(pm.orientation, pm.depth.view(), kTorsoGroups, {}, &weak_right, PartSideEvidence{&parts, sign, short_group}),
                  InputError);
  CHECK_THROWS_AS((void)estimate_orientation(pm.orientation, pm.depth.view(), kTorsoGroups, {}, &weak_right, PartSideEvidence{nullptr, {}, {}, &by_parts}),
                  InputError);
  CHECK_THROWS_AS((void)by_parts.score(std::array<float, 2>{1, 2}), InputError);
}

TEST_CASE("fit_side_model learns a linear side rule and refuses bad rows") {
  // turned left when 2 a - c + noise > 0; b and d are noise
  Rng rng(11);
  auto rows = [&](int n, std::vector<std::vector<float>>& x, std::vector<int>& y) {
    for (int i = 0; i < n; ++i) {
      std::vector<float> r(4);
      for (auto& v : r) v = float(rng.normal(0.0, 1.0));
      r[2] *= 0.01f;  // features of very different scales
      x.push_back(r);
      y.push_back(2 * r[0] - 100 * r[2] + 0.3 * rng.normal(0.0, 1.0) > 0);
    }
  };
  std::vector<std::vector<float>> x, xt;
  std::vector<int> y, yt;
  rows(400, x, y);
  rows(400, xt, yt);
  const auto m = fit_side_model(x, y);
  REQUIRE(m.groups() == 2);
  CHECK(m.weights[0] > 0);
  CHECK(m.weights[2] < 0);
  CHECK(std::abs(m.weights[1]) < 0.2 * m.weights[0]);
  int right = 0;
  for (std::size_t i = 0; i < xt.size(); ++i) right += (m.score(xt[i]) > 0) == bool(yt[i]);
  CHECK(right >= 380);  // 95 % of held-out rows
  // bad rows
  CHECK_THROWS_AS((void)fit_side_model(std::vector<std::vector<float>>{}, std::vector<int>{}), InputError);
  CHECK_THROWS_AS((void)fit_side_model(x, std::vector<int>(3, 1)), InputError);
  CHECK_THROWS_AS((void)fit_side_model(std::vector<std::vector<float>>{{1, 2, 3}, {1, 2, 3}}, std::vector<int>{0, 1}), InputError);
  CHECK_THROWS_AS((void)fit_side_model(std::vector<std::vector<float>>{{1, 2}, {1, 2, 3, 4}}, std::vector<int>{0, 1}), InputError);
  CHECK_THROWS_AS((void)fit_side_model(x, std::vector<int>(x.size(), 1)), InputError);
  auto xn = x;
  xn[5][1] = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS((void)fit_side_model(xn, y), InputError);
  // the trainer refuses an empty set of people
  CHECK_THROWS_AS((void)train_side_model(tiny_model(), generator(), 0, 0, 1), ConfigError);
}

TEST_CASE("side descriptor: normalised, empty without a person, mirrored with the image") {
  using D = SideDescriptor;
  const auto& f = tiny_model().parts.feature();
  const BodyPartClassifier clf(tiny_model());
  // no person: all zeros
  const DepthImageMm empty(64, 48, 0);
  const Mask none(64, 48, 0);
  const auto zero = side_descriptor(clf.prepare(empty.view(), none.view()).view(), f);
  REQUIRE(zero.size() == std::size_t(D::kSize));
  CHECK(std::all_of(zero.begin(), zero.end(), [](float x) { return x == 0.f; }));
  auto s = generator().sample(31);
  const auto a = side_descriptor(clf.prepare(s.frame.depth_mm.view(), s.frame.mask.view()).view(), f);
  double sq = 0;
  for (float x : a) sq += double(x) * double(x);
  CHECK(sq == doctest::Approx(1.0).epsilon(1e-4));  // Hellinger: the square roots of shares
  // the image mirror: cells mirrored in x, directions reflected about the
  // vertical (bins b -> mirrored_bin(b)), up to the pixels on a cell border
  mirror_frame(s.frame.depth_mm, s.frame.mask);
  const auto m = side_descriptor(clf.prepare(s.frame.depth_mm.view(), s.frame.mask.view()).view(), f);
  double dot = 0, diff = 0;
  for (int cy = 0; cy < D::kCellsY; ++cy)
    for (int cx = 0; cx < D::kCellsX; ++cx)
      for (int b = 0; b < D::kBins; ++b) {
        const float x = a[std::size_t(D::index(cx, cy, b))], y = m[std::size_t(D::index(D::kCellsX - 1 - cx, cy, D::mirrored_bin(b)))];
        dot += double(x) * double(y);
        diff = std::max(diff, double(std::abs(x - y)));
      }
  CHECK(dot > 0.98);
  CHECK(diff < 0.1);
  // without the reflection the two are different people
  double plain = 0;
  for (std::size_t i = 0; i < a.size(); ++i) plain += double(a[i]) * double(m[i]);
  CHECK(plain < dot - 0.1);
  for (int b = 0; b < D::kBins; ++b) CHECK(D::mirrored_bin(D::mirrored_bin(b)) == b);
  // a frame and mask of different sizes cannot be mirrored
  Mask small(8, 8, 0);
  CHECK_THROWS_AS(mirror_frame(s.frame.depth_mm, small), InputError);
}

TEST_CASE("orientation: a side model with the descriptor reads it after the group features") {
  using D = SideDescriptor;
  const ProfileWithSides f;
  const auto& pm = f.pm;
  const float minus90 = f.minus90, plus90 = f.plus90;
  auto run = [&](const SideModel* m) { return f.run(m); };
  // the group features say "turned right" (direction weights only); the
  // descriptor's weights, all +1 (its features are >= 0 and not all 0), outvote them
  SideModel with{std::vector<float>(4 + std::size_t(D::kSize), 1.f), 0, std::uint32_t(D::kSize)};
  with.weights[2] = with.weights[3] = 0;
  with.weights[0] = with.weights[1] = 1;
  REQUIRE(with.groups() == 2);
  const auto e = run(&with);
  REQUIRE(e.side_features.size() == 4 + std::size_t(D::kSize));
  const auto d = side_descriptor(pm.depth.view(), pm.orientation.feature());
  CHECK(std::equal(d.begin(), d.end(), e.side_features.begin() + 4));
  double sum = 0;
  for (float x : d) sum += x;
  CHECK(e.side_score == doctest::Approx(sum - 0.1).epsilon(1e-4));
  CHECK(e.orientation_deg == doctest::Approx(plus90));
  for (std::size_t i = 4; i < with.weights.size(); ++i) with.weights[i] = -1.f;
  CHECK(run(&with).orientation_deg == doctest::Approx(minus90));
  // a descriptor of another size is refused, by the estimate and by the fit
  SideModel odd{std::vector<float>(4 + 10, 0.f), 0, 10};
  CHECK_THROWS_AS((void)run(&odd), InputError);
  const std::vector<std::vector<float>> rows = {std::vector<float>(2 + std::size_t(D::kSize), 0.5f), std::vector<float>(2 + std::size_t(D::kSize), 0.25f)};
  CHECK_THROWS_AS((void)fit_side_model(rows, std::vector<int>{0, 1}, 1e-2, 50, 10u), InputError);
  const auto fitted = fit_side_model(rows, std::vector<int>{0, 1}, 1e-2, 50, std::uint32_t(D::kSize));
  CHECK(fitted.descriptor == std::uint32_t(D::kSize));
  CHECK(fitted.groups() == 1);
  CHECK(fitted.score(rows[1]) > fitted.score(rows[0]));  // row 1 is turned left
}

TEST_CASE("a small direction forest tells rendered profiles turned left from turned right") {
  BodyPartDataOptions o = small_data();
  o.seed = 23;
  const BodyPartDataGenerator gen(o);
  BodyPartTrainOptions t = tiny_training();
  t.orientation_frames = 400;
  t.direction_frames = 400;
  t.orientation_pixels_per_frame = 60;
  t.direction.num_trees = 2;
  t.direction.max_depth = 14;
  t.direction.num_features = 40;
  const auto direction = train_direction_forest(gen, t);
  REQUIRE(direction.leaf_dim() == 2);
  // held-out profiles: the summed log odds point to the right side
  o.seed = 29;
  o.yaw_min_deg = 60;
  o.yaw_max_deg = 120;
  const BodyPartDataGenerator test_gen(o);
  const DepthFeature f;
  int right = 0, asked = 0;
  for (std::size_t i = 0; i < 24; ++i) {
    const auto s = test_gen.sample(i);
    const bool mirror = i % 2 == 1;  // half of them turned the other way: the mirror image
    auto prepared = f.prepare_depth(s.frame.depth_mm.view(), s.frame.mask.view());
    if (mirror) prepared = forest::detail::mirrored(prepared);
    double lo = 0;
    for (int v = 0; v < prepared.height(); v += 2)
      for (int u = 0; u < prepared.width(); u += 2)
        if (f.is_foreground(prepared(u, v))) {
          const auto p = direction.predict(f.query(prepared.view(), u, v));
          lo += std::log((p[1] + 0.02) / (p[0] + 0.02));
        }
    ++asked;
    right += (lo > 0) == !mirror;  // unmirrored people are turned left (orientation > 0)
  }
  MESSAGE("small direction forest: " << right << "/" << asked << " held-out profiles on the right side");
  CHECK(right >= asked * 2 / 3);  // chance: half
}

TEST_CASE("orientation of rendered people at known yaws") {
  // People within +-60 degrees of facing the camera (the profile views need
  // the full model, see eval-orientation), a small orientation forest.
  BodyPartDataOptions o = small_data();
  o.yaw_min_deg = -60;
  o.yaw_max_deg = 60;
  o.seed = 17;
  const BodyPartDataGenerator gen(o);
  BodyPartTrainOptions t = tiny_training();
  t.frames = 100;
  t.calibration_frames = 0;
  t.parts.num_trees = 1;
  t.parts.max_depth = 4;
  t.orientation.num_trees = 2;
  t.orientation.max_depth = 12;
  t.orientation.num_features = 40;
  t.orientation_frames = 200;
  t.train_side = false;  // too few profiles among these people: train_side_model would refuse
  const BodyPartClassifier clf(train_body_part_model(gen, t));
  REQUIRE(clf.has_orientation());
  double err = 0;
  int valid = 0, frames = 0;
  for (std::size_t i = 0; i < 10; ++i) {
    const auto s = gen.sample(7000 + i);
    const auto est = clf.estimate_orientation(s.frame.depth_mm.view(), s.frame.mask.view());
    ++frames;
    if (!est.valid) continue;
    ++valid;
    err += std::abs(est.orientation_deg - s.orientation_deg);
  }
  MESSAGE("small orientation forest: " << valid << "/" << frames << " valid, mean error " << err / std::max(1, valid) << " deg");
  CHECK(valid >= 9);
  // a guess (uniform over the 120 degrees) would be 40 degrees off on average
  CHECK(err / valid < 15);
}

TEST_CASE("orientation training: crops keep every feature response, mirrors swap the torso sides") {
  const auto s = generator().sample(3);
  const DepthFeature f;
  const auto prepared = f.prepare_depth(s.frame.depth_mm.view(), s.frame.mask.view());
  const auto crop = forest::detail::crop_person(f, prepared);
  REQUIRE(crop.depth.width() > 10);
  REQUIRE(crop.depth.height() > 20);
  CHECK(crop.depth.width() < prepared.width());
  Rng rng(5);
  int compared = 0;
  for (int v = 0; v < crop.depth.height(); v += 7)
    for (int u = 0; u < crop.depth.width(); u += 3) {
      if (!f.is_foreground(crop.depth(u, v))) continue;
      for (int k = 0; k < 4; ++k, ++compared) {
        const auto p = f.sample(rng);
        CHECK(f.response(p, f.query(crop.depth.view(), u, v)) == f.response(p, f.query(prepared.view(), u + crop.u0, v + crop.v0)));
      }
    }
  CHECK(compared > 100);
  const auto m = forest::detail::mirrored(crop.depth);
  CHECK(m(0, 3) == crop.depth(crop.depth.width() - 1, 3));
  CHECK(m(crop.depth.width() - 2, 9) == crop.depth(1, 9));
  // left / right torso quadrants swap, head, arms and legs stay
  CHECK(forest::detail::mirrored_group(kOrientationGroupOf[int(BodyPart::torso_upper_left)]) == kOrientationGroupOf[int(BodyPart::torso_upper_right)]);
  CHECK(forest::detail::mirrored_group(kOrientationGroupOf[int(BodyPart::torso_lower_right)]) == kOrientationGroupOf[int(BodyPart::torso_lower_left)]);
  for (int g = 4; g < kNumOrientationGroups; ++g) CHECK(forest::detail::mirrored_group(g) == g);
  // an empty person crops to nothing
  CHECK(forest::detail::crop_person(f, DepthImageMm(8, 8, 10000)).depth.empty());
  BodyPartTrainOptions bad = tiny_training();
  bad.orientation_frames = 0;
  CHECK_THROWS_AS((void)train_orientation_forest(generator(), bad), ConfigError);
}

TEST_CASE("bad input gives an empty result or a clear error") {
  const BodyPartClassifier clf(tiny_model());
  const auto s = generator().sample(8000);
  const auto& K = s.frame.intrinsics;
  Mask empty(K.width, K.height, 0);
  CHECK_FALSE(clf.estimate_joints(s.frame.depth_mm.view(), empty.view(), K).has_value());
  DepthImageMm zero(K.width, K.height, 0);
  CHECK_FALSE(clf.estimate_joints(zero.view(), s.frame.mask.view(), K).has_value());
  CHECK_FALSE(clf.estimate_joints(zero.view(), MaskView{}, K).has_value());
  DepthImageM nan(K.width, K.height, std::numeric_limits<float>::quiet_NaN());
  CHECK_FALSE(clf.estimate_joints(nan.view(), s.frame.mask.view(), K).has_value());
  CHECK_FALSE(clf.estimate_orientation(zero.view(), s.frame.mask.view()).valid);
  Mask small(10, 10, 255);
  CHECK_THROWS_AS((void)clf.estimate_joints(s.frame.depth_mm.view(), small.view(), K), InputError);
  CHECK_THROWS_AS((void)clf.estimate_joints(s.frame.depth_mm.view(), s.frame.mask.view(), Intrinsics::kinect_vga()), InputError);
  CHECK_THROWS_AS(BodyPartClassifier(BodyPartModel{}), ConfigError);

  // model files: round trip, then truncated, foreign, wrong version
  const auto dir = test::temp_dir("body-parts");
  tiny_model().save(dir / "m.hbp");
  const auto back = BodyPartClassifier::load(dir / "m.hbp");
  const auto l1 = clf.label(s.frame.depth_mm.view(), s.frame.mask.view());
  const auto l2 = back.label(s.frame.depth_mm.view(), s.frame.mask.view());
  int same = 0, n = 0;
  for (std::size_t i = 0; i < l1.size(); ++i)
    if (l1.data()[i] != kNotPerson) ++n, same += l1.data()[i] == l2.data()[i];
  CHECK(same >= n * 99 / 100);  // 16-bit leaves: ties may flip
  for (int k = 0; k < 2; ++k) CHECK(back.model().joints.wa[std::size_t(k)] == tiny_model().joints.wa[std::size_t(k)]);
  std::string bytes;
  {
    std::ifstream in(dir / "m.hbp", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  REQUIRE(bytes.size() > 1000);
  {  // load and save again: the same bytes (no uninitialised padding, leaf counts that survive the round trip)
    BodyPartModel::load(dir / "m.hbp").save(dir / "m2.hbp");
    std::ifstream in(dir / "m2.hbp", std::ios::binary);
    const std::string again(std::istreambuf_iterator<char>(in), {});
    CHECK(again == bytes);
  }
  auto write = [&](const std::string& name, const std::string& b) {
    std::ofstream(dir / name, std::ios::binary) << b;
    return dir / name;
  };
  CHECK_THROWS_WITH_AS(BodyPartModel::load(write("cut.hbp", bytes.substr(0, bytes.size() / 2))), doctest::Contains("truncated"), FileError);
  CHECK_THROWS_AS(BodyPartModel::load(write("cut2.hbp", bytes.substr(0, bytes.size() - 2))), FileError);
  CHECK_THROWS_WITH_AS(BodyPartModel::load(write("foreign.hbp", "hello world, not a model at all")), doctest::Contains("magic"), FileError);
  std::string v2 = bytes;
  v2[8] = 9;
  CHECK_THROWS_WITH_AS(BodyPartModel::load(write("v9.hbp", v2)), doctest::Contains("version"), FileError);
  CHECK_THROWS_AS(BodyPartModel::load(dir / "missing.hbp"), FileError);
  // the side model round-trips; version-3 files (no descriptor size),
  // version-2 files (no side model: the same bytes without its sizes and
  // bias before the end marker) and version-1 files (no direction forest
  // either) still load
  REQUIRE_FALSE(tiny_model().side.empty());
  CHECK(back.model().side.weights == tiny_model().side.weights);
  CHECK(back.model().side.bias == tiny_model().side.bias);
  CHECK(back.model().side.descriptor == std::uint32_t(SideDescriptor::kSize));
  {
    BodyPartModel m = tiny_model();
    m.direction = {};
    m.side = {};
    m.save(dir / "v4.hbp");
    std::ifstream in(dir / "v4.hbp", std::ios::binary);
    std::string b(std::istreambuf_iterator<char>(in), {});
    // ... direction tree count (4 bytes), side weight count, descriptor size, bias (4 each), end marker
    const std::size_t end = b.size() - sizeof hamon::forest::detail::kEnd;
    std::string v3 = b.substr(0, end - 8) + b.substr(end - 4);
    v3[8] = 3;
    const auto three = BodyPartModel::load(write("v3.hbp", v3));
    CHECK(three.side.empty());
    CHECK(three.side.descriptor == 0);
    std::string v2 = b.substr(0, end - 12) + b.substr(end);
    v2[8] = 2;
    const auto two = BodyPartModel::load(write("v2.hbp", v2));
    CHECK(two.side.empty());
    CHECK(two.orientation.num_trees() == m.orientation.num_trees());
    std::string v1 = b.substr(0, end - 16) + b.substr(end);
    v1[8] = 1;
    const auto old = BodyPartModel::load(write("v1.hbp", v1));
    CHECK(old.direction.num_trees() == 0);
    CHECK(old.side.empty());
    CHECK(old.orientation.num_trees() == m.orientation.num_trees());
    // a side model of the wrong size, a descriptor of another size, or a
    // bias that is not finite, is refused
    std::string bad_size = b;
    bad_size[end - 12] = 3;
    CHECK_THROWS_WITH_AS(BodyPartModel::load(write("side3.hbp", bad_size)), doctest::Contains("side model"), FileError);
    std::string bad_descriptor = b;
    bad_descriptor[end - 8] = 5;
    CHECK_THROWS_WITH_AS(BodyPartModel::load(write("desc5.hbp", bad_descriptor)), doctest::Contains("side descriptor"), FileError);
    std::string nan_bias = b;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(nan_bias.data() + end - 4, &nan, 4);
    CHECK_THROWS_WITH_AS(BodyPartModel::load(write("sidenan.hbp", nan_bias)), doctest::Contains("side model"), FileError);
  }
  // a plain forest file is not a body-part model
  tiny_model().parts.save(dir / "plain.hrf");
  CHECK_THROWS_AS(BodyPartModel::load(dir / "plain.hrf"), FileError);

  BodyPartDataOptions bad = small_data();
  bad.height_min_m = 2.0;
  bad.height_max_m = 1.0;
  CHECK_THROWS_AS(BodyPartDataGenerator{bad}, ConfigError);
  BodyPartTrainOptions bt = tiny_training();
  bt.pixels_per_frame = 0;
  CHECK_THROWS_AS((void)train_body_part_model(generator(), bt), ConfigError);
}

TEST_CASE("training is deterministic for a seed whatever the thread count") {
  BodyPartTrainOptions t = tiny_training();
  t.frames = 12;
  t.calibration_frames = 3;
  t.pixels_per_frame = 100;
  t.parts.max_depth = 8;
  t.orientation.max_depth = 5;
  t.orientation_frames = 12;
  t.direction_frames = 12;
  t.threads = 1;
  std::size_t calls = 0;
  const auto a = train_body_part_model(generator(), t, [&](std::size_t, std::size_t, std::string_view) { ++calls; });
  t.threads = 2;
  const auto b = train_body_part_model(generator(), t);
  CHECK(calls > 12);
  REQUIRE(a.parts.num_trees() == b.parts.num_trees());
  for (std::size_t k = 0; k < a.parts.num_trees(); ++k) {
    CHECK(a.parts.tree(k).leaves == b.parts.tree(k).leaves);
    CHECK(a.parts.tree(k).nodes.size() == b.parts.tree(k).nodes.size());
  }
  REQUIRE(a.orientation.num_trees() == b.orientation.num_trees());
  for (std::size_t k = 0; k < a.orientation.num_trees(); ++k) CHECK(a.orientation.tree(k).leaves == b.orientation.tree(k).leaves);
  CHECK(a.joints.wa == b.joints.wa);
  CHECK(a.joints.w2 == b.joints.w2);
  CHECK(a.joints.zeta_m == b.joints.zeta_m);
}

TEST_CASE("PCL's people trees label a rendered person body-like") {
  HAMON_REQUIRE_DATA(dir, "pcl-people-forest");
  // PCL's trees were trained on VGA Kinect depth: render at VGA, facing the camera.
  BodyPartDataOptions o = small_data();
  o.intrinsics = Intrinsics::kinect_vga();
  o.yaw_min_deg = -20;
  o.yaw_max_deg = 20;
  o.distance_min_m = 2.2;
  o.distance_max_m = 2.8;
  o.sensor_noise = false;
  const BodyPartDataGenerator gen(o);
  const auto tree = read_pcl_tree(dir / "forest1_tree_20.txt.bz2");
  const PclPeopleForest forest({tree});
  int checked = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const auto s = gen.sample(i);
    DepthImageMm d(s.frame.depth_mm.width(), s.frame.depth_mm.height(), kPclBackgroundDepth);
    for (std::size_t p = 0; p < d.size(); ++p)
      if (s.frame.mask.data()[p] && s.frame.depth_mm.data()[p]) d.data()[p] = s.frame.depth_mm.data()[p];
    const auto lab = forest.label(d.view());
    double vh = 0, vf = 0;
    int nh = 0, nf = 0, body = 0, fg = 0;
    for (int v = 0; v < lab.height(); ++v)
      for (int u = 0; u < lab.width(); ++u) {
        if (d(u, v) == kPclBackgroundDepth) continue;
        ++fg;
        const auto l = lab(u, v);
        body += l < kPclNumParts;
        if (pcl_is_head(l)) vh += v, ++nh;
        if (pcl_is_foot(l)) vf += v, ++nf;
      }
    MESSAGE("PCL labels on person " << i << " (" << s.motion << "): head px " << nh << ", foot px " << nf << ", body " << body << "/" << fg);
    CHECK(body > fg / 2);
    if (nh > 20 && nf > 20) {
      CHECK(vh / nh < vf / nf);
      ++checked;
    }
  }
  CHECK(checked >= 2);
}

TEST_CASE("the committed model labels held-out rendered people and finds their joints") {
  const auto path = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "models" / "body_parts.hbp";
  if (!std::filesystem::exists(path)) {
    MESSAGE("skipped: no committed model at " << path.string());
    return;
  }
  const auto clf = BodyPartClassifier::load(path);
  REQUIRE(clf.has_orientation());
  BodyPartDataOptions o;
  o.seed = 4242;  // neither the training (1) nor the evaluation seeds
  o.num_shapes = 2;
  o.occluder_probability = 0;
  const BodyPartDataGenerator gen(o);
  int px = 0, coarse_ok = 0, joints = 0, near = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto s = gen.sample(i);
    const auto lab = clf.label(s.frame.depth_mm.view(), s.frame.mask.view());
    for (std::size_t k = 0; k < lab.size(); ++k)
      if (s.parts.data()[k] != kNotPerson && lab.data()[k] != kNotPerson)
        ++px, coarse_ok += kCoarsePartOf[s.parts.data()[k]] == kCoarsePartOf[lab.data()[k]];
    const auto est = clf.estimate_joints(s.frame.depth_mm.view(), s.frame.mask.view(), s.frame.intrinsics);
    REQUIRE(est.has_value());
    for (std::size_t j = 0; j < kJointCount; ++j, ++joints)
      near += est->skeleton.known(Joint(j)) && (est->skeleton.positions[j] - s.frame.joints_cam.positions[j]).norm() < 0.1f;
  }
  // the default is the free function over every group with the direction
  // forest and the part forest's side evidence; the torso option (seed 3.5's
  // rule) is the torso groups
  REQUIRE(clf.has_direction());
  BodyPartOptions torso;
  torso.orientation_all_groups = false;
  const BodyPartClassifier clf_torso(clf.model(), torso);
  const std::array<int, kNumOrientationGroups> every = {0, 1, 2, 3, 4, 5, 6};
  for (std::size_t i = 0; i < 4; ++i) {
    const auto si = gen.sample(i);
    const auto prepared = clf.prepare(si.frame.depth_mm.view(), si.frame.mask.view());
    const auto e = clf.estimate_orientation(si.frame.depth_mm.view(), si.frame.mask.view());
    const PartSideEvidence sides{&clf.model().parts, kPartTurnedLeftSign};
    CHECK(e.orientation_deg ==
          estimate_orientation(clf.model().orientation, prepared.view(), every, {}, &clf.model().direction, sides).orientation_deg);
    CHECK(clf_torso.estimate_orientation(si.frame.depth_mm.view(), si.frame.mask.view()).orientation_deg ==
          estimate_orientation(clf.model().orientation, prepared.view(), kTorsoGroups, {}, &clf.model().direction, sides).orientation_deg);
    REQUIRE(e.valid);
    MESSAGE("committed model orientation: true " << si.orientation_deg << ", estimated " << e.orientation_deg);
    CHECK(std::abs(e.orientation_deg - si.orientation_deg) < 30);
  }
  MESSAGE("committed model: 10-part accuracy " << double(coarse_ok) / px << ", joints within 0.1 m " << near << "/" << joints);
  CHECK(double(coarse_ok) / px > 0.65);
  CHECK(near > joints / 2);
}

TEST_CASE("leaf quantisation: counts sum to 65535 and stay within one count of the distribution") {
  std::vector<std::uint16_t> q;
  const std::vector<float> p = {0.5f, 0.25f, 0.125f, 0.f, 0.1f, 0.025f};
  forest::detail::quantise_leaf(p.data(), int(p.size()), q);
  REQUIRE(q.size() == p.size());
  long sum = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    sum += q[k];
    CHECK(std::abs(double(q[k]) - double(p[k]) * 65535.0) < 1.0);
  }
  CHECK(sum == 65535);
  CHECK(q[3] == 0);
  // thirds: 21845 each, nothing left over
  const std::vector<float> third(3, 1.f / 3.f);
  forest::detail::quantise_leaf(third.data(), 3, q);
  CHECK(q == std::vector<std::uint16_t>{21845, 21845, 21845});
  // an unnormalised leaf is normalised; an all-zero or NaN leaf stays zero
  const std::vector<float> two = {2.f, 2.f};
  forest::detail::quantise_leaf(two.data(), 2, q);
  CHECK(q[0] + q[1] == 65535);
  const std::vector<float> zero(4, 0.f), nan(2, std::numeric_limits<float>::quiet_NaN());
  forest::detail::quantise_leaf(zero.data(), 4, q);
  CHECK(q == std::vector<std::uint16_t>(4, 0));
  forest::detail::quantise_leaf(nan.data(), 2, q);
  CHECK(q == std::vector<std::uint16_t>(2, 0));
}

TEST_CASE("corrupted body-part model files: every truncation is a FileError, changed bytes never crash") {
  const auto dir = test::temp_dir("body-parts-corrupt");
  tiny_model().save(dir / "m.hbp");
  const auto n = test::check_corruptions(dir / "m.hbp", [](const auto& p) { (void)BodyPartModel::load(p); }, 128, 512);
  CHECK(n.truncated_loaded == 0);
  CHECK(n.changed > n.changed_loaded);
}
