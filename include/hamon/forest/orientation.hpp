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
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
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
  int refine_bins = 2;             ///< the peak is the densest window of this many bins either side of a bin
  /// The estimate is the mode of the histogram found by mean shift with a
  /// Gaussian kernel of this width (in bins), started at the weighted mean of
  /// the peak's window; 0: that weighted mean itself. 0.75 was chosen on
  /// 1 000 people of data seed 6006 among 0.5-1.5 (docs/forest.md): the
  /// window's mean is pulled toward the histogram's broad shoulders.
  float peak_kernel_bins = 0.75f;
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
    if (!(peak_kernel_bins >= 0 && peak_kernel_bins <= 8)) throw ConfigError("OrientationOptions::peak_kernel_bins", "0..8 bins");
    if (!(direction_min_deg >= 0 && direction_min_deg < OrientationBins::kMaxDeg))
      throw ConfigError("OrientationOptions::direction_min_deg", "degrees in [0, 120), the orientation range");
    if (!(part_side_weight >= 0 && part_side_weight <= 100)) throw ConfigError("OrientationOptions::part_side_weight", "0..100");
  }
};

/// The person's depth-gradient descriptor (a histogram of oriented depth
/// gradients): the person's box, widened or heightened to a 1:2 window
/// centred on it, split into kCellsX x kCellsY cells; per cell, the depth
/// gradients' directions (signed, kBins bins over 360 degrees, linear
/// interpolation between bins) weighted by their magnitude. The gradient is
/// the surface slope (millimetres of depth per millimetre across, with
/// kFocalPx, the QVGA Kinect focal length, for the person's median depth),
/// clamped at kMaxSlope so that the silhouette's edge (background beyond the
/// person is read kBackgroundBehindMm behind the median depth) weighs no more
/// than a steep surface. Normalised by the total weight, then square-rooted
/// (Hellinger). Unlike the per-pixel forests it sees the whole person at
/// once: which way the feet, the knees and the face point. The image mirror
/// of a person gives the descriptor with cells mirrored in x and bins
/// reflected (mirrored_bin).
struct SideDescriptor {
  static constexpr int kCellsX = 6, kCellsY = 12, kBins = 12;
  static constexpr int kSize = kCellsX * kCellsY * kBins;
  static constexpr float kFocalPx = 262.5f;
  static constexpr float kMaxSlope = 2.f;
  static constexpr float kBackgroundBehindMm = 800.f;
  /// Index of feature (cell cx, cy, bin b).
  [[nodiscard]] static constexpr int index(int cx, int cy, int b) noexcept { return (cy * kCellsX + cx) * kBins + b; }
  /// The bin of a direction reflected about the vertical axis (a -> pi - a).
  [[nodiscard]] static constexpr int mirrored_bin(int b) noexcept { return ((kBins / 2 - 1 - b) % kBins + kBins) % kBins; }
};

/// SideDescriptor of the person in a prepared depth image (`feature` tells
/// person from background); all zeros when there is no person.
inline std::vector<float> side_descriptor(DepthViewMm prepared, const DepthFeature& feature) {
  using D = SideDescriptor;
  std::vector<float> out(std::size_t(D::kSize), 0.f);
  int u0 = prepared.width(), u1 = -1, v0 = prepared.height(), v1 = -1;
  std::vector<std::uint16_t> depths;
  for (int v = 0; v < prepared.height(); ++v)
    for (int u = 0; u < prepared.width(); ++u)
      if (const auto d = prepared(u, v); feature.is_foreground(d)) {
        u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
        depths.push_back(d);
      }
  if (depths.empty()) return out;
  std::nth_element(depths.begin(), depths.begin() + std::ptrdiff_t(depths.size() / 2), depths.end());
  const float median = std::max(1.f, float(depths[depths.size() / 2]));
  const float behind = median + D::kBackgroundBehindMm;
  auto depth = [&](int u, int v) {
    if (u < 0 || v < 0 || u >= prepared.width() || v >= prepared.height()) return behind;
    const auto d = prepared(u, v);
    return feature.is_foreground(d) ? float(d) : behind;
  };
  // the window: 1:2 (width:height), centred on the box, covering it; its
  // edges are at half-pixel positions so that the image mirror of a person
  // has the mirrored window
  const float bw = float(u1 - u0 + 1), bh = float(v1 - v0 + 1);
  const float wh = std::max(bh, 2.f * bw), ww = wh / 2.f;
  const float left = 0.5f * float(u0 + u1) - ww / 2.f, top = 0.5f * float(v0 + v1) - wh / 2.f;
  const float slope = D::kFocalPx / median;  // depth mm per pixel -> per mm across
  const float bin_width = 2.f * std::numbers::pi_v<float> / float(D::kBins);
  double total = 0;
  for (int v = int(std::floor(top)); v <= int(std::ceil(top + wh)); ++v) {
    const float fy = (float(v) - top) / wh;
    if (fy < 0.f || fy >= 1.f) continue;
    const int cy = std::min(D::kCellsY - 1, int(fy * float(D::kCellsY)));
    for (int u = int(std::floor(left)); u <= int(std::ceil(left + ww)); ++u) {
      const float fx = (float(u) - left) / ww;
      if (fx < 0.f || fx >= 1.f) continue;
      const float gx = 0.5f * (depth(u + 1, v) - depth(u - 1, v)) * slope, gy = 0.5f * (depth(u, v + 1) - depth(u, v - 1)) * slope;
      const float m = std::min(std::sqrt(gx * gx + gy * gy), D::kMaxSlope);
      if (!(m > 1e-6f)) continue;
      const int cx = std::min(D::kCellsX - 1, int(fx * float(D::kCellsX)));
      const float bf = (std::atan2(gy, gx) + std::numbers::pi_v<float>) / bin_width - 0.5f;
      const float fl = std::floor(bf), w1 = bf - fl;
      const int b0 = (int(fl) % D::kBins + D::kBins) % D::kBins, b1 = (b0 + 1) % D::kBins;
      out[std::size_t(D::index(cx, cy, b0))] += m * (1.f - w1);
      out[std::size_t(D::index(cx, cy, b1))] += m * w1;
      total += m;
    }
  }
  if (total > 0)
    for (auto& x : out) x = float(std::sqrt(double(x) / total));
  return out;
}

/// The learned side decision of a profile (its front / back mirror): a
/// logistic regression over the evidence per part group, fitted by
/// fit_side_model on held-apart people. Features, each a mean over the
/// person's voting pixels, for every orientation group g (the part forest's
/// probability p_g of the pixel being in g):
///   direction_g = p_g (p(turned left) - 1/2), the direction forest's vote;
///   parts_g     = sum of sign_k p_k over the parts k of g, the part side;
/// then, when `descriptor` is SideDescriptor::kSize, the person's
/// side_descriptor. z = weights . features + bias; z > 0: turned left. A
/// person turned left shows the camera their right arm and leg, a person
/// turned right the left ones, and which group's votes to trust (the feet
/// more than the torso, the part forest's arm sides more than its torso
/// sides) is what it learns.
struct SideModel {
  std::vector<float> weights;  ///< 2 x groups: direction_g for every g, then parts_g; then the descriptor's
  float bias = 0;
  std::uint32_t descriptor = 0;  ///< features of the side descriptor at the end of the weights: 0 or SideDescriptor::kSize
  [[nodiscard]] bool empty() const noexcept { return weights.empty(); }
  [[nodiscard]] int groups() const noexcept { return int((weights.size() - std::min<std::size_t>(descriptor, weights.size())) / 2); }
  /// z for the features (2 x groups of them, then the descriptor's); InputError on a count mismatch.
  [[nodiscard]] double score(std::span<const float> features) const {
    if (features.size() != weights.size())
      throw InputError("SideModel: " + std::to_string(features.size()) + " features for " + std::to_string(weights.size()) + " weights");
    double z = bias;
    for (std::size_t i = 0; i < weights.size(); ++i) z += double(weights[i]) * double(features[i]);
    return z;
  }
};

/// A second witness of a profile's direction: a part classifier labels the
/// person's left and right parts, and the camera sees more of the right side
/// of a person turned left. `sign` has one entry per leaf entry (part) of
/// `forest`: +1 for parts seen more when the person is turned left
/// (orientation > 0), -1 for turned right, 0 for neither.
///
/// With `group` (the orientation group of each part) the estimate also
/// computes the per-group side features of SideModel, and with a non-empty
/// `model` it decides the side by that model instead of the fixed rule
/// (direction log odds + OrientationOptions::part_side_weight x part side).
struct PartSideEvidence {
  const Forest<DepthFeature>* forest = nullptr;
  std::span<const float> sign;
  std::span<const int> group = {};
  const SideModel* model = nullptr;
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
  /// SideModel's features (direction_g, then parts_g; see there), computed
  /// with part_side when PartSideEvidence::group is given, followed by the
  /// side_descriptor when the side model uses one; empty otherwise.
  std::vector<float> side_features;
  /// The side decision's score (> 0: turned left): the SideModel's z, or the
  /// fixed rule's mean log odds + part_side_weight x part_side.
  float side_score = 0;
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
  const bool use_model = parts.model && !parts.model->empty();
  const bool use_parts = parts.forest && parts.forest->num_trees() > 0 && (opt.part_side_weight > 0 || use_model);
  if (use_parts && parts.sign.size() != std::size_t(parts.forest->leaf_dim()))
    throw InputError("estimate_orientation: " + std::to_string(parts.sign.size()) + " part signs for a forest with " +
                     std::to_string(parts.forest->leaf_dim()) + "-entry leaves");
  const bool use_dir = direction && direction->num_trees() > 0;
  int side_groups = 0;  // groups of the side features (0: none)
  if (use_parts && !parts.group.empty()) {
    if (parts.group.size() != parts.sign.size())
      throw InputError("estimate_orientation: " + std::to_string(parts.group.size()) + " part groups for " + std::to_string(parts.sign.size()) + " parts");
    for (int g : parts.group) {
      if (g < 0 || g >= 64) throw InputError("estimate_orientation: part group " + std::to_string(g) + " outside 0..63");
      side_groups = std::max(side_groups, g + 1);
    }
  }
  if (use_model && parts.model->descriptor != 0 && parts.model->descriptor != std::uint32_t(SideDescriptor::kSize))
    throw InputError("estimate_orientation: a side model with a " + std::to_string(parts.model->descriptor) + "-feature descriptor (this build's has " +
                     std::to_string(SideDescriptor::kSize) + ")");
  if (use_model && (!use_parts || parts.model->groups() != side_groups))
    throw InputError("estimate_orientation: a side model for " + std::to_string(parts.model->groups()) + " groups needs the part forest and " +
                     "PartSideEvidence::group with as many groups (" + std::to_string(side_groups) + " given)");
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
    const double n = double(fg.size());
    std::vector<float> left;  // per pixel p(turned left), trees averaged
    if (use_dir) {
      left.assign(fg.size(), 0.f);
      for (std::size_t t = 0; t < direction->num_trees(); ++t) {
        leaves_at_pixels(*direction, t, prepared, fg, leaves.data());
        for (std::size_t i = 0; i < fg.size(); ++i) left[i] += leaves[i][1];
      }
      constexpr double eps = 0.02;  // a leaf that saw one side only is strong evidence, not infinite
      const float inv_nt = 1.f / float(direction->num_trees());
      double lo = 0;
      for (float& l : left) {
        l *= inv_nt;
        lo += std::log((double(l) + eps) / (1.0 - double(l) + eps));
      }
      est.direction_log_odds = float(lo);
      z += lo / n;
    }
    if (use_parts) {
      const auto K = std::size_t(parts.forest->leaf_dim());
      const auto G = std::size_t(side_groups);
      std::vector<double> feat(2 * G, 0.0);
      double side = 0;
      for (std::size_t t = 0; t < parts.forest->num_trees(); ++t) {
        leaves_at_pixels(*parts.forest, t, prepared, fg, leaves.data());
        for (std::size_t i = 0; i < fg.size(); ++i) {
          const float* l = leaves[i];
          const double vote = left.empty() ? 0.0 : double(left[i]) - 0.5;
          for (std::size_t k = 0; k < K; ++k) {
            const double sk = double(parts.sign[k]) * double(l[k]);
            side += sk;
            if (G) {
              const auto g = std::size_t(parts.group[k]);
              feat[g] += double(l[k]) * vote;
              feat[G + g] += sk;
            }
          }
        }
      }
      const double norm = double(parts.forest->num_trees()) * n;
      est.part_side = float(side / norm);
      z += double(opt.part_side_weight) * double(est.part_side);
      est.side_features.resize(2 * G);
      for (std::size_t j = 0; j < 2 * G; ++j) est.side_features[j] = float(feat[j] / norm);
      if (use_model && parts.model->descriptor > 0) {
        const auto d = side_descriptor(prepared, f);
        est.side_features.insert(est.side_features.end(), d.begin(), d.end());
      }
      if (use_model) z = parts.model->score(est.side_features);
    }
    est.side_score = float(z);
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
  if (est.valid && opt.peak_kernel_bins > 0) {
    // mean shift in bin coordinates (bin b's centre is at b)
    const double sigma = opt.peak_kernel_bins;
    double x = (double(est.orientation_deg) - OrientationBins::kMinDeg) / OrientationBins::kWidthDeg - 0.5;
    for (int it = 0; it < 100; ++it) {
      double sw = 0, sx = 0;
      for (int b = std::max(0, int(std::floor(x - 4 * sigma))); b <= std::min(B - 1, int(std::ceil(x + 4 * sigma))); ++b) {
        const double w = double(est.histogram[std::size_t(b)]) * std::exp(-0.5 * ((double(b) - x) / sigma) * ((double(b) - x) / sigma));
        sw += w, sx += w * double(b);
      }
      if (!(sw > 0)) break;
      const double nx = sx / sw;
      const bool done = std::abs(nx - x) < 1e-4;
      x = nx;
      if (done) break;
    }
    est.orientation_deg = float(OrientationBins::kMinDeg + (x + 0.5) * OrientationBins::kWidthDeg);
  }
  est.confidence = best_mass / total;
  return est;
}

/// Fits a SideModel (L2-regularised logistic regression, Newton's method on
/// features scaled to unit RMS) to `features` (one row of 2 x groups values
/// per person, OrientationEstimate::side_features) and `turned_left` (the
/// truth, one per row). `descriptor`: how many of each row's features, at
/// its end, are the side descriptor's (0 or SideDescriptor::kSize). `l2` is
/// the ridge on the scaled weights (not on the bias). InputError for no
/// rows, rows of different length or without 2 x groups features before the
/// descriptor, one class only, or non-finite features. A template so that Eigen's solver is
/// compiled only where a model is fitted.
template <class Rows, class Labels>
SideModel fit_side_model(const Rows& features, const Labels& turned_left, double l2 = 1e-2, int iterations = 50, std::uint32_t descriptor = 0) {
  const std::size_t n = std::size(features);
  if (n == 0 || n != std::size(turned_left)) throw InputError("fit_side_model: no rows, or not one label per row");
  const std::size_t d = std::size(*std::begin(features));
  if (descriptor != 0 && descriptor != std::uint32_t(SideDescriptor::kSize))
    throw InputError("fit_side_model: a descriptor of " + std::to_string(descriptor) + " features (0 or " + std::to_string(SideDescriptor::kSize) + ")");
  if (d <= descriptor || (d - descriptor) % 2 != 0) throw InputError("fit_side_model: rows need 2 x groups features (and then the descriptor's)");
  if (!(l2 >= 0) || iterations < 1) throw InputError("fit_side_model: l2 >= 0 and iterations >= 1");
  const auto N = Eigen::Index(n), D = Eigen::Index(d);
  Eigen::MatrixXd X(N, D + 1);
  Eigen::VectorXd y(N);
  std::size_t i = 0, lefts = 0;
  auto lab = std::begin(turned_left);
  for (const auto& row : features) {
    if (std::size(row) != d) throw InputError("fit_side_model: rows of different lengths");
    std::size_t j = 0;
    for (const auto v : row) {
      if (!std::isfinite(double(v))) throw InputError("fit_side_model: a feature is not finite");
      X(Eigen::Index(i), Eigen::Index(j++)) = double(v);
    }
    X(Eigen::Index(i), Eigen::Index(d)) = 1.0;
    y(Eigen::Index(i)) = *lab ? 1.0 : 0.0;
    lefts += bool(*lab);
    ++lab, ++i;
  }
  if (lefts == 0 || lefts == n) throw InputError("fit_side_model: the people are all turned one way");
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(Eigen::Index(d + 1));
  for (std::size_t j = 0; j < d; ++j) {
    const double rms = X.col(Eigen::Index(j)).norm() / std::sqrt(double(n));
    scale(Eigen::Index(j)) = rms > 1e-12 ? 1.0 / rms : 0.0;  // a feature that is always 0 gets weight 0
  }
  X = X * scale.asDiagonal();
  Eigen::VectorXd ridge = Eigen::VectorXd::Constant(Eigen::Index(d + 1), l2 * double(n));
  ridge(Eigen::Index(d)) = 1e-9 * double(n);  // the bias is not shrunk
  Eigen::VectorXd w = Eigen::VectorXd::Zero(Eigen::Index(d + 1));
  for (int it = 0; it < iterations; ++it) {
    Eigen::VectorXd p = X * w;
    for (auto& v : p) v = 1.0 / (1.0 + std::exp(-std::clamp(v, -30.0, 30.0)));
    const Eigen::VectorXd grad = X.transpose() * (p - y) + ridge.cwiseProduct(w);
    const Eigen::VectorXd s = (p.array() * (1.0 - p.array())).matrix();
    Eigen::MatrixXd H = X.transpose() * s.asDiagonal() * X;
    H.diagonal() += ridge;
    const Eigen::VectorXd step = H.ldlt().solve(grad);
    w -= step;
    if (step.lpNorm<Eigen::Infinity>() < 1e-9) break;
  }
  SideModel m;
  m.descriptor = descriptor;
  m.weights.resize(d);
  for (std::size_t j = 0; j < d; ++j) m.weights[j] = float(w(Eigen::Index(j)) * scale(Eigen::Index(j)));
  m.bias = float(w(Eigen::Index(d)));
  return m;
}

}  // namespace hamon::forest
