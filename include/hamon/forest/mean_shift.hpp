#pragma once
/// \file
/// Weighted Gaussian-kernel mean shift over 3D points (seed 5.2.1, after
/// Shotton et al. 2011, section 4): the density of a body part is
///   f(x) = sum_i w_i exp(-|x - x_i|^2 / b^2),
/// over the back-projected pixels x_i of a depth image with weights
/// w_i = p_i * z_i^2 / (fx * fy): the part probability of the pixel times the
/// surface area the pixel covers at depth z_i (metres^2), so that a part
/// gives the same mass near or far (Shotton's "p * d^2" weighting). Modes are
/// found by mean shift from several starting points and the densest wins.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "hamon/core/error.hpp"

namespace hamon::forest {

/// Mean-shift options (validated once).
struct MeanShiftOptions {
  float bandwidth_m = 0.06f;        ///< Gaussian kernel width b, metres (Shotton: 0.065 m)
  int max_iterations = 20;          ///< per starting point
  float tolerance_m = 0.001f;       ///< stop when a step is shorter, metres
  int max_points = 400;             ///< points kept per density (evenly subsampled above)
  int num_starts = 6;               ///< starting points: the weighted mean plus evenly spread points
  void validate() const {
    if (!(bandwidth_m > 0.001f && bandwidth_m < 2.f)) throw ConfigError("MeanShiftOptions::bandwidth_m", "metres in (0.001, 2)");
    if (max_iterations < 1) throw ConfigError("MeanShiftOptions::max_iterations", ">= 1");
    if (!(tolerance_m > 0)) throw ConfigError("MeanShiftOptions::tolerance_m", "positive metres");
    if (max_points < 1) throw ConfigError("MeanShiftOptions::max_points", ">= 1");
    if (num_starts < 1) throw ConfigError("MeanShiftOptions::num_starts", ">= 1");
  }
};

/// A density mode.
struct Mode {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  ///< metres
  float density = 0;       ///< sum_i w_i exp(-|x - x_i|^2 / b^2) at the mode (same unit as the weights)
  float total_weight = 0;  ///< sum of all weights of the density (e.g. the part's visible area, m^2)
};

/// The densest mode of the weighted points (weights >= 0). Empty when there
/// are no points or the weights sum to zero. Points beyond `max_points` are
/// evenly subsampled (their weights scaled so the total is kept).
inline std::optional<Mode> mean_shift_mode(const std::vector<Eigen::Vector3f>& points, const std::vector<float>& weights,
                                           const MeanShiftOptions& opt = {}) {
  opt.validate();
  if (points.size() != weights.size()) throw InputError("mean_shift_mode: " + std::to_string(points.size()) + " points but " +
                                                        std::to_string(weights.size()) + " weights");
  double total = 0;
  for (float w : weights) {
    if (!(w >= 0) || !std::isfinite(w)) throw InputError("mean_shift_mode: weights must be finite and >= 0");
    total += w;
  }
  if (points.empty() || !(total > 0)) return std::nullopt;
  // Subsample evenly: the order of pixels is spatial, so a stride keeps the shape.
  std::vector<Eigen::Vector3f> x;
  std::vector<float> w;
  const std::size_t n = points.size(), m = std::min<std::size_t>(n, std::size_t(opt.max_points));
  x.reserve(m);
  w.reserve(m);
  double kept = 0;
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t i = k * n / m;
    if (!points[i].allFinite()) throw InputError("mean_shift_mode: non-finite point");
    if (weights[i] <= 0) continue;
    x.push_back(points[i]);
    w.push_back(weights[i]);
    kept += weights[i];
  }
  if (x.empty()) {  // every sampled weight was zero: take the positive ones
    for (std::size_t i = 0; i < n && x.size() < m; ++i)
      if (weights[i] > 0) {
        x.push_back(points[i]);
        w.push_back(weights[i]);
        kept += weights[i];
      }
  }
  const float rescale = float(total / kept);
  for (auto& v : w) v *= rescale;
  const float inv_b2 = 1.f / (opt.bandwidth_m * opt.bandwidth_m);
  auto density_at = [&](const Eigen::Vector3f& c) {
    float d = 0;
    for (std::size_t i = 0; i < x.size(); ++i) d += w[i] * std::exp(-(x[i] - c).squaredNorm() * inv_b2);
    return d;
  };
  std::vector<Eigen::Vector3f> starts;
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  for (std::size_t i = 0; i < x.size(); ++i) mean += w[i] * x[i];
  mean /= float(total);
  starts.push_back(mean);
  for (int s = 1; s < opt.num_starts && std::size_t(s) <= x.size(); ++s) starts.push_back(x[(std::size_t(s) * x.size()) / std::size_t(opt.num_starts)]);
  Mode best;
  best.density = -1;
  for (Eigen::Vector3f c : starts) {
    for (int it = 0; it < opt.max_iterations; ++it) {
      Eigen::Vector3f num = Eigen::Vector3f::Zero();
      float den = 0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        const float k = w[i] * std::exp(-(x[i] - c).squaredNorm() * inv_b2);
        num += k * x[i];
        den += k;
      }
      if (!(den > 1e-30f)) break;  // a start far from every point stays put
      const Eigen::Vector3f next = num / den;
      const bool done = (next - c).norm() < opt.tolerance_m;
      c = next;
      if (done) break;
    }
    const float d = density_at(c);
    if (d > best.density) {
      best.density = d;
      best.position = c;
    }
  }
  best.total_weight = float(total);
  return best;
}

}  // namespace hamon::forest
