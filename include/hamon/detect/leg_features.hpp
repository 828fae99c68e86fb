#pragma once
/// \file
/// The geometric cluster features of the laser leg detector (seed 3.6,
/// Table 1; after Arras et al. 2007 and the ROS leg_detector), one row of
/// `kLegFeatureCount` floats per cluster, all in metres, radians or counts.
///
/// Mean curvature keeps its sign: public implementations compute each
/// triangle's area with Heron's formula, which is never negative, so a
/// concave corner (seen from inside a room) and a convex leg look alike.
/// Here the signed area is used and the sign oriented towards the scanner:
/// positive when the cluster bulges towards the laser (legs), negative when
/// it is hollow towards it (corners, chair backs seen from behind).
///
/// The distances to the neighbouring clusters (Table 1's "distance to
/// adjacent cluster") are the nearer and the farther of the two, each capped
/// at `kLegJumpCapM`, not the previous and the next in beam order: which
/// side a neighbour is on depends on the scan direction, and beyond a metre
/// the distance measures the room (how far the wall behind is), not the leg.
/// Raw jumps let the forest learn the training rooms; on a bag recorded
/// elsewhere they cost half the F1 (docs/legs.md).
///
/// Two features look at the rest of the scan (`leg_features(clusters)`):
/// the distance to the nearest other leg-sized cluster (a person has two
/// legs; the seed's partner rule made this a hard filter, here the forest
/// weighs it) and the number of clusters within a metre (people stand in
/// free space; chair and table legs come in crowds). Left out, the forest
/// calls twice as many of the unannotated clusters of a held-out bag legs,
/// and its per-cluster F1 over held-out bags is 44 instead of 58
/// (docs/legs.md).
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <string_view>
#include <vector>

#include "hamon/core/linalg.hpp"
#include "hamon/detect/leg_scan.hpp"

namespace hamon::detect {

/// Indices of the features in a feature row.
enum LegFeature : int {
  kNumPoints = 0,        ///< number of points
  kWidth,                ///< distance between the first and last point, m
  kLength,               ///< extent along the principal axis, m
  kStdDev,               ///< standard deviation of the points about the centroid, m
  kAvgMedianDev,         ///< average distance from the (coordinate-wise) median point, m
  kJumpNear,             ///< distance to the nearer neighbouring cluster, capped at kLegJumpCapM, m
  kJumpFar,              ///< distance to the farther neighbouring cluster, capped at kLegJumpCapM, m
  kLinearity,            ///< sum of squared residuals of the best line, m^2
  kCircularity,          ///< sum of squared residuals of the best circle, m^2
  kRadius,               ///< radius of the best circle, m
  kBoundaryLength,       ///< polyline length through the points, m
  kBoundaryRegularity,   ///< standard deviation of the polyline's segment lengths, m
  kMeanCurvature,        ///< mean signed curvature, 1/m (positive = convex towards the scanner)
  kMeanAngularDiff,      ///< mean absolute turning angle between consecutive segments, rad
  kInscribedAngleMean,   ///< mean inscribed angle (first, point, last), rad
  kInscribedAngleVar,    ///< standard deviation of the inscribed angle, rad
  kDistance,             ///< distance of the centroid from the scanner, m
  kOccluded,             ///< 1 when a neighbouring cluster is in front of an end
  kPartnerDist,          ///< distance to the nearest other leg-sized cluster of the scan, capped at kLegJumpCapM, m
  kNeighbours,           ///< number of other clusters of the scan within kLegNeighbourRadiusM
  kLegFeatureCount
};

inline constexpr std::array<std::string_view, kLegFeatureCount> kLegFeatureNames = {
    "num_points", "width", "length", "std_dev", "avg_median_dev", "jump_near", "jump_far", "linearity", "circularity",
    "radius", "boundary_length", "boundary_regularity", "mean_curvature", "mean_angular_diff", "inscribed_angle_mean",
    "inscribed_angle_var", "distance", "occluded", "partner_dist", "neighbours"};

/// Neighbour distances above this (metres) are all alike to the features:
/// about the partner-leg distance of the post-processing (0.8 m), rounded up.
inline constexpr double kLegJumpCapM = 1.0;
/// A partner for `kPartnerDist` is a cluster of at least 3 points and a width
/// (first to last point) in this range, metres: a leg seen whole or in part.
inline constexpr double kLegPartnerMinWidthM = 0.04, kLegPartnerMaxWidthM = 0.30;
/// Clusters whose centroids are within this distance (metres) count for `kNeighbours`.
inline constexpr double kLegNeighbourRadiusM = 1.0;

using LegFeatureRow = std::array<float, kLegFeatureCount>;

namespace detail {
inline double angle_between(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
}
}  // namespace detail

/// Signed curvature of the circle through three points (1/m), positive when
/// the middle point lies on the scanner's side of the chord p0-p2.
inline double signed_curvature(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2) {
  const double a = (p1 - p0).norm(), b = (p2 - p1).norm(), c = (p2 - p0).norm();
  if (a * b * c <= 1e-12) return 0;
  const Eigen::Vector2d e1 = p1 - p0, e2 = p2 - p0;
  const double cross = e1.x() * e2.y() - e1.y() * e2.x();  // twice the signed area
  // Which side of the chord is the scanner (origin) on? Same side as p1 => convex towards it.
  const double origin_side = (-p0).x() * e2.y() - (-p0).y() * e2.x();
  const double k = 2 * std::abs(cross) / (a * b * c);       // 4 * area / (abc)
  const bool towards = (cross > 0) == (origin_side > 0);
  return towards ? k : -k;
}

/// The feature row of a cluster seen alone: the two scan features say "no
/// partner within the cap, no neighbour". Use `leg_features(clusters)` for
/// the clusters of a scan (as `detect_leg_candidates` does), in training too.
inline LegFeatureRow leg_features(const LegCluster& c) {
  LegFeatureRow f{};
  const auto& P = c.points;
  const std::size_t n = P.size();
  HAMON_ASSERT(n >= 1, "empty cluster");
  const Eigen::Vector2d mean = c.centroid();
  f[kNumPoints] = float(n);
  f[kWidth] = float((P.back() - P.front()).norm());
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  for (const auto& p : P) S += (p - mean) * (p - mean).transpose();
  f[kStdDev] = n > 1 ? float(std::sqrt(S.trace() / double(n - 1))) : 0.f;
  std::vector<double> xs(n), ys(n);
  for (std::size_t i = 0; i < n; ++i) xs[i] = P[i].x(), ys[i] = P[i].y();
  std::nth_element(xs.begin(), xs.begin() + std::ptrdiff_t(n / 2), xs.end());
  std::nth_element(ys.begin(), ys.begin() + std::ptrdiff_t(n / 2), ys.end());
  const Eigen::Vector2d median(xs[n / 2], ys[n / 2]);
  double amd = 0;
  for (const auto& p : P) amd += (p - median).norm();
  f[kAvgMedianDev] = float(amd / double(n));
  f[kJumpNear] = float(std::min({c.jump_prev, c.jump_next, kLegJumpCapM}));
  f[kJumpFar] = float(std::min(std::max(c.jump_prev, c.jump_next), kLegJumpCapM));
  // Line fit: the smallest eigenvalue of the scatter is the sum of squared orthogonal residuals.
  const auto es = symmetric_eigen2(S);
  f[kLinearity] = float(std::max(0.0, es.values(0)));
  const Eigen::Vector2d axis = es.vectors.col(1);
  double lo = 0, hi = 0;
  for (const auto& p : P) {
    const double t = (p - mean).dot(axis);
    lo = std::min(lo, t), hi = std::max(hi, t);
  }
  f[kLength] = float(hi - lo);
  // Circle fit (algebraic, Kasa): x^2 + y^2 + D x + E y + F = 0, on centred coordinates.
  double radius = 0, circ = 0;
  if (n >= 3) {
    Eigen::MatrixXd A(n, 3);
    Eigen::VectorXd b(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d q = P[i] - mean;
      A(Eigen::Index(i), 0) = q.x();
      A(Eigen::Index(i), 1) = q.y();
      A(Eigen::Index(i), 2) = 1;
      b(Eigen::Index(i)) = -(q.squaredNorm());
    }
    const Eigen::Vector3d s = A.colPivHouseholderQr().solve(b);
    const Eigen::Vector2d centre(-s(0) / 2, -s(1) / 2);
    const double r2 = centre.squaredNorm() - s(2);
    if (r2 > 0 && std::isfinite(r2)) {
      radius = std::sqrt(r2);
      for (const auto& p : P) {
        const double e = ((p - mean) - centre).norm() - radius;
        circ += e * e;
      }
    }
    // a degenerate (collinear) fit: an infinite circle; cap so the forest sees a large value
    radius = std::min(radius, 10.0);
  }
  f[kRadius] = float(radius);
  f[kCircularity] = float(circ);
  double blen = 0, blen2 = 0;
  for (std::size_t i = 1; i < n; ++i) {
    const double d = (P[i] - P[i - 1]).norm();
    blen += d;
    blen2 += d * d;
  }
  f[kBoundaryLength] = float(blen);
  if (n > 2) {
    const double m = blen / double(n - 1);
    f[kBoundaryRegularity] = float(std::sqrt(std::max(0.0, blen2 / double(n - 1) - m * m)));
  }
  double curv = 0, turn = 0, ia = 0, ia2 = 0;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    curv += signed_curvature(P[i - 1], P[i], P[i + 1]);
    turn += std::abs(detail::angle_between(P[i] - P[i - 1], P[i + 1] - P[i]));
    const double a = std::abs(detail::angle_between(P.front() - P[i], P.back() - P[i]));
    ia += a;
    ia2 += a * a;
  }
  if (n > 2) {
    const double m = double(n - 2);
    f[kMeanCurvature] = float(curv / m);
    f[kMeanAngularDiff] = float(turn / m);
    f[kInscribedAngleMean] = float(ia / m);
    f[kInscribedAngleVar] = float(std::sqrt(std::max(0.0, ia2 / m - (ia / m) * (ia / m))));
  }
  f[kDistance] = float(mean.norm());
  f[kOccluded] = c.occluded ? 1.f : 0.f;
  f[kPartnerDist] = float(kLegJumpCapM);
  f[kNeighbours] = 0.f;
  return f;
}

/// The feature rows of all the clusters of one scan (`segment_scan`'s output),
/// in their order, with the features that look at the other clusters.
inline std::vector<LegFeatureRow> leg_features(std::span<const LegCluster> clusters) {
  std::vector<LegFeatureRow> rows;
  rows.reserve(clusters.size());
  for (const auto& c : clusters) rows.push_back(leg_features(c));
  std::vector<Eigen::Vector2d> centre(clusters.size());
  for (std::size_t i = 0; i < clusters.size(); ++i) centre[i] = clusters[i].centroid();
  for (std::size_t i = 0; i < clusters.size(); ++i) {
    double partner = kLegJumpCapM;
    int neighbours = 0;
    for (std::size_t j = 0; j < clusters.size(); ++j) {
      if (i == j) continue;
      const double d = (centre[i] - centre[j]).norm();
      neighbours += d < kLegNeighbourRadiusM;
      const float w = rows[j][kWidth];
      if (rows[j][kNumPoints] >= 3 && w >= kLegPartnerMinWidthM && w <= kLegPartnerMaxWidthM) partner = std::min(partner, d);
    }
    rows[i][kPartnerDist] = float(partner);
    rows[i][kNeighbours] = float(neighbours);
  }
  return rows;
}

}  // namespace hamon::detect
