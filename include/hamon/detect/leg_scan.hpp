#pragma once
/// \file
/// 2D laser scans for the leg detector (seed 3.6): a scan in polar form with
/// its Cartesian points, segmentation into clusters by distance jumps, 2D
/// rigid poses, and merging of several scanners into one 360-degree scan.
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "hamon/core/assert.hpp"
#include "hamon/core/error.hpp"

namespace hamon::detect {

/// A 2D rigid pose (metres, radians): maps points of a child frame into its parent.
struct Pose2D {
  double x = 0, y = 0, yaw = 0;
  [[nodiscard]] Eigen::Vector2d operator*(const Eigen::Vector2d& p) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y()};
  }
  [[nodiscard]] Pose2D operator*(const Pose2D& o) const {
    const Eigen::Vector2d t = (*this) * Eigen::Vector2d(o.x, o.y);
    return {t.x(), t.y(), yaw + o.yaw};
  }
  [[nodiscard]] Pose2D inverse() const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {-(c * x + s * y), -(-s * x + c * y), -yaw};
  }
};

/// A planar laser scan: beam i at angle `angle_min + i * angle_increment`
/// (radians, counter-clockwise, x forward) with range `ranges[i]` (metres).
/// Readings outside [range_min, range_max] or not finite are invalid.
struct Scan2D {
  double stamp_s = 0;  ///< time stamp, seconds
  double angle_min = 0, angle_increment = 0;
  double range_min = 0, range_max = std::numeric_limits<double>::infinity();
  std::vector<float> ranges;

  [[nodiscard]] std::size_t size() const { return ranges.size(); }
  [[nodiscard]] bool valid(std::size_t i) const {
    const double r = ranges[i];
    return std::isfinite(r) && r >= range_min && r <= range_max;
  }
  [[nodiscard]] double angle(std::size_t i) const { return angle_min + double(i) * angle_increment; }
  [[nodiscard]] Eigen::Vector2d point(std::size_t i) const {
    const double a = angle(i), r = ranges[i];
    return {r * std::cos(a), r * std::sin(a)};
  }
  /// Throws InputError when the scan cannot be processed.
  void validate() const {
    if (!(angle_increment > 0) || !std::isfinite(angle_min)) throw InputError("scan: angle_increment must be positive and angle_min finite");
    if (!(range_max > range_min)) throw InputError("scan: range_max must exceed range_min");
  }
};

/// A cluster of consecutive valid beams [first, last] of a scan, with its
/// points (laser frame, metres) and the neighbouring clusters' distances.
struct LegCluster {
  std::size_t first = 0, last = 0;   ///< beam indices (inclusive)
  std::vector<Eigen::Vector2d> points;
  double jump_prev = 10, jump_next = 10;   ///< metres to the previous/next cluster's nearest end (10 = none)
  bool occluded = false;             ///< a neighbour is in front of one of its ends
  [[nodiscard]] Eigen::Vector2d centroid() const {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& p : points) c += p;
    return points.empty() ? c : Eigen::Vector2d(c / double(points.size()));
  }
};

/// Segmentation options (seed 3.6: clusters by distance).
struct SegmentOptions {
  double jump_m = 0.13;         ///< a gap between consecutive points above this starts a new cluster
  int min_points = 3;           ///< smaller clusters are dropped
  int max_points = 200;         ///< larger clusters (walls) are dropped
  double max_range_m = 10.0;    ///< clusters farther from the scanner are dropped
  int max_invalid_gap = 2;      ///< more consecutive invalid beams than this end a cluster
  void validate() const {
    if (!(jump_m > 0)) throw ConfigError("jump_m", "a positive distance in metres");
    if (min_points < 1 || max_points < min_points) throw ConfigError("min_points/max_points", "1 <= min_points <= max_points");
    if (!(max_range_m > 0)) throw ConfigError("max_range_m", "positive metres");
    if (max_invalid_gap < 0) throw ConfigError("max_invalid_gap", ">= 0");
  }
};

/// Splits a scan into clusters where consecutive valid points are farther
/// apart than `jump_m` (or separated by too many invalid beams), then fills
/// each cluster's jump distances and occlusion flag from its neighbours
/// (before size filtering, so a dropped wall still occludes).
inline std::vector<LegCluster> segment_scan(const Scan2D& scan, const SegmentOptions& opt = {}) {
  scan.validate();
  opt.validate();
  std::vector<LegCluster> all;
  LegCluster cur;
  std::size_t last_valid = 0;
  bool have = false;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!scan.valid(i)) continue;
    const Eigen::Vector2d p = scan.point(i);
    if (have && ((p - cur.points.back()).norm() > opt.jump_m || i - last_valid - 1 > std::size_t(opt.max_invalid_gap))) {
      all.push_back(std::move(cur));
      cur = LegCluster{};
    }
    if (cur.points.empty()) cur.first = i;
    cur.last = i;
    cur.points.push_back(p);
    last_valid = i;
    have = true;
  }
  if (!cur.points.empty()) all.push_back(std::move(cur));
  for (std::size_t k = 0; k < all.size(); ++k) {
    auto& c = all[k];
    const double r_first = c.points.front().norm(), r_last = c.points.back().norm();
    if (k > 0) {
      const auto& p = all[k - 1];
      c.jump_prev = (c.points.front() - p.points.back()).norm();
      if (p.points.back().norm() < r_first && c.first - p.last <= std::size_t(opt.max_invalid_gap) + 1) c.occluded = true;
    }
    if (k + 1 < all.size()) {
      const auto& n = all[k + 1];
      c.jump_next = (n.points.front() - c.points.back()).norm();
      if (n.points.front().norm() < r_last && n.first - c.last <= std::size_t(opt.max_invalid_gap) + 1) c.occluded = true;
    }
  }
  std::vector<LegCluster> out;
  for (auto& c : all) {
    const int n = int(c.points.size());
    if (n < opt.min_points || n > opt.max_points || c.centroid().norm() > opt.max_range_m) continue;
    out.push_back(std::move(c));
  }
  return out;
}

/// Merges scans of several scanners into one 360-degree scan about the base
/// frame's origin (seed 3.6: two opposite scanners near the floor), given
/// each scanner's mounting pose `base_T_scanner`. Beams are re-binned at
/// `angle_increment` (radians); a bin keeps its nearest reading.
inline Scan2D merge_scans(std::span<const Scan2D> scans, std::span<const Pose2D> base_T_scanner, double angle_increment) {
  if (scans.size() != base_T_scanner.size() || scans.empty()) throw InputError("merge_scans: one mounting pose per scan, at least one scan");
  if (!(angle_increment > 0)) throw ConfigError("angle_increment", "positive radians");
  Scan2D out;
  const std::size_t bins = std::size_t(std::ceil(2 * M_PI / angle_increment));
  out.angle_increment = 2 * M_PI / double(bins);
  out.angle_min = -M_PI;
  out.range_min = 0;
  out.range_max = 0;
  out.ranges.assign(bins, std::numeric_limits<float>::infinity());
  for (std::size_t s = 0; s < scans.size(); ++s) {
    scans[s].validate();
    out.stamp_s = std::max(out.stamp_s, scans[s].stamp_s);
    out.range_max = std::max(out.range_max, scans[s].range_max + std::hypot(base_T_scanner[s].x, base_T_scanner[s].y));
    for (std::size_t i = 0; i < scans[s].size(); ++i) {
      if (!scans[s].valid(i)) continue;
      const Eigen::Vector2d p = base_T_scanner[s] * scans[s].point(i);
      const double a = std::atan2(p.y(), p.x());
      const auto b = std::min(bins - 1, std::size_t((a + M_PI) / out.angle_increment));
      out.ranges[b] = std::min(out.ranges[b], float(p.norm()));
    }
  }
  // bin centres: shift so that angle(i) is the centre of bin i
  out.angle_min = -M_PI + 0.5 * out.angle_increment;
  return out;
}

}  // namespace hamon::detect
