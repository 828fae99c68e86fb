#pragma once
/// \file
/// Body orientation from a single depth image (seed 3.5): a forest whose
/// leaves store joint histograms p(part group, orientation bin) (32
/// orientation bins over -120..120 degrees), evaluated on every foreground
/// pixel; the orientation histogram of the person is the sum over pixels and
/// trees of the joint histograms marginalised over the *torso* part groups
/// only (limbs swing and twist independently of the body's heading; the
/// torso does not). Works on partially occluded bodies because every visible
/// torso pixel votes on its own.
///
/// Orientation is defined as the yaw of the body's torso (its forward axis
/// projected on the floor) relative to the camera's viewing direction of the
/// person (camera centre to the person, projected on the floor): 0 = facing
/// the camera, positive = the person turned to its left (counter-clockwise
/// seen from above), degrees.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <span>
#include <tuple>
#include <utility>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/forest/depth_feature.hpp"
#include "hamon/forest/forest.hpp"

namespace hamon::forest {

/// The orientation bins of seed 3.5: 32 bins of 7.5 degrees over -120..120.
struct OrientationBins {
  static constexpr int kCount = 32;
  static constexpr float kMinDeg = -120.f, kMaxDeg = 120.f;
  static constexpr float kWidthDeg = (kMaxDeg - kMinDeg) / float(kCount);
  /// Bin of an orientation (degrees), clamped into the range.
  [[nodiscard]] static int bin(float deg) {
    const int b = int(std::floor((deg - kMinDeg) / kWidthDeg));
    return std::clamp(b, 0, kCount - 1);
  }
  [[nodiscard]] static float centre_deg(int b) { return kMinDeg + (float(b) + 0.5f) * kWidthDeg; }
};

/// Orientation (degrees, see the file comment) of a body whose torso forward
/// axis is `forward` and whose position is `position`, both in a frame with
/// vertical `up` and the camera centre at `camera` (e.g. the world frame with
/// z up). Wrapped to (-180, 180].
[[nodiscard]] inline double body_orientation_deg(const Eigen::Vector3d& forward, const Eigen::Vector3d& position,
                                                 const Eigen::Vector3d& camera, const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ()) {
  const Eigen::Vector3d n = up.normalized();
  Eigen::Vector3d f = forward - forward.dot(n) * n;
  Eigen::Vector3d to_cam = camera - position;
  to_cam -= to_cam.dot(n) * n;
  if (f.norm() < 1e-9 || to_cam.norm() < 1e-9) throw InputError("body_orientation_deg: forward or viewing direction is vertical");
  f.normalize();
  to_cam.normalize();
  return std::atan2(to_cam.cross(f).dot(n), to_cam.dot(f)) * 180.0 / std::numbers::pi;
}

/// Options of the orientation estimate (validated once).
struct OrientationOptions {
  int pixel_stride = 2;            ///< every n-th foreground pixel in u and v votes
  float min_torso_votes = 8.f;     ///< torso probability mass (pixels) needed for a valid estimate
  int refine_bins = 2;             ///< the estimate is the weighted mean of the peak bin and this many bins either side
  bool use_direction = true;       ///< resolve the front / back mirror with the direction forest when there is one
  /// The direction forest is asked when the peak is at least this far from
  /// facing the camera, and may then move it to the densest window at least
  /// this far on the other side (the direction forest's people are turned at
  /// least BodyPartTrainOptions::direction_min_deg).
  float direction_min_deg = 45.f;
  /// Weight of the part classifier's side evidence (PartSideEvidence: its
  /// mean signed part probability per pixel) against the direction forest's
  /// mean log odds per pixel; 0 ignores it. 0.75 was chosen on 2 000 people of
  /// data seed 5005 (docs/forest.md).
  float part_side_weight = 0.75f;
  void validate() const {
    if (pixel_stride < 1 || pixel_stride > 16) throw ConfigError("OrientationOptions::pixel_stride", "1..16");
    if (!(min_torso_votes > 0)) throw ConfigError("OrientationOptions::min_torso_votes", "a positive pixel count");
    if (refine_bins < 0 || refine_bins > 8) throw ConfigError("OrientationOptions::refine_bins", "0..8");
    if (!(direction_min_deg >= 0 && direction_min_deg < OrientationBins::kMaxDeg))
      throw ConfigError("OrientationOptions::direction_min_deg", "degrees in [0, 120), the orientation range");
    if (!(part_side_weight >= 0 && part_side_weight <= 100)) throw ConfigError("OrientationOptions::part_side_weight", "0..100");
  }
};

/// A second witness of a profile's direction: a part classifier labels the
/// person's left and right parts, and the camera sees more of the right side
/// of a person turned left. `sign` has one entry per leaf entry (part) of
/// `forest`: +1 for parts seen more when the person is turned left
/// (orientation > 0), -1 for turned right, 0 for neither.
struct PartSideEvidence {
  const Forest<DepthFeature>* forest = nullptr;
  std::span<const float> sign;
};

/// The estimate: `valid` is false when too few torso pixels voted.
struct OrientationEstimate {
  bool valid = false;
  float orientation_deg = 0;   ///< see the file comment
  float confidence = 0;        ///< share of the torso votes within the refined peak, 0..1
  float torso_votes = 0;       ///< torso probability mass (pixels)
  std::vector<float> histogram;  ///< 32 bins, summed torso votes
  /// Sum over the person's pixels of log(p(turned left) / p(turned right))
  /// from the direction forest; only computed when the estimate's front /
  /// back mirror (orientation -+ 180 degrees) is also in range.
  float direction_log_odds = 0;
  /// Mean over the person's pixels of the part classifier's signed part
  /// probability (PartSideEvidence; > 0: turned left); computed with
  /// direction_log_odds when there is a part classifier.
  float part_side = 0;
  bool direction_used = false;   ///< the direction evidence chose between the estimate and its mirror
};

/// Orientation of the person in a prepared depth image (DepthFeature::
/// prepare_depth: everything but the person is background) by a forest with
/// joint leaves p(group, bin), leaf layout `group * 32 + bin` (as
/// JointHistogramObjective with num_b = 32), marginalised over `torso_groups`.
///
/// `direction` (optional, leaves p(turned right), p(turned left), see
/// body_parts.hpp's train_direction_forest): a profile and its front / back
/// mirror (orientation -+ 180 degrees) give nearly the same histogram when
/// both are in range (|orientation| > 60 degrees). Then every pixel's
/// direction leaves vote by their log odds, and the peak is searched among
/// the bins on the winning side only.
inline OrientationEstimate estimate_orientation(const Forest<DepthFeature>& forest, DepthViewMm prepared,
                                                std::span<const int> torso_groups, const OrientationOptions& opt = {},
                                                const Forest<DepthFeature>* direction = nullptr,
                                                const PartSideEvidence& parts = {}) {
  opt.validate();
  constexpr int B = OrientationBins::kCount;
  if (forest.num_trees() == 0) throw InputError("estimate_orientation: empty orientation forest");
  if (direction && direction->num_trees() > 0 && direction->leaf_dim() != 2)
    throw InputError("estimate_orientation: direction forest leaves are not p(right), p(left)");
  const bool use_parts = parts.forest && parts.forest->num_trees() > 0 && opt.part_side_weight > 0;
  if (use_parts && parts.sign.size() != std::size_t(parts.forest->leaf_dim()))
    throw InputError("estimate_orientation: " + std::to_string(parts.sign.size()) + " part signs for a forest with " +
                     std::to_string(parts.forest->leaf_dim()) + "-entry leaves");
  const bool use_dir = direction && direction->num_trees() > 0;
  if (forest.leaf_dim() % B != 0) throw InputError("estimate_orientation: forest leaves are not part x 32-bin joint histograms");
  const int groups = forest.leaf_dim() / B;
  for (int g : torso_groups)
    if (g < 0 || g >= groups) throw InputError("estimate_orientation: torso group " + std::to_string(g) + " outside the forest's groups");
  OrientationEstimate est;
  est.histogram.assign(B, 0.f);
  const auto& f = forest.feature();
  std::vector<std::uint32_t> fg;
  const int w = prepared.width();
  for (int v = 0; v < prepared.height(); v += opt.pixel_stride)
    for (int u = 0; u < w; u += opt.pixel_stride)
      if (f.is_foreground(prepared(u, v))) fg.push_back(std::uint32_t(v * w + u));
  std::vector<const float*> leaves(fg.size());
  for (std::size_t t = 0; t < forest.num_trees(); ++t) {
    leaves_at_pixels(forest, t, prepared, fg, leaves.data());
    for (const float* l : leaves)
      for (int g : torso_groups)
        for (int b = 0; b < B; ++b) est.histogram[std::size_t(b)] += l[g * B + b];
  }
  const float inv_t = 1.f / float(forest.num_trees());
  float total = 0;
  for (auto& h : est.histogram) total += (h *= inv_t);
  est.torso_votes = total;
  if (!(total >= opt.min_torso_votes)) return est;
  // Peak of the histogram smoothed over the refinement window, then the
  // weighted mean of the bin centres in that window (sub-bin precision).
  // sign: 0 any bin, +1 / -1 bins with centres of that sign and at least min_deg from 0
  auto peak = [&](int sign, float min_deg = 0.f) {
    int best = -1;
    float best_mass = -1;
    for (int b = 0; b < B; ++b) {
      const float cb = OrientationBins::centre_deg(b);
      if (sign != 0 && ((cb > 0 ? 1 : -1) != sign || std::abs(cb) < min_deg)) continue;
      float m = 0;
      for (int k = std::max(0, b - opt.refine_bins); k <= std::min(B - 1, b + opt.refine_bins); ++k) m += est.histogram[std::size_t(k)];
      if (m > best_mass) best_mass = m, best = b;
    }
    return std::pair{best, best_mass};
  };
  auto [best, best_mass] = peak(0);
  const float c = OrientationBins::centre_deg(best);
  if (opt.use_direction && (use_dir || use_parts) && std::abs(c) >= opt.direction_min_deg) {
    // z > 0: turned left. The direction forest's log odds per pixel (trees
    // averaged first), plus the weighted part side evidence, both as means
    // over the voting pixels.
    double z = 0;
    if (use_dir) {
      std::vector<float> left(fg.size(), 0.f);
      for (std::size_t t = 0; t < direction->num_trees(); ++t) {
        leaves_at_pixels(*direction, t, prepared, fg, leaves.data());
        for (std::size_t i = 0; i < fg.size(); ++i) left[i] += leaves[i][1];
      }
      constexpr double eps = 0.02;  // a leaf that saw one side only is strong evidence, not infinite
      const double nt = double(direction->num_trees());
      double lo = 0;
      for (float l : left) lo += std::log((double(l) / nt + eps) / (1.0 - double(l) / nt + eps));
      est.direction_log_odds = float(lo);
      z += lo / double(fg.size());
    }
    if (use_parts) {
      const auto K = std::size_t(parts.forest->leaf_dim());
      double side = 0;
      for (std::size_t t = 0; t < parts.forest->num_trees(); ++t) {
        leaves_at_pixels(*parts.forest, t, prepared, fg, leaves.data());
        for (const float* l : leaves)
          for (std::size_t k = 0; k < K; ++k) side += double(parts.sign[k]) * double(l[k]);
      }
      est.part_side = float(side / (double(parts.forest->num_trees()) * double(fg.size())));
      z += double(opt.part_side_weight) * double(est.part_side);
    }
    est.direction_used = true;
    const int side = z > 0 ? 1 : -1;
    if ((c > 0 ? 1 : -1) != side) std::tie(best, best_mass) = peak(side, opt.direction_min_deg);
  }
  double num = 0, den = 0;
  for (int k = std::max(0, best - opt.refine_bins); k <= std::min(B - 1, best + opt.refine_bins); ++k) {
    num += double(est.histogram[std::size_t(k)]) * OrientationBins::centre_deg(k);
    den += est.histogram[std::size_t(k)];
  }
  est.valid = den > 0;
  est.orientation_deg = den > 0 ? float(num / den) : 0.f;
  est.confidence = best_mass / total;
  return est;
}

}  // namespace hamon::forest
