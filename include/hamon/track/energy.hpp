#pragma once
/// \file
/// The tracker's energy (seed 5.3.1.2-5.3.1.3) and its analytic gradient in
/// the tangent space of TreePose:
///
///   E(theta) = 1/(2 N) sum_x D(x, theta)^2  +  lambda / (2 M) sum_y r(y, theta)^2
///
/// Data term: each observed point x is transformed into every part's frame,
/// its distance looked up in the part's SDF (world distance D = g sdf_i),
/// and the point assigned to the part of least |D| (the closest surface).
/// Points assigned to a frozen (non-visible) part contribute nothing, and
/// points farther than D_thresh from their part are outliers and dropped.
///
/// Reciprocal 2D term: surface samples y of the visible parts are projected
/// into the image; r is the signed distance field of the observed silhouette
/// at the projection (pixels, positive outside), clamped at 0 and turned into
/// metres by z / fx, so both terms are squared metres. Samples that project
/// outside the image, or behind a nearer scene surface (an occluder), are
/// not counted: the silhouette says nothing about them.
///
/// Squared residuals keep the energy C1 for BFGS (the seed sums distances;
/// DART itself uses squares). The gradient never forms a Jacobian: each
/// point adds (v, y x v, v . y) to its part's accumulators, which are summed
/// up the tree once per evaluation, O(N + parts) per call.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/track/model.hpp"
#include "hamon/track/observation.hpp"

namespace hamon::track {

/// Options of the energy (metres).
struct EnergyOptions {
  double reciprocal_weight = 0.2;     ///< lambda of the 2D reciprocal term, in [0, 1]; 0 = off
  /// D_thresh (m): points farther from their part are dropped; inf keeps all.
  /// 0.25 m: far enough that a limb which moved fast between frames keeps
  /// the points that pull it along (0.10 and 0.15 lost raised arms in eval-tracker).
  double outlier_distance_m = 0.25;
  double occlusion_margin_m = 0.10;   ///< a reading this much nearer than a model sample occludes it
  /// Samples this close outside the silhouette (pixels) cost nothing: real
  /// silhouettes lose a pixel or two at grazing edges, and pulling the
  /// template inside them would shrink it.
  double reciprocal_tolerance_px = 1.5;
  bool optimise_scale = false;        ///< let g vary (shape estimation); else its gradient is zero
  void validate() const {
    if (!(reciprocal_weight >= 0 && reciprocal_weight <= 1))
      throw ConfigError("EnergyOptions::reciprocal_weight", "lambda in [0, 1]");
    if (!(outlier_distance_m > 0)) throw ConfigError("EnergyOptions::outlier_distance_m", "> 0 m (inf disables)");
    if (!(occlusion_margin_m >= 0)) throw ConfigError("EnergyOptions::occlusion_margin_m", ">= 0 m");
    if (!(reciprocal_tolerance_px >= 0)) throw ConfigError("EnergyOptions::reciprocal_tolerance_px", ">= 0 px");
  }
};

/// Per-evaluation statistics.
struct EnergyStats {
  std::size_t inliers = 0;     ///< points that contributed to the data term
  std::size_t outliers = 0;    ///< points beyond D_thresh
  std::size_t frozen = 0;      ///< points assigned to a frozen part
  std::size_t reciprocal_active = 0;  ///< samples outside the silhouette
  double data = 0, reciprocal = 0;    ///< the two terms of the last value
};

/// The energy of one frame: a callable for optim::Bfgs
/// (`double operator()(const Pose&, Tangent& grad)`).
template <class B>
class ArticulatedEnergy {
 public:
  using Model = TrackerModel<B>;
  static constexpr std::size_t part_count = Model::part_count;
  using Pose = typename Model::Pose;
  using Tangent = typename Pose::Tangent;
  using FK = typename Model::FK;

  /// `active[i]` false freezes part i: its rotation keeps the start pose and
  /// its points are ignored (seed 5.3.1.3, "Skeleton joints visibility").
  ArticulatedEnergy(const Model& model, const Observation& obs, const EnergyOptions& options,
                    const std::array<bool, part_count>& active)
      : model_(model), obs_(obs), opt_(options), active_(active) {
    opt_.validate();
    sample_count_ = 0;
    for (std::size_t i = 0; i < part_count; ++i)
      if (active_[i]) sample_count_ += std::size_t(model_.surface(i).cols());
  }
  ArticulatedEnergy(const Model& model, const Observation& obs, const EnergyOptions& options = {})
      : ArticulatedEnergy(model, obs, options, all_active()) {}

  [[nodiscard]] static std::array<bool, part_count> all_active() {
    std::array<bool, part_count> a;
    a.fill(true);
    return a;
  }
  [[nodiscard]] const EnergyStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const std::array<bool, part_count>& active() const noexcept { return active_; }

  /// E(pose) and its tangent gradient.
  double operator()(const Pose& pose, Tangent& grad) const {
    FK fk;
    model_.tree().forward(pose, fk);
    return evaluate(fk, grad);
  }
  /// E(pose) only.
  [[nodiscard]] double value(const Pose& pose) const {
    Tangent g;
    return (*this)(pose, g);
  }

  /// The part each observed point is assigned to (-1: none within reach)
  /// and its world distance (m), at `pose`.
  void assign(const Pose& pose, std::vector<int>& part, std::vector<float>& distance) const {
    FK fk;
    model_.tree().forward(pose, fk);
    const Frames fr = frames(fk);
    const Eigen::Index n = obs_.points.cols();
    part.assign(std::size_t(n), -1);
    distance.assign(std::size_t(n), std::numeric_limits<float>::infinity());
    for (Eigen::Index k = 0; k < n; ++k) {
      Eigen::Vector3f p, g;
      float sdf = 0;
      const int best = closest_part(fr, obs_.points.col(k), p, g, sdf);
      if (best < 0) continue;
      part[std::size_t(k)] = best;
      distance[std::size_t(k)] = fr.g * sdf;
    }
  }

 private:
  struct Frames {
    std::array<Eigen::Matrix3f, part_count> A;  // part_R_world / g
    std::array<Eigen::Matrix3f, part_count> R;  // world_R_part
    std::array<Eigen::Vector3f, part_count> o;
    float g = 1;
  };
  struct Acc {
    Eigen::Vector3d v = Eigen::Vector3d::Zero(), xv = Eigen::Vector3d::Zero();
    double dot = 0;
    void add(const Eigen::Vector3f& x, const Eigen::Vector3f& w) {
      const Eigen::Vector3d xd = x.cast<double>(), wd = w.cast<double>();
      v += wd;
      xv += xd.cross(wd);
      dot += wd.dot(xd);
    }
  };

  [[nodiscard]] Frames frames(const FK& fk) const {
    Frames f;
    f.g = float(fk.scale);
    for (std::size_t i = 0; i < part_count; ++i) {
      f.R[i] = fk.matrix[i].template cast<float>();
      f.A[i] = f.R[i].transpose() / f.g;
      f.o[i] = fk.origin[i].template cast<float>();
    }
    return f;
  }

  // Closest part of point x by |sdf|, pruned by each grid's cheap lower
  // bound: the part of least bound is looked up first, then only parts
  // whose bound is below the best distance so far.
  int closest_part(const Frames& fr, const Eigen::Vector3f& x, Eigen::Vector3f& p_best, Eigen::Vector3f& grad_best,
                   float& sdf_best) const {
    std::array<Eigen::Vector3f, part_count> p;
    std::array<float, part_count> lb;
    std::size_t first = 0;
    for (std::size_t i = 0; i < part_count; ++i) {
      p[i] = fr.A[i] * (x - fr.o[i]);
      lb[i] = model_.sdf(i).abs_lower_bound(p[i]);
      if (lb[i] < lb[first]) first = i;
    }
    Eigen::Vector3f g;
    float best = model_.sdf(first).value_and_gradient(p[first], g);
    if (!std::isfinite(best)) return -1;
    int best_i = int(first);
    grad_best = g;
    for (std::size_t i = 0; i < part_count; ++i) {
      if (i == first || lb[i] >= std::abs(best)) continue;
      const float d = model_.sdf(i).value_and_gradient(p[i], g);
      if (std::abs(d) < std::abs(best)) best = d, best_i = int(i), grad_best = g;
    }
    p_best = p[std::size_t(best_i)];
    sdf_best = best;
    return best_i;
  }

  double evaluate(const FK& fk, Tangent& grad) const {
    const Frames fr = frames(fk);
    std::array<Acc, part_count> acc{};
    double scale_extra = 0;
    stats_ = {};

    // ---- data term ----
    const Eigen::Index n = obs_.points.cols();
    const double wn = n > 0 ? 1.0 / double(n) : 0.0;
    const float dthresh = float(opt_.outlier_distance_m);
    double data = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      const Eigen::Vector3f x = obs_.points.col(k);
      Eigen::Vector3f p, gs;
      float sdf = 0;
      const int i = closest_part(fr, x, p, gs, sdf);
      if (i < 0) continue;
      const float D = fr.g * sdf;
      if (!active_[std::size_t(i)]) {
        ++stats_.frozen;
        continue;
      }
      if (std::abs(D) > dthresh) {
        ++stats_.outliers;
        continue;
      }
      ++stats_.inliers;
      data += 0.5 * double(D) * double(D);
      // dD = sdf dg - (R grad_sdf) . J delta  ->  v = -D R grad_sdf
      acc[std::size_t(i)].add(x, -(D * float(wn)) * (fr.R[std::size_t(i)] * gs));
      scale_extra += double(D) * double(sdf);
    }
    data *= wn;
    scale_extra *= wn;

    // ---- reciprocal 2D term ----
    double recip = 0;
    if (opt_.reciprocal_weight > 0 && !obs_.silhouette_field.field().empty() && sample_count_ > 0) {
      const auto& K = obs_.intrinsics;
      const float fx = float(K.fx), fy = float(K.fy), cx = float(K.cx), cy = float(K.cy);
      const float ratio = fy / fx;
      const double wm = opt_.reciprocal_weight / double(sample_count_);
      const float margin = float(opt_.occlusion_margin_m), tol = float(opt_.reciprocal_tolerance_px);
      const int w = obs_.width(), h = obs_.height();
      for (std::size_t i = 0; i < part_count; ++i) {
        if (!active_[i]) continue;
        const Eigen::Matrix3Xf& S = model_.surface(i);
        const Eigen::Matrix3f gR = fr.g * fr.R[i];
        for (Eigen::Index s = 0; s < S.cols(); ++s) {
          const Eigen::Vector3f y = fr.o[i] + gR * S.col(s);
          if (!(y.z() > 0.1f)) continue;
          const float iz = 1.0f / y.z();
          const float u = fx * y.x() * iz + cx, v = fy * y.y() * iz + cy;
          if (!(u >= 0 && v >= 0 && u <= float(w - 1) && v <= float(h - 1))) continue;
          const int ui = int(u + 0.5f), vi = int(v + 0.5f);
          const float zobs = obs_.depth_m(ui, vi);
          if (obs_.silhouette(ui, vi) == 0 && zobs > 0 && zobs < y.z() - margin) continue;  // behind an occluder
          Eigen::Vector2f g2;
          const float dt = obs_.silhouette_field.value_and_gradient(u, v, g2) - tol;
          if (!(dt > 0)) continue;
          ++stats_.reciprocal_active;
          const float r = dt * y.z() / fx;
          recip += 0.5 * double(r) * double(r);
          // r = dt(u(y), v(y)) z / fx
          const Eigen::Vector3f dr(g2.x(), g2.y() * ratio,
                                   -(g2.x() * y.x() + g2.y() * ratio * y.y()) * iz + dt / fx);
          acc[i].add(y, (float(wm) * r) * dr);
        }
      }
      recip *= wm;
    }

    // ---- gradient: part accumulators summed up the tree ----
    grad.setZero();
    for (std::size_t i = part_count; i-- > 1;) {
      const auto p = std::size_t(Model::Rig::parents[i]);
      acc[p].v += acc[i].v;
      acc[p].xv += acc[i].xv;
      acc[p].dot += acc[i].dot;
    }
    // (acc now holds subtree sums; acc[0] is everything)
    grad.template segment<3>(0) = acc[0].v;
    for (std::size_t j = 0; j < part_count; ++j) {
      if (!active_[j]) continue;
      grad.template segment<3>(Pose::rotation_index(j)) =
          fk.matrix[j].transpose() * (acc[j].xv - fk.origin[j].cross(acc[j].v));
    }
    if (opt_.optimise_scale)
      grad(Pose::scale_index) = (acc[0].dot - fk.root_translation.dot(acc[0].v)) / fk.scale + scale_extra;
    stats_.data = data;
    stats_.reciprocal = recip;
    return data + recip;
  }

  const Model& model_;
  const Observation& obs_;
  EnergyOptions opt_;
  std::array<bool, part_count> active_;
  std::size_t sample_count_ = 0;
  mutable EnergyStats stats_;
};

}  // namespace hamon::track
