// The laser leg detector: segmentation, Table 1 features (signed curvature),
// the forest classifier, post-processing, the obstacle map, multi-scanner
// merging and the people tracker.
#include <cmath>
#include <limits>

#include "hamon/core/random.hpp"
#include "hamon/detect/leg_detector.hpp"
#include "hamon/detect/leg_tracker.hpp"
#include "hamon/io/leg_bag.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::detect;

namespace {

struct Circle { Eigen::Vector2d c; double r; };
struct Segment { Eigen::Vector2d a, b; };

// Ray-casts a 270-degree scan (0.25 degree steps) of circles and segments
// seen from `sensor` (pose in the world), with Gaussian range noise.
Scan2D cast(const std::vector<Circle>& circles, const std::vector<Segment>& segs, Rng& rng, double noise = 0.005,
            const Pose2D& world_T_sensor = {}) {
  Scan2D s;
  s.angle_increment = 0.25 * M_PI / 180;
  s.angle_min = -135 * M_PI / 180;
  s.range_min = 0.05;
  s.range_max = 10;
  const std::size_t n = std::size_t(std::lround(270 / 0.25)) + 1;
  const Eigen::Vector2d o(world_T_sensor.x, world_T_sensor.y);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = s.angle(i) + world_T_sensor.yaw;
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double best = std::numeric_limits<double>::infinity();
    for (const auto& c : circles) {
      const Eigen::Vector2d oc = o - c.c;
      const double b = oc.dot(d), q = oc.squaredNorm() - c.r * c.r, disc = b * b - q;
      if (disc >= 0 && -b - std::sqrt(disc) > 0) best = std::min(best, -b - std::sqrt(disc));
    }
    for (const auto& g : segs) {
      const Eigen::Vector2d e = g.b - g.a;
      const double den = d.x() * (-e.y()) - d.y() * (-e.x());
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d w = g.a - o;
      const double t = (w.x() * (-e.y()) - w.y() * (-e.x())) / den, u = (d.x() * w.y() - d.y() * w.x()) / den;
      if (t > 0 && u >= 0 && u <= 1) best = std::min(best, t);
    }
    s.ranges.push_back(std::isfinite(best) ? float(best + rng.normal(0, noise)) : std::numeric_limits<float>::infinity());
  }
  return s;
}

LegCluster arc(double cx, double cy, double r, double from, double to, int n) {
  LegCluster c;
  for (int i = 0; i < n; ++i) {
    const double a = from + (to - from) * i / (n - 1);
    c.points.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a));
  }
  return c;
}

}  // namespace

TEST_CASE("segmentation splits at distance jumps and records neighbours") {
  Rng rng(1);
  // two legs in front of a wall
  const auto scan = cast({{{1.5, 0.1}, 0.06}, {{1.5, -0.15}, 0.06}}, {{{3, -4}, {3, 4}}}, rng, 0.002);
  auto all = segment_scan(scan, {.jump_m = 0.13, .min_points = 3, .max_points = 2000});
  REQUIRE(all.size() >= 3);
  int legs = 0;
  for (const auto& c : all) {
    if (c.centroid().x() < 2) {
      ++legs;
      CHECK(c.points.size() >= 4);
      CHECK(c.jump_prev > 1.0);  // the wall is ~1.5 m behind
      CHECK(c.jump_next > 0.13);
    }
  }
  CHECK(legs == 2);
  // the wall pieces beside the legs are occluded by them
  bool wall_occluded = false;
  for (const auto& c : all) wall_occluded = wall_occluded || (c.centroid().x() > 2.5 && c.occluded);
  CHECK(wall_occluded);
  // max_points drops the long wall segments
  for (const auto& c : segment_scan(scan, {.max_points = 100})) CHECK(c.points.size() <= 100);
  Scan2D bad = scan;
  bad.angle_increment = 0;
  CHECK_THROWS_AS(segment_scan(bad), InputError);
  CHECK_THROWS_AS(segment_scan(scan, {.jump_m = -1}), ConfigError);
}

TEST_CASE("features: circle, line and the sign of the mean curvature") {
  // A leg: the half of a 6 cm circle facing the scanner at the origin.
  const auto leg = arc(1.0, 0.0, 0.06, M_PI - 1.2, M_PI + 1.2, 12);
  const auto f = leg_features(leg);
  CHECK(f[kNumPoints] == 12);
  CHECK(f[kRadius] == doctest::Approx(0.06).epsilon(0.01));
  CHECK(f[kCircularity] < 1e-8);
  CHECK(f[kMeanCurvature] == doctest::Approx(1 / 0.06).epsilon(0.02));
  CHECK(f[kDistance] == doctest::Approx(0.95).epsilon(0.02));
  CHECK(f[kWidth] == doctest::Approx(2 * 0.06 * std::sin(1.2)).epsilon(1e-3));
  // The same arc hollow towards the scanner (a concave corner): same magnitude, opposite sign.
  const auto hollow = arc(0.9, 0.0, 0.06, -1.2, 1.2, 12);
  const auto g = leg_features(hollow);
  CHECK(g[kMeanCurvature] == doctest::Approx(-f[kMeanCurvature]).epsilon(1e-4));
  CHECK(g[kRadius] == doctest::Approx(f[kRadius]).epsilon(1e-4));
  // Point order does not flip the sign (scans run either way round).
  LegCluster rev = leg;
  std::reverse(rev.points.begin(), rev.points.end());
  CHECK(leg_features(rev)[kMeanCurvature] == doctest::Approx(f[kMeanCurvature]).epsilon(1e-4));
  // A straight wall piece: no curvature, no linear residual, inscribed angles of pi.
  LegCluster wall;
  for (int i = 0; i < 10; ++i) wall.points.emplace_back(2.0, -0.2 + 0.04 * i);
  const auto w = leg_features(wall);
  CHECK(w[kLinearity] < 1e-10);
  CHECK(std::abs(w[kMeanCurvature]) < 1e-6);
  CHECK(w[kInscribedAngleMean] == doctest::Approx(M_PI).epsilon(1e-6));
  CHECK(w[kInscribedAngleVar] < 1e-6);
  CHECK(w[kLength] == doctest::Approx(0.36).epsilon(1e-6));
  CHECK(w[kBoundaryLength] == doctest::Approx(0.36).epsilon(1e-6));
  CHECK(w[kBoundaryRegularity] < 1e-6);
}

TEST_CASE("features of a scan: the nearest leg-sized partner and the crowd within a metre") {
  // two legs 0.25 m apart, a third leg-sized cluster 0.9 m away, a wall (too wide to be a partner) 0.2 m
  // from the first leg, and a lone leg 3 m off
  const auto a = arc(1.5, 0.0, 0.06, M_PI - 1.2, M_PI + 1.2, 12);
  const auto b = arc(1.5, 0.25, 0.06, M_PI - 1.2, M_PI + 1.2, 12);
  const auto c = arc(1.5, -0.9, 0.06, M_PI - 1.2, M_PI + 1.2, 12);
  LegCluster wall;
  for (int i = 0; i <= 40; ++i) wall.points.push_back({1.6, -1.0 + 0.05 * i});  // its centroid 0.16 m from a
  const auto lone = arc(1.0, 3.0, 0.06, M_PI - 1.2, M_PI + 1.2, 12);
  const std::vector<LegCluster> scan = {a, b, c, wall, lone};
  const auto rows = leg_features(scan);
  REQUIRE(rows.size() == 5);
  const double ab = (a.centroid() - b.centroid()).norm(), ac = (a.centroid() - c.centroid()).norm();
  REQUIRE((a.centroid() - wall.centroid()).norm() < ab);
  CHECK(rows[0][kPartnerDist] == doctest::Approx(ab).epsilon(1e-5));        // b, not the nearer wall
  CHECK(rows[1][kPartnerDist] == doctest::Approx(ab).epsilon(1e-5));
  CHECK(rows[2][kPartnerDist] == doctest::Approx(ac).epsilon(1e-5));
  CHECK(rows[4][kPartnerDist] == doctest::Approx(kLegJumpCapM));           // nobody within the cap
  CHECK(rows[0][kNeighbours] == 3);                                        // b, c and the wall's centroid
  CHECK(rows[4][kNeighbours] == 0);
  // the per-cluster features are those of the cluster alone; a cluster alone has no partner, no crowd
  for (int k = 0; k < kPartnerDist; ++k) CHECK(rows[0][std::size_t(k)] == leg_features(a)[std::size_t(k)]);
  CHECK(leg_features(a)[kPartnerDist] == doctest::Approx(kLegJumpCapM));
  CHECK(leg_features(a)[kNeighbours] == 0);
  CHECK(leg_features(std::vector<LegCluster>{a}) == std::vector<LegFeatureRow>{leg_features(a)});
  CHECK(leg_features(std::vector<LegCluster>{}).empty());
  // the order of the clusters does not matter
  const std::vector<LegCluster> reversed(scan.rbegin(), scan.rend());
  const auto rrows = leg_features(reversed);
  for (std::size_t i = 0; i < rows.size(); ++i) CHECK(rrows[rows.size() - 1 - i] == rows[i]);
}

TEST_CASE("training rows of a scan: annotated legs from the scan's own rows, the rest left out; an empty room all non-legs") {
  Rng r(4);
  const auto scan = cast({{{1.5, 0.0}, 0.06}, {{1.8, -0.4}, 0.06}}, {{{3.0, -6}, {3.0, 6}}}, r, 0.0);
  const auto clusters = segment_scan(scan);
  const auto features = leg_features(clusters);
  REQUIRE(clusters.size() >= 3);
  std::size_t leg = clusters.size();
  for (std::size_t k = 0; k < clusters.size(); ++k)
    if ((clusters[k].centroid() - Eigen::Vector2d(1.5, 0.0)).norm() < 0.1) leg = k;
  REQUIRE(leg < clusters.size());
  std::vector<LegFeatureRow> rows;
  std::vector<std::uint8_t> labels;
  const std::vector<Eigen::Vector2d> annotated = {clusters[leg].centroid() + Eigen::Vector2d(0.02, 0.0)};
  add_annotated_leg_rows(scan, annotated, 0.1, rows, labels);
  REQUIRE(rows.size() == 1);  // the unannotated leg and the wall are left out
  CHECK(labels[0] == 1);
  CHECK(rows[0] == features[leg]);  // the scan's row, partner and neighbours included
  CHECK(rows[0][kPartnerDist] < 0.6);
  add_non_leg_rows(scan, rows, labels);
  REQUIRE(rows.size() == 1 + clusters.size());
  for (std::size_t k = 0; k < clusters.size(); ++k) {
    CHECK(labels[1 + k] == 0);
    CHECK(rows[1 + k] == features[k]);
  }
}

TEST_CASE("features: neighbour distances are nearer / farther and capped, whichever side the neighbour is on") {
  auto leg = arc(1.5, 0.0, 0.06, M_PI - 1.2, M_PI + 1.2, 12);
  leg.jump_prev = 0.3;  // the partner leg before it in beam order, a wall 2.5 m behind after it
  leg.jump_next = 2.5;
  const auto f = leg_features(leg);
  CHECK(f[kJumpNear] == doctest::Approx(0.3));
  CHECK(f[kJumpFar] == doctest::Approx(kLegJumpCapM));
  // the scan run the other way round (the partner after it): the same row
  LegCluster other = leg;
  std::swap(other.jump_prev, other.jump_next);
  std::reverse(other.points.begin(), other.points.end());
  const auto g = leg_features(other);
  for (int k = 0; k < kLegFeatureCount; ++k) CHECK(g[std::size_t(k)] == doctest::Approx(f[std::size_t(k)]).epsilon(1e-5));
  // a wall 6 m behind instead of 2.5 m: the room's size does not reach the features
  LegCluster far_wall = leg;
  far_wall.jump_next = 6.0;
  CHECK(leg_features(far_wall) == f);
  // in a ray-cast scan: the same pair of legs (one partly behind the other,
  // so they are neighbours in beam order) before a wall 1.5 m and 4 m behind them
  auto legs_before = [&](double wall_x) {
    std::vector<LegFeatureRow> rows;
    Rng r(3);
    for (const auto& c : segment_scan(cast({{{1.5, 0.0}, 0.06}, {{1.8, -0.12}, 0.06}}, {{{wall_x, -6}, {wall_x, 6}}}, r, 0.0)))
      if (c.centroid().x() < 2) rows.push_back(leg_features(c));
    return rows;
  };
  const auto near_wall = legs_before(3.0), far_room = legs_before(5.5);
  REQUIRE(near_wall.size() == 2);
  REQUIRE(far_room.size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    CHECK(near_wall[i][kJumpNear] < 0.5);  // the partner leg
    CHECK(near_wall[i][kJumpFar] == doctest::Approx(kLegJumpCapM));
    CHECK(near_wall[i] == far_room[i]);
  }
}

TEST_CASE("forest leg classifier on synthetic scans, saved and loaded") {
  Rng rng(5);
  std::vector<LegFeatureRow> rows;
  std::vector<std::uint8_t> labels;
  auto scene = [&](bool collect_into, std::vector<LegFeatureRow>& r, std::vector<std::uint8_t>& l) {
    // legs (r 4-8 cm) at random spots; clutter: corners (two segments), thin and wide boxes
    std::vector<Circle> circles;
    std::vector<Segment> segs;
    std::vector<Eigen::Vector2d> leg_centres;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d c(rng.uniform(0.8, 5), rng.uniform(-3, 3));
      circles.push_back({c, rng.uniform(0.04, 0.08)});
      leg_centres.push_back(c);
    }
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d c(rng.uniform(0.8, 5), rng.uniform(-3, 3));
      const double a = rng.uniform(0, M_PI), len = rng.uniform(0.1, 0.6);
      const Eigen::Vector2d d(std::cos(a), std::sin(a)), e(-std::sin(a), std::cos(a));
      segs.push_back({c, c + len * d});
      segs.push_back({c, c + len * e});
    }
    const auto scan = cast(circles, segs, rng, 0.01);
    const auto clusters = segment_scan(scan);
    const auto features = leg_features(clusters);
    for (std::size_t k = 0; k < clusters.size(); ++k) {
      double best = 1e9;
      for (const auto& c : leg_centres) best = std::min(best, (clusters[k].centroid() - c).norm());
      if (best > 0.05 && best < 0.3) continue;  // fragments of legs merged with clutter: ambiguous
      r.push_back(features[k]);
      l.push_back(best <= 0.05);
    }
    (void)collect_into;
  };
  for (int i = 0; i < 60; ++i) scene(true, rows, labels);
  auto opt = LegClassifier::default_options();
  opt.num_trees = 10;
  const auto clf = LegClassifier::train(rows, labels, opt);
  std::vector<LegFeatureRow> trows;
  std::vector<std::uint8_t> tlabels;
  for (int i = 0; i < 20; ++i) scene(false, trows, tlabels);
  std::size_t correct = 0;
  for (std::size_t i = 0; i < trows.size(); ++i) correct += (clf.probability(trows[i]) > 0.5) == bool(tlabels[i]);
  const double acc = double(correct) / double(trows.size());
  MESSAGE("synthetic leg/clutter accuracy " << acc << " on " << trows.size() << " clusters");
  CHECK(acc > 0.9);
  const auto dir = test::temp_dir("legs-clf");
  clf.save(dir / "legs.hrf");
  const auto back = LegClassifier::load(dir / "legs.hrf");
  for (std::size_t i = 0; i < 20 && i < trows.size(); ++i) CHECK(back.probability(trows[i]) == clf.probability(trows[i]));
  // a forest of the wrong shape is refused
  std::vector<float> x(30, 0.f);
  std::vector<std::uint16_t> y = {0, 1, 0, 1, 0, 1, 0, 1, 0, 1};
  const auto wrong = forest::train_forest(LegRowFeature({3}), forest::MatrixSamples(x, 3), forest::ClassHistogramObjective(y, 2), opt);
  CHECK_THROWS_AS(LegClassifier{wrong}, ConfigError);
  // a model over the same 18 columns but saved as a plain vector forest (as
  // hamon's leg models were before the neighbour features changed) is refused
  std::vector<float> x18(18 * 10, 0.f);
  const auto old = forest::train_forest(forest::VectorFeature({18}), forest::MatrixSamples(x18, 18), forest::ClassHistogramObjective(y, 2), opt);
  old.save(dir / "old-legs.hrf");
  CHECK_THROWS_AS(LegClassifier::load(dir / "old-legs.hrf"), FileError);
}

TEST_CASE("post-processing: probability, partner, persistence and the obstacle map") {
  LegFilter filter({.min_probability = 0.5, .require_partner = true, .partner_max_m = 0.8, .min_age = 2});
  std::vector<LegDetection> c = {{{1.0, 0.0}, 0.9}, {{1.0, 0.3}, 0.8}, {{3.0, 2.0}, 0.95}, {{1.2, 0.1}, 0.2}};
  // first scan: nothing old enough
  CHECK(filter.update(c).empty());
  // second scan: the pair survives, the lone leg and the low-probability one do not
  auto out = filter.update(c);
  REQUIRE(out.size() == 2);
  CHECK(out[0].age == 2);
  CHECK(out[0].position.x() == 1.0);
  // a jump far away restarts the age
  std::vector<LegDetection> moved = {{{5.0, 0.0}, 0.9}, {{5.0, 0.3}, 0.9}};
  CHECK(filter.update(moved).empty());

  // obstacle map: a 2 m x 2 m grid, 5 cm cells, origin at (-1, -1); a wall along x = 0.5
  Image<std::uint8_t> gray(40, 40, 255);
  for (int row = 0; row < 40; ++row) gray(30, row) = 0;  // column 30 -> x = -1 + 30.5 * 0.05 = 0.525
  const auto map = ObstacleMap::from_map_image(gray, 0.05, {-1, -1, 0});
  CHECK(map.occupied_near({0.52, 0.0}, 0.05));
  CHECK(!map.occupied_near({0.0, 0.0}, 0.1));
  // row 0 is the top (y = +1): an obstacle only in the top row is near y = 0.975
  Image<std::uint8_t> top(40, 40, 255);
  top(20, 0) = 0;
  const auto tmap = ObstacleMap::from_map_image(top, 0.05, {-1, -1, 0});
  CHECK(tmap.occupied_near({0.025, 0.975}, 0.03));
  CHECK(!tmap.occupied_near({0.025, -0.975}, 0.3));
  CHECK(!tmap.occupied_near({std::nan(""), 0.0}, 0.3));  // not finite, or far off the grid: no obstacle, no overflow
  CHECK(!tmap.occupied_near({1e30, -1e30}, 0.3));
  CHECK(tmap.occupied_near({0.025, 1.2}, 0.3));  // just off the top edge, within the radius of the obstacle
  LegFilter mf({.require_partner = false, .min_age = 1});
  std::vector<LegDetection> on_wall = {{{0.52, 0.2}, 0.9}, {{0.0, 0.2}, 0.9}};
  const auto kept = mf.update(on_wall, &map, Pose2D{});
  REQUIRE(kept.size() == 1);
  CHECK(kept[0].position.x() == 0.0);
  // the scan's pose in the map moves the candidates: shifted by +0.52 m the second lands on the
  // wall and the first leaves the map (unknown space is not an obstacle)
  LegFilter mf2({.require_partner = false, .min_age = 1});
  const auto shifted = mf2.update(on_wall, &map, Pose2D{0.52, 0, 0});
  REQUIRE(shifted.size() == 1);
  CHECK(shifted[0].position.x() == 0.52);
  CHECK_THROWS_AS(LegFilter({.min_probability = 2}), ConfigError);
}

TEST_CASE("post-processing with time stamps: the persistence distance follows the scan rate, and a gap restarts the ages") {
  const LegFilterOptions opt{.min_probability = 0.5, .min_age = 2};  // 2.25 m/s, floor 5 cm, gap 0.5 s
  auto leg_at = [](double x) { return std::vector<LegDetection>{{{x, 0.0}, 0.9}}; };
  // 40 Hz scanner: a cluster 0.2 m away in the next scan (8 m/s) is another object, not the same leg
  // moved; the untimed rule (0.3 m per scan, whatever the rate) continues it
  {
    LegFilter timed(opt), untimed(opt);
    CHECK(timed.update(leg_at(1.0), 10.0).empty());
    CHECK(untimed.update(leg_at(1.0)).empty());
    CHECK(timed.update(leg_at(1.2), 10.025).empty());
    CHECK(untimed.update(leg_at(1.2)).size() == 1);
    // a leg at walking speed (1.2 m/s: 3 cm per scan) continues
    LegFilter walk(opt);
    std::vector<LegDetection> out;
    for (int i = 0; i < 10; ++i) out = walk.update(leg_at(1.0 + 0.03 * i), 10.0 + 0.025 * i);
    REQUIRE(out.size() == 1);
    CHECK(out[0].age == 10);
    // the floor: a still leg whose centroid jitters by 4 cm continues even at 200 Hz
    LegFilter still(opt);
    still.update(leg_at(1.0), 0.0);
    CHECK(still.update(leg_at(1.04), 0.005).size() == 1);
  }
  // 5 Hz scanner: a swinging leg moves 0.4 m between scans (2 m/s); the untimed 0.3 m loses it
  {
    LegFilter timed(opt), untimed(opt);
    timed.update(leg_at(1.0), 0.0);
    untimed.update(leg_at(1.0));
    CHECK(timed.update(leg_at(1.4), 0.2).size() == 1);
    CHECK(untimed.update(leg_at(1.4)).empty());
  }
  // a gap of more than 0.5 s (scans dropped, the bags have gaps of 10-17 s) restarts every age
  {
    LegFilter f(opt);
    f.update(leg_at(1.0), 0.0);
    CHECK(f.update(leg_at(1.0), 0.1).size() == 1);
    CHECK(f.update(leg_at(1.0), 2.0).empty());
    CHECK(f.update(leg_at(1.0), 2.1).size() == 1);
  }
  // bad time stamps are errors that change nothing; reset() forgets the time
  {
    LegFilter f(opt);
    f.update(leg_at(1.0), 5.0);
    CHECK_THROWS_AS(f.update(leg_at(1.0), std::nan("")), InputError);
    CHECK_THROWS_AS(f.update(leg_at(1.0), 4.0), InputError);
    CHECK(f.update(leg_at(1.0), 5.1).size() == 1);  // the scan at 5.0 is still the previous one
    f.reset();
    CHECK(f.update(leg_at(1.0), 1.0).empty());
  }
  // time stamps left at 0 (or repeated): the fixed 0.3 m per scan, not the 5 cm floor
  {
    LegFilter f(opt);
    f.update(leg_at(1.0), 0.0);
    CHECK(f.update(leg_at(1.2), 0.0).size() == 1);
    CHECK(f.update(leg_at(1.45), 0.0).size() == 1);
  }
  // a NaN leg probability is dropped, not kept (NaN < threshold is false)
  {
    LegFilter f({.min_age = 1});
    CHECK(f.update({{{1.0, 0.0}, std::nan("")}}, 0.0).empty());
    // and so is a non-finite position, also before the obstacle map looks it up
    Image<std::uint8_t> gray(20, 20, 255);
    const auto map = ObstacleMap::from_map_image(gray, 0.05, {-0.5, -0.5, 0});
    CHECK(f.update({{{std::nan(""), 0.0}, 0.9}, {{0.1, std::numeric_limits<double>::infinity()}, 0.9}}, 0.1, &map).empty());
  }
  CHECK_THROWS_AS(LegFilter({.max_leg_speed_mps = 0}), ConfigError);
  CHECK_THROWS_AS(LegFilter({.max_gap_s = -1}), ConfigError);
}

TEST_CASE("two opposite scanners merge into one 360-degree scan") {
  Rng rng(3);
  // world: a leg in front (x = 2) and one behind (x = -2) of the base
  const std::vector<Circle> legs = {{{2, 0}, 0.06}, {{-2, 0.5}, 0.06}};
  const Pose2D front{0.3, 0, 0}, rear{-0.3, 0, M_PI};
  const auto s_front = cast(legs, {}, rng, 0.0, front), s_rear = cast(legs, {}, rng, 0.0, rear);
  const std::vector<Scan2D> scans = {s_front, s_rear};
  const std::vector<Pose2D> mounts = {front, rear};
  const auto merged = merge_scans(scans, mounts, 0.25 * M_PI / 180);
  const auto clusters = segment_scan(merged);
  REQUIRE(clusters.size() == 2);
  std::vector<Eigen::Vector2d> c = {clusters[0].centroid(), clusters[1].centroid()};
  std::sort(c.begin(), c.end(), [](auto& a, auto& b) { return a.x() < b.x(); });
  CHECK(c[0].x() == doctest::Approx(-1.95).epsilon(0.02));
  CHECK(c[0].y() == doctest::Approx(0.5).epsilon(0.05));
  CHECK(c[1].x() == doctest::Approx(1.95).epsilon(0.02));
  CHECK(std::abs(c[1].y()) < 0.02);
  CHECK_THROWS_AS(merge_scans(scans, std::vector<Pose2D>{front}, 0.01), InputError);
}

TEST_CASE("people tracker: pairs legs, confirms, follows with velocity, and lets go") {
  Rng rng(8);
  PeopleTracker tracker;
  std::vector<PersonTrack> out;
  // person A walks along +x at 1 m/s, person B stands; 15 Hz for 3 s
  for (int k = 0; k < 45; ++k) {
    const double t = k / 15.0;
    const double ax = 1.0 + t, swing = 0.15 * std::sin(6 * t);
    std::vector<LegDetection> legs = {{{ax + swing + rng.normal(0, 0.02), 0.1}, 0.9},
                                      {{ax - swing + rng.normal(0, 0.02), -0.1}, 0.9},
                                      {{3.0 + rng.normal(0, 0.02), 2.1}, 0.9},
                                      {{3.0 + rng.normal(0, 0.02), 1.8}, 0.9}};
    if (k % 7 == 3) legs.pop_back();  // an occluded leg now and then
    out = tracker.update(t, legs);
  }
  REQUIRE(out.size() == 2);
  CHECK(out[0].id != out[1].id);
  const auto& a = out[0].position().y() < 1 ? out[0] : out[1];
  const auto& b = out[0].position().y() < 1 ? out[1] : out[0];
  CHECK(a.position().x() == doctest::Approx(1.0 + 44 / 15.0).epsilon(0.05));
  CHECK(a.velocity().x() == doctest::Approx(1.0).epsilon(0.25));
  CHECK(std::abs(b.velocity().norm()) < 0.3);
  CHECK(b.position().y() == doctest::Approx(1.95).epsilon(0.05));
  const int id_a = a.id;
  // A disappears for 2 s: its track dies; B stays
  for (int k = 45; k < 75; ++k) {
    const double t = k / 15.0;
    std::vector<LegDetection> legs = {{{3.0, 2.1}, 0.9}, {{3.0, 1.8}, 0.9}};
    out = tracker.update(t, legs);
  }
  REQUIRE(out.size() == 1);
  CHECK(out[0].id != id_a);
  // a lone doubtful leg (p = 0.6: log-odds 0.41 + bias 1.5 - lone penalty 2.5 < 0) never creates a person
  PeopleTracker t2;
  for (int k = 0; k < 45; ++k) {
    std::vector<LegDetection> one = {{{1.0, 1.0}, 0.6}};
    CHECK(t2.update(k / 15.0, one).empty());
  }
  CHECK_THROWS_AS(t2.update(0.0, {}), InputError);  // time went backwards
  // a confident lone leg (p = 0.9: 2.2 + 1.5 - 2.5 = 1.2 a scan) does once it has lasted 6 scans (a person
  // whose other leg stays hidden); with lone_leg_births off, or the hits rule, it never does
  auto first_confirmed = [](PeopleTrackerOptions o, double p) {
    PeopleTracker t(o);
    for (int k = 0; k < 45; ++k)
      if (!t.update(k / 15.0, std::vector<LegDetection>{{{1.0, 1.0}, p}}).empty()) return k + 1;
    return 0;
  };
  CHECK(first_confirmed({}, 0.9) == 6);
  CHECK(first_confirmed({.lone_leg_births = false}, 0.9) == 0);
  CHECK(first_confirmed({.confirm_rule = PeopleTrackerOptions::ConfirmRule::hits, .lone_leg_births = false}, 0.9) == 0);
  PeopleTrackerOptions earlier;
  CHECK(&earlier.use_hits_rule() == &earlier);
  CHECK(earlier.confirm_rule == PeopleTrackerOptions::ConfirmRule::hits);
  CHECK(!earlier.lone_leg_births);
  CHECK(earlier.confirm_hits == PeopleTrackerOptions{}.confirm_hits);
  CHECK(first_confirmed(earlier, 0.9) == 0);
}

TEST_CASE("people tracker: both legs confirm a person after three scans; a track updated by lone legs needs confident ones") {
  // score rule: evidence = each leg's log-odds + 1.5, a lone leg - 2.5; confirmed at 3 updates and 7
  const PeopleTrackerOptions hits{.confirm_rule = PeopleTrackerOptions::ConfirmRule::hits};
  auto scans_to_confirm = [](PeopleTrackerOptions o, double p_pair, double p_lone) {
    PeopleTracker t(o);
    for (int k = 0; k < 30; ++k) {
      std::vector<LegDetection> legs = {{{2.0, 0.15}, k == 0 ? p_pair : p_lone}};
      if (k == 0 || p_lone < 0) legs.push_back({{2.0, -0.15}, p_pair});  // a pair first; then one leg, or pairs
      if (p_lone < 0) legs[0].probability = p_pair;
      if (!t.update(k / 15.0, legs).empty()) return k + 1;
    }
    return 0;
  };
  // pairs all along: three scans at any probability (a pair brings at least 2 x 1.5)
  for (const double p : {0.5, 0.7, 0.95, 1.0}) {
    CHECK(scans_to_confirm({}, p, -1) == 3);
    CHECK(scans_to_confirm(hits, p, -1) == 3);
  }
  CHECK(scans_to_confirm({.confirm_score = 30}, 0.95, -1) == 4);  // 8.9 a scan
  // born from a doubtful pair (0.6: 3.8), then one doubtful leg (0.6: -0.6 a scan): never, where the hits
  // rule confirms at the third scan; one confident leg (0.95: 1.9 a scan) confirms at the third too
  CHECK(scans_to_confirm({}, 0.6, 0.6) == 0);
  CHECK(scans_to_confirm(hits, 0.6, 0.6) == 3);
  CHECK(scans_to_confirm({}, 0.6, 0.95) == 3);
  // a forest's 1.0 is clamped to 0.99, and a NaN probability counts as 0.5, not as poison in the score
  CHECK(leg_log_odds(0.5) == doctest::Approx(0.0));
  CHECK(leg_log_odds(1.0) == doctest::Approx(std::log(99.0)));
  CHECK(leg_log_odds(std::nan("")) == 0.0);
  // a leg at a non-finite position is no measurement: no NaN track, and its neighbour is a lone leg
  const double nan = std::nan("");
  const std::vector<LegDetection> bad = {{{nan, 0.0}, 0.9}, {{2.0, 0.1}, 0.9}, {{2.0, -0.1}, 0.9}, {{1.0, nan}, 0.9}};
  const auto meas = pair_legs(bad, 0.8);
  REQUIRE(meas.size() == 1);
  CHECK(meas[0].pair);
  CHECK(meas[0].position.allFinite());
  PeopleTracker nan_legs;
  for (int k = 0; k < 10; ++k)
    for (const auto& tr : nan_legs.update(k / 15.0, std::vector<LegDetection>{{{nan, nan}, 0.99}, {{3.0, 0.0}, 0.99}})) CHECK(tr.position().allFinite());
  for (const auto& tr : nan_legs.all_tracks()) CHECK(tr.state.allFinite());
  CHECK_THROWS_AS(PeopleTracker({.confirm_score = std::nan("")}), ConfigError);
}

TEST_CASE("filter + tracker: a person seen on one leg for 1.5 s stays tracked; the partner rule loses them") {
  // A person walks along +x at 0.8 m/s, 15 Hz. From 1 s to 2.5 s one leg is
  // hidden behind the other (one detection only). A clutter leg stands 2 m away.
  auto run = [](const LegFilterOptions& fo) {
    LegFilter filter(fo);
    PeopleTracker tracker;
    int tracked_while_hidden = 0, ids = 0, last_id = -1;
    std::vector<PersonTrack> out;
    for (int k = 0; k < 60; ++k) {
      const double t = k / 15.0, x = 1.0 + 0.8 * t;
      std::vector<LegDetection> legs = {{{x + 0.1, 0.1}, 0.9}, {{4.0, -2.0}, 0.6}};  // a doubtful clutter leg
      const bool hidden = t >= 1.0 && t < 2.5;
      if (!hidden) legs.push_back({{x - 0.1, -0.1}, 0.9});
      out = tracker.update(t, filter.update(legs));
      for (const auto& tr : out)
        if ((tr.position() - Eigen::Vector2d(x, 0)).norm() < 0.4) {
          if (tr.id != last_id) ++ids, last_id = tr.id;
          if (hidden) ++tracked_while_hidden;
        }
      for (const auto& tr : out) CHECK((tr.position() - Eigen::Vector2d(4.0, -2.0)).norm() > 0.5);  // no person from the lone clutter leg
    }
    return std::pair{tracked_while_hidden, ids};
  };
  const auto [hidden_default, ids_default] = run({});
  CHECK(hidden_default >= 20);  // of the 23 hidden scans: the lone leg continues the track
  CHECK(ids_default == 1);      // one person, one id
  const auto [hidden_partner, ids_partner] = run({.require_partner = true});
  MESSAGE("scans tracked while a leg was hidden: " << hidden_default << " (default), " << hidden_partner << " (partner rule); ids "
                                                    << ids_default << ", " << ids_partner);
  CHECK(hidden_partner < hidden_default);
  CHECK(ids_partner >= 2);  // the track died and a new one was born when the leg came back
}

TEST_CASE("leg classifier on the real annotated bags") {
  HAMON_REQUIRE_DATA(dir, "laser-legs");
  std::vector<LegFeatureRow> rows;
  std::vector<std::uint8_t> labels;
  auto add_positive_bag = [&](const std::string& name, std::vector<LegFeatureRow>& r, std::vector<std::uint8_t>& l) {
    for (const auto& a : io::read_annotated_leg_bag(dir / name)) add_annotated_leg_rows(a.scan, a.legs, 0.1, r, l);
  };
  io::RosBag neg(dir / "negative_2.bag");
  const auto neg_scans = io::read_scans(neg, "/left_scan");
  const std::size_t split = neg_scans.size() * 7 / 10;
  auto add_negatives = [&](std::size_t from, std::size_t to, std::size_t step, std::vector<LegFeatureRow>& r, std::vector<std::uint8_t>& l) {
    for (std::size_t i = from; i < to; i += step) add_non_leg_rows(neg_scans[i], r, l);
  };
  add_positive_bag("positive_1_extracted.bag", rows, labels);
  add_positive_bag("positive_2_extracted.bag", rows, labels);
  add_negatives(0, split, 4, rows, labels);
  auto opt = LegClassifier::default_options();
  opt.num_trees = 10;
  const auto clf = LegClassifier::train(rows, labels, opt);
  std::vector<LegFeatureRow> trows;
  std::vector<std::uint8_t> tlabels;
  add_positive_bag("positive_3_extracted.bag", trows, tlabels);
  add_negatives(split, neg_scans.size(), 4, trows, tlabels);
  std::size_t tp = 0, fp = 0, fn = 0;
  for (std::size_t i = 0; i < trows.size(); ++i) {
    const bool p = clf.probability(trows[i]) > 0.5;
    tp += p && tlabels[i];
    fp += p && !tlabels[i];
    fn += !p && tlabels[i];
  }
  const double precision = double(tp) / double(tp + fp), recall = double(tp) / double(tp + fn);
  MESSAGE("real bags (train positive_1, positive_2 + early negatives, test positive_3 + late negatives): precision " << precision << " recall " << recall
          << " on " << trows.size() << " clusters");
  // The bags are hard (legs 2-3 m away look like chair legs and clutter of the
  // negative bag; see docs/legs.md): demand clearly better than the base rate.
  const double base_rate = double(std::count(tlabels.begin(), tlabels.end(), 1)) / double(tlabels.size());
  CHECK(precision > 2 * base_rate);
  CHECK(recall > 0.4);  // 0.62 at precision 0.90 (one training bag, positive_2 alone, got 0.17 at 0.74 without the scan features)
}
