#pragma once
/// \file
/// The laser leg detector of seed 3.6: clusters of a scan, their Table 1
/// features, a random-forest leg probability (hamon's own forest, so models
/// do not depend on an OpenCV version), and the seed's post-processing that
/// drops clusters with a low probability, without a partner leg nearby,
/// seen for too short a time, or lying on walls and furniture of a 2D
/// obstacle map.
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/progress.hpp"
#include "hamon/detect/leg_features.hpp"
#include "hamon/detect/leg_scan.hpp"
#include "hamon/forest/forest.hpp"
#include "hamon/forest/objectives.hpp"
#include "hamon/forest/train.hpp"
#include "hamon/forest/vector_feature.hpp"

namespace hamon::detect {

/// The forest's feature family for leg feature rows: axis-aligned splits on
/// the columns (`forest::VectorFeature`) under a name of its own, which the
/// model file records. A model trained on another version of the features
/// (earlier hamon versions: v1 the raw previous / next jumps, v2 without the
/// two scan features) is then refused when loaded, instead of scoring the
/// new columns with the old meanings.
struct LegRowFeature : forest::VectorFeature {
  static constexpr std::string_view kName = "hamon.leg_features.v3";
  using forest::VectorFeature::VectorFeature;
};

/// Leg / non-leg classifier over cluster feature rows.
class LegClassifier {
 public:
  using ForestT = forest::Forest<LegRowFeature>;
  LegClassifier() = default;
  explicit LegClassifier(ForestT f) : forest_(std::move(f)) {
    if (forest_.leaf_dim() != 2 || forest_.feature().options().num_dims != kLegFeatureCount)
      throw ConfigError("forest", "a 2-class forest over " + std::to_string(int(kLegFeatureCount)) + " leg features");
  }
  /// Default forest options for legs: many shallow-ish trees, all features as candidates.
  static forest::TrainOptions default_options() {
    forest::TrainOptions o;
    o.num_trees = 30;
    o.max_depth = 16;
    o.num_features = 5;
    o.num_thresholds = 16;
    o.min_samples_split = 4;
    o.sample_fraction = 0.7;
    o.seed = 1;
    return o;
  }
  /// Trains on feature rows and labels (1 = leg). Classes are re-weighted to
  /// equal total weight when `balance` is set (the data has far more non-legs).
  static LegClassifier train(std::span<const LegFeatureRow> rows, std::span<const std::uint8_t> is_leg,
                             const forest::TrainOptions& opt = default_options(), bool balance = true, const Progress& progress = {}) {
    if (rows.size() != is_leg.size() || rows.empty()) throw InputError("LegClassifier::train: one label per row, at least one row");
    std::vector<float> x;
    x.reserve(rows.size() * kLegFeatureCount);
    for (const auto& r : rows) x.insert(x.end(), r.begin(), r.end());
    std::vector<std::uint16_t> y(is_leg.begin(), is_leg.end());
    for (auto& v : y) v = v ? 1 : 0;
    auto weights = balance ? forest::ClassHistogramObjective::balanced_weights(y, 2) : std::vector<double>{};
    const forest::ClassHistogramObjective obj(y, 2, weights);
    auto f = forest::train_forest(LegRowFeature({std::uint32_t(kLegFeatureCount)}), forest::MatrixSamples(x, kLegFeatureCount), obj, opt, progress);
    return LegClassifier(std::move(f));
  }
  /// Probability that a cluster is a leg.
  [[nodiscard]] double probability(const LegFeatureRow& row) const {
    float p[2];
    forest_.predict(row.data(), p);
    return p[1];
  }
  void save(const std::filesystem::path& path) const { forest_.save(path); }
  static LegClassifier load(const std::filesystem::path& path) { return LegClassifier(ForestT::load(path)); }
  [[nodiscard]] const ForestT& forest() const noexcept { return forest_; }

 private:
  ForestT forest_;
};

/// Training rows of an annotated scan for `LegClassifier::train`: the rows of
/// its clusters (`leg_features(clusters)`, the scan features included, as
/// `detect_leg_candidates` computes them) within `match_m` of an annotated
/// leg, labelled 1. The other clusters are left out: not every leg of a
/// busy scene is annotated.
inline void add_annotated_leg_rows(const Scan2D& scan, std::span<const Eigen::Vector2d> legs, double match_m, std::vector<LegFeatureRow>& rows,
                                   std::vector<std::uint8_t>& labels, const SegmentOptions& seg = {}) {
  const auto clusters = segment_scan(scan, seg);
  const auto features = leg_features(clusters);
  for (std::size_t k = 0; k < clusters.size(); ++k)
    for (const auto& l : legs)
      if ((clusters[k].centroid() - l).norm() < match_m) {
        rows.push_back(features[k]);
        labels.push_back(1);
        break;
      }
}
/// Training rows of a scan with nobody in it: every cluster, labelled 0.
inline void add_non_leg_rows(const Scan2D& scan, std::vector<LegFeatureRow>& rows, std::vector<std::uint8_t>& labels, const SegmentOptions& seg = {}) {
  for (const auto& f : leg_features(segment_scan(scan, seg))) {
    rows.push_back(f);
    labels.push_back(0);
  }
}

/// A leg candidate: a cluster's centroid in the scan's frame and its probability.
struct LegDetection {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< metres, frame of the scan (or base after merging)
  double probability = 0;
  std::size_t cluster = 0;  ///< index into the clusters of the scan
  int age = 1;              ///< consecutive scans it has been seen (set by LegFilter)
};

/// Clusters, features and probabilities of one scan.
struct LegScanResult {
  std::vector<LegCluster> clusters;
  std::vector<LegFeatureRow> features;
  std::vector<LegDetection> candidates;  ///< one per cluster, before post-processing
};

/// Segments a scan and scores every cluster.
inline LegScanResult detect_leg_candidates(const Scan2D& scan, const LegClassifier& clf, const SegmentOptions& seg = {}) {
  LegScanResult r;
  r.clusters = segment_scan(scan, seg);
  r.features = leg_features(std::span<const LegCluster>(r.clusters));
  for (std::size_t i = 0; i < r.clusters.size(); ++i) r.candidates.push_back({r.clusters[i].centroid(), clf.probability(r.features[i]), i, 1});
  return r;
}

/// A 2D obstacle map: an occupancy grid (top-down projection of the metric
/// map) with its resolution (m/cell) and the pose of the lower-left corner of
/// the grid in the map frame, as ROS map_server publishes it. Row 0 of the
/// grid is the top (largest y) row.
struct ObstacleMap {
  Image<std::uint8_t> occupied;  ///< non-zero = obstacle
  double resolution = 0.05;
  Pose2D origin;

  /// From a map picture with ROS map_server's convention: dark = occupied
  /// when (255 - value) / 255 > occupied_thresh.
  static ObstacleMap from_map_image(ImageView<const std::uint8_t> gray, double resolution, Pose2D origin, double occupied_thresh = 0.65) {
    if (!(resolution > 0)) throw ConfigError("resolution", "positive metres per cell");
    ObstacleMap m{Image<std::uint8_t>(gray.width(), gray.height(), 0), resolution, origin};
    for (int v = 0; v < gray.height(); ++v)
      for (int u = 0; u < gray.width(); ++u) m.occupied(u, v) = (255.0 - gray(u, v)) / 255.0 > occupied_thresh ? 1 : 0;
    return m;
  }
  /// True when an obstacle cell lies within `radius` metres of `p` (map frame).
  [[nodiscard]] bool occupied_near(const Eigen::Vector2d& p, double radius) const {
    const Eigen::Vector2d g = origin.inverse() * p;  // grid frame, metres from the lower-left corner
    const int H = occupied.height();
    // off the grid by more than the radius (or not finite): no obstacle, and no int overflow below
    const double reach = radius + resolution;
    if (!(g.x() >= -reach && g.y() >= -reach && g.x() <= occupied.width() * resolution + reach && g.y() <= H * resolution + reach)) return false;
    const int r = int(std::ceil(radius / resolution));
    const int cu = int(std::floor(g.x() / resolution)), cv_up = int(std::floor(g.y() / resolution));
    for (int dv = -r; dv <= r; ++dv)
      for (int du = -r; du <= r; ++du) {
        const int u = cu + du, row = H - 1 - (cv_up + dv);
        if (!occupied.contains(u, row) || !occupied(u, row)) continue;
        const Eigen::Vector2d c((u + 0.5) * resolution, (cv_up + dv + 0.5) * resolution);
        if ((c - g).norm() <= radius + 0.5 * resolution) return true;
      }
    return false;
  }
};

/// Post-processing options (seed 3.6). The seed's partner rule (drop a leg
/// with no other leg within `partner_max_m`) is off by default: the people
/// tracker weighs a lone leg itself (it continues a person whose other leg
/// is hidden behind it, and starts one only when it is confident and
/// lasts). With the rule on, the tracker lost those frames: on the
/// leg_tracker bags it followed 58 % of the annotated people instead of
/// 77 % (docs/legs.md). Set it for a leg detector used without the tracker.
struct LegFilterOptions {
  double min_probability = 0.5;    ///< drop clusters below this leg probability
  bool require_partner = false;    ///< drop legs without a partner leg (seed 3.6; see above)
  double partner_max_m = 0.8;      ///< a partner leg within this distance
  double partner_min_m = 0.05;     ///< ... but not the same spot
  int min_age = 2;                 ///< seen in at least this many consecutive scans
  /// Without time stamps (`update(cands)`): a candidate continues one of the
  /// previous scan within this distance.
  double persistence_match_m = 0.3;
  /// With time stamps (`update(cands, stamp_s)`): a candidate continues one of
  /// the previous scan within this speed times the time between the two
  /// scans (2.25 m/s is the 0.3 m above at the leg_tracker bags' 7.5 Hz; a
  /// 40 Hz scanner then allows 5.6 cm, not 0.3 m) ...
  double max_leg_speed_mps = 2.25;
  double persistence_floor_m = 0.05;  ///< ... but never less than this (a leg cluster's centroid jitters by a few cm)
  double max_gap_s = 0.5;             ///< ... and a scan after a longer gap starts every age anew
  double map_clearance_m = 0.1;    ///< drop candidates within this distance of an obstacle cell
  void validate() const {
    if (!(min_probability >= 0 && min_probability <= 1)) throw ConfigError("min_probability", "in [0, 1]");
    if (!(partner_max_m > partner_min_m && partner_min_m >= 0)) throw ConfigError("partner_max_m", "above partner_min_m >= 0");
    if (min_age < 1) throw ConfigError("min_age", ">= 1");
    if (!(persistence_match_m > 0)) throw ConfigError("persistence_match_m", "positive metres");
    if (!(max_leg_speed_mps > 0)) throw ConfigError("max_leg_speed_mps", "positive m/s");
    if (!(persistence_floor_m >= 0)) throw ConfigError("persistence_floor_m", ">= 0 metres");
    if (!(max_gap_s > 0)) throw ConfigError("max_gap_s", "positive seconds");
    if (!(map_clearance_m >= 0)) throw ConfigError("map_clearance_m", ">= 0 metres");
  }
};

/// The seed's outlier removal over a stream of scans (it remembers the
/// previous scan's candidates to measure how long each has existed).
class LegFilter {
 public:
  explicit LegFilter(LegFilterOptions opt = {}) : opt_(opt) { opt_.validate(); }

  /// Filters the candidates of the scan taken at `stamp_s` (seconds; e.g.
  /// `Scan2D::stamp_s`). A candidate continues a leg of the previous scan
  /// within `max_leg_speed_mps` times the time between them; after a gap of
  /// more than `max_gap_s` every candidate starts at age 1. A scan with the
  /// same time as the previous one (stamps left at 0) falls back to the
  /// fixed `persistence_match_m`. `map` (optional) with `map_T_scan` (the
  /// scan frame's pose in the map) drops candidates on obstacles. Throws
  /// InputError for a non-finite time or one before the previous scan's
  /// (nothing is changed then).
  std::vector<LegDetection> update(std::vector<LegDetection> cands, double stamp_s, const ObstacleMap* map = nullptr,
                                   const Pose2D& map_T_scan = {}) {
    if (!std::isfinite(stamp_s)) throw InputError("LegFilter::update: time stamp is not finite");
    if (has_time_ && stamp_s < time_s_) throw InputError("LegFilter::update: time went backwards");
    double radius = opt_.persistence_match_m;
    if (has_time_ && stamp_s > time_s_) {
      const double dt = stamp_s - time_s_;
      if (dt > opt_.max_gap_s) previous_.clear();
      radius = std::max(opt_.persistence_floor_m, opt_.max_leg_speed_mps * dt);
    }
    has_time_ = true;
    time_s_ = stamp_s;
    return filter(std::move(cands), radius, map, map_T_scan);
  }
  /// The same without time stamps: a candidate continues a leg of the
  /// previous scan within `persistence_match_m`, however long ago it was.
  std::vector<LegDetection> update(std::vector<LegDetection> cands, const ObstacleMap* map = nullptr, const Pose2D& map_T_scan = {}) {
    return filter(std::move(cands), opt_.persistence_match_m, map, map_T_scan);
  }
  void reset() {
    previous_.clear();
    has_time_ = false;
  }

 private:
  std::vector<LegDetection> filter(std::vector<LegDetection> cands, double match_m, const ObstacleMap* map, const Pose2D& map_T_scan) {
    std::vector<LegDetection> kept;
    for (const auto& c : cands) {
      if (!(c.probability >= opt_.min_probability)) continue;  // a NaN probability is not a leg
      if (!c.position.allFinite()) continue;                    // nor is a leg nowhere
      if (map && map->occupied_near(map_T_scan * c.position, opt_.map_clearance_m)) continue;
      kept.push_back(c);
    }
    if (opt_.require_partner) {
      std::vector<LegDetection> paired;
      for (std::size_t i = 0; i < kept.size(); ++i)
        for (std::size_t j = 0; j < kept.size(); ++j) {
          const double d = (kept[i].position - kept[j].position).norm();
          if (i != j && d <= opt_.partner_max_m && d >= opt_.partner_min_m) {
            paired.push_back(kept[i]);
            break;
          }
        }
      kept = std::move(paired);
    }
    // Age: continue the nearest candidate of the previous scan.
    for (auto& c : kept) {
      c.age = 1;
      double best = match_m;
      for (const auto& p : previous_)
        if (const double d = (p.position - c.position).norm(); d <= best) best = d, c.age = p.age + 1;
    }
    previous_ = kept;
    std::vector<LegDetection> out;
    for (const auto& c : kept)
      if (c.age >= opt_.min_age) out.push_back(c);
    return out;
  }

  LegFilterOptions opt_;
  std::vector<LegDetection> previous_;
  double time_s_ = 0;
  bool has_time_ = false;
};

}  // namespace hamon::detect
