#pragma once
/// \file
/// The DART-style articulated tracker (seed 5.3.1.2-5.3.1.5), one frame at
/// a time on one CPU core:
///
///  1. visibility: the last pose's part points (midpoints; endpoints of leaf
///     parts) are projected; parts outside the image or without person depth
///     around them are frozen at their last pose;
///  2. BFGS on ArticulatedEnergy (data term with outlier removal, optional
///     2D reciprocal term) from the last pose, in the quaternion tangent
///     space, then projection onto the joint limits;
///  3. leg-crossing fix: when the sigmoid collision energy of the 7 spheres
///     per leg part exceeds a threshold, the poses with knees and with
///     ankles swapped are fitted and refined, and the one of least collision
///     is kept;
///  4. failure detection: the template is rasterised over the observed
///     silhouette; an overlap ratio below the threshold (0.75) reports
///     `lost` (the caller, or `track(obs, source)`, re-initialises).
///
/// Every step can be switched off for ablations (TrackerOptions).
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <optional>
#include <vector>

#include "hamon/core/skeleton.hpp"
#include "hamon/optim/bfgs.hpp"
#include "hamon/render/rasterizer.hpp"
#include "hamon/track/energy.hpp"
#include "hamon/track/initialise.hpp"
#include "hamon/track/model.hpp"
#include "hamon/track/observation.hpp"

namespace hamon::track {

/// Outcome of one frame.
enum class TrackStatus {
  tracking,          ///< pose updated and verified against the silhouette
  reinitialised,     ///< the tracker had failed and was re-initialised from a skeleton this frame
  lost,              ///< the overlap test failed or the pose explains too few points (and no skeleton was available to re-initialise)
  no_observation,    ///< empty silhouette, no valid depth, or too few points: pose kept
  not_initialised,   ///< no pose yet: call initialise()
};

[[nodiscard]] constexpr const char* to_string(TrackStatus s) noexcept {
  switch (s) {
    case TrackStatus::tracking: return "tracking";
    case TrackStatus::reinitialised: return "reinitialised";
    case TrackStatus::lost: return "lost";
    case TrackStatus::no_observation: return "no_observation";
    case TrackStatus::not_initialised: return "not_initialised";
  }
  return "unknown";
}

/// What a tracker has learned of the body's size g (EnergyOptions::optimise_scale).
struct ScaleEstimate {
  double g = 1.0;  ///< the scale used at the next initialisation
  int frames = 0;  ///< tracked frames behind g; 0: nothing learned yet (g is the starting value)
};

/// Options of the tracker; the defaults are the evaluated configuration.
struct TrackerOptions {
  EnergyOptions energy;
  int max_iterations = 25;            ///< BFGS iterations per frame, >= 1
  double max_step = 0.25;             ///< tangent step bound (m, rad) per line search
  bool visibility = true;             ///< freeze non-visible parts (5.3.1.3)
  int visibility_radius_px = 4;       ///< neighbourhood searched for person depth, pixels at QVGA, >= 0
  bool joint_limits = true;           ///< project each result onto the rig's limits
  bool leg_crossing = true;           ///< the leg-crossing fix (5.3.1.3)
  double collision_gamma = 200.0;     ///< sigmoid steepness (1/m)
  double collision_threshold = 1.0;   ///< E_int above which swaps are tried
  double swap_energy_ratio = 1.05;    ///< a swapped pose is kept only if its energy is at most this times the current one
  bool failure_detection = true;      ///< the overlap test (5.3.1.5)
  double overlap_threshold = 0.75;    ///< below: failure
  double overlap_resolution = 0.5;    ///< image scale of the overlap test, (0, 1]
  bool predict_translation = true;    ///< start each frame from a constant-velocity guess of the root
  /// A pose whose visible parts explain less than this fraction of the
  /// observed points (inliers: points within D_thresh of an active part)
  /// has lost the person: the frame is `lost`, also with `failure_detection`
  /// off. Without it, a tracker whose parts had all been frozen (judged out
  /// of view) kept reporting a pose it no longer optimised, and the
  /// constant-velocity guess carried it away: eval-tracker's motion capture
  /// walk without failure detection ended 3.6 m from the person (1.80 m mean
  /// joint error). 0 = off.
  double min_explained_fraction = 0.2;
  JointFitOptions init;               ///< the joint fit of (re-)initialisation
  /// With `energy.optimise_scale`, the body's size g is learned from the
  /// depth data over this many tracked frames: each of them fits g (clamped
  /// to init's [min_scale, max_scale]) and the tracker keeps their mean.
  /// Then g is fixed at that mean, for this track and every later
  /// initialisation: left free, g drifts to absorb a pose the fit gets wrong
  /// (a 10 % smaller person waving: 0.90 -> 1.07 within 8 frames). While
  /// nothing is learned, an initialisation with `init.estimate_scale` takes
  /// g from the skeleton's bone lengths.
  int scale_learning_frames = 30;
  /// Only frames in which every part is visible (not frozen) teach g; in
  /// the others it stays at the mean so far.
  bool scale_from_whole_body = true;
  void validate() const {
    energy.validate();
    init.validate();
    if (scale_learning_frames < 1) throw ConfigError("TrackerOptions::scale_learning_frames", ">= 1");
    if (max_iterations < 1) throw ConfigError("TrackerOptions::max_iterations", ">= 1");
    if (!(max_step > 0)) throw ConfigError("TrackerOptions::max_step", "> 0");
    if (visibility_radius_px < 0) throw ConfigError("TrackerOptions::visibility_radius_px", ">= 0");
    if (!(swap_energy_ratio > 0)) throw ConfigError("TrackerOptions::swap_energy_ratio", "> 0");
    if (!(collision_gamma > 0)) throw ConfigError("TrackerOptions::collision_gamma", "> 0");
    if (!(overlap_threshold >= 0 && overlap_threshold <= 1)) throw ConfigError("TrackerOptions::overlap_threshold", "[0, 1]");
    if (!(overlap_resolution > 0 && overlap_resolution <= 1)) throw ConfigError("TrackerOptions::overlap_resolution", "(0, 1]");
    if (!(min_explained_fraction >= 0 && min_explained_fraction <= 1))
      throw ConfigError("TrackerOptions::min_explained_fraction", "a fraction in [0, 1] (0 = off)");
  }
};

/// Result of one frame.
template <std::size_t N>
struct TrackResult {
  TrackStatus status = TrackStatus::not_initialised;
  Skeleton skeleton;                 ///< 15 joints, camera frame (confidence 0 for frozen parts' joints)
  double overlap = 0;                ///< overlap ratio of the failure test (1 when not run)
  double energy = 0;                 ///< final energy
  int iterations = 0;                ///< BFGS iterations
  bool legs_swapped = false;         ///< the leg-crossing fix changed the pose
  double collision = 0;              ///< leg collision energy of the final pose
  std::array<bool, N> visible{};     ///< parts optimised this frame
  EnergyStats stats;
  [[nodiscard]] bool ok() const noexcept {
    return status == TrackStatus::tracking || status == TrackStatus::reinitialised;
  }
};

/// Sigmoid leg collision energy of seed 5.3.1.3 between the left and the
/// right leg spheres: sum over pairs of 1 / (1 + exp(-(r_s + r_t - |c_s - c_t|) gamma)).
template <class B, class FK>
[[nodiscard]] double leg_collision(const TrackerModel<B>& model, const FK& fk, double gamma) {
  const auto& rig = model.rig();
  std::array<std::array<Eigen::Vector3d, body::kSpheresPerLegPart>, 4> c;
  std::array<std::array<double, body::kSpheresPerLegPart>, 4> r;
  for (std::size_t s = 0; s < 4; ++s)
    for (std::size_t k = 0; k < body::kSpheresPerLegPart; ++k) {
      const auto& sp = rig.leg_spheres(s)[k];
      c[s][k] = fk.point(rig.leg_part(s), sp.centre.template cast<double>());
      r[s][k] = fk.scale * sp.radius;
    }
  double e = 0;
  for (std::size_t ls : {0u, 1u})      // left thigh, left shin
    for (std::size_t rs : {2u, 3u})    // right thigh, right shin
      for (std::size_t a = 0; a < body::kSpheresPerLegPart; ++a)
        for (std::size_t b = 0; b < body::kSpheresPerLegPart; ++b) {
          const double pen = r[ls][a] + r[rs][b] - (c[ls][a] - c[rs][b]).norm();
          e += 1.0 / (1.0 + std::exp(-pen * gamma));
        }
  return e;
}

template <class B>
class Tracker {
 public:
  using Model = TrackerModel<B>;
  static constexpr std::size_t part_count = Model::part_count;
  using Pose = typename Model::Pose;
  using Tangent = typename Pose::Tangent;
  using Result = TrackResult<part_count>;

  explicit Tracker(const Model& model, TrackerOptions options = {}) : model_(&model), opt_(options) {
    opt_.validate();
    const auto& w = model_->rig().rest_vertices();
    ones_.assign(std::size_t(w.cols()), 1.0f);
  }

  [[nodiscard]] const TrackerOptions& options() const noexcept { return opt_; }
  /// The body model tracked (held by reference: it must outlive its use).
  [[nodiscard]] const Model& model() const noexcept { return *model_; }
  /// Tracks another body model from now on (e.g. the identified person's own
  /// width, pipeline::TrackingLoop::set_body). The pose is forgotten, so the
  /// next frame initialises; the scale estimate is kept (set it too when the
  /// model belongs to somebody else). Both models must come from the same
  /// body template (the skin's vertex count is checked).
  void set_model(const Model& model) {
    if (model.rig().rest_vertices().cols() != model_->rig().rest_vertices().cols())
      throw ConfigError("Tracker::set_model", "a model of the same body template (its skin has a different vertex count)");
    model_ = &model;
    reset();
  }
  [[nodiscard]] bool initialised() const noexcept { return pose_.has_value(); }
  [[nodiscard]] const std::optional<Pose>& pose() const noexcept { return pose_; }
  /// Body scale g used at the next initialisation (and kept while tracking).
  void set_scale(double g) {
    if (!(g > 0)) throw ConfigError("Tracker::set_scale", "g > 0");
    scale_ = g;
    if (pose_) pose_->scale = g;
  }
  [[nodiscard]] double scale() const noexcept { return scale_; }
  /// The learned scale and its evidence (to keep per person, e.g. by
  /// pipeline::TrackingLoop), and its restoration; {} forgets it.
  [[nodiscard]] ScaleEstimate scale_estimate() const noexcept { return {scale_, scale_frames_}; }
  void set_scale_estimate(const ScaleEstimate& e) {
    if (!(e.g > 0) || !std::isfinite(e.g) || e.frames < 0)
      throw ConfigError("Tracker::set_scale_estimate", "finite g > 0 and frames >= 0");
    scale_ = e.g;
    scale_frames_ = e.frames;
  }
  /// Forgets the pose (the next frame needs initialise()).
  void reset() noexcept { pose_.reset(), velocity_.setZero(); }
  /// Sets the pose directly (camera frame).
  void set_pose(const Pose& p) {
    pose_ = p;
    scale_ = p.scale;
    velocity_.setZero();
  }

  /// Initialises from a skeleton (camera frame). With `estimate_scale` in
  /// the options, g is fitted to the skeleton's limb lengths and kept.
  /// False when the skeleton has too few usable joints.
  bool initialise(const Skeleton& skeleton) {
    JointFitOptions jo = opt_.init;
    if (scale_frames_ > 0) jo.estimate_scale = false;  // g learned from tracked frames
    const auto fit = initialise_from_skeleton(*model_, skeleton, scale_, jo);
    if (!fit) return false;
    pose_ = fit->pose;
    scale_ = pose_->scale;
    velocity_.setZero();
    return true;
  }

  /// Tracks one frame from the last pose.
  Result track(const Observation& obs) { return track_impl(obs, nullptr); }

  /// Tracks one frame; when not initialised or lost, asks `source(obs)` (any
  /// callable returning std::optional<Skeleton>) for a skeleton, initialises
  /// from it and tracks the frame again (status `reinitialised`).
  template <class SkeletonSource>
  Result track(const Observation& obs, SkeletonSource&& source) {
    return track_impl(obs, &source);
  }

  /// Overlap ratio (Dice) of the template at `pose` with the observed silhouette,
  /// on a grid of overlap_resolution x the image size. Pixels where the
  /// scene is nearer than the template (occluders) count for neither.
  [[nodiscard]] double overlap(const Pose& pose, const Observation& obs) const {
    if (obs.silhouette_pixels == 0) return 0;
    const double s = opt_.overlap_resolution;
    const int w = std::max(2, int(std::lround(obs.width() * s))), h = std::max(2, int(std::lround(obs.height() * s)));
    const Intrinsics K = obs.intrinsics.scaled(s);
    if (K.width != w || K.height != h) throw InputError("Tracker::overlap: scaled intrinsics do not match the grid");
    const double sx = double(w) / obs.width(), sy = double(h) / obs.height();
    model_->rig().pose_into(pose, posed_);
    render::DrawCall dc;
    dc.vertices_cam = &posed_.mesh.vertices;
    dc.triangles = &posed_.mesh.triangles;
    dc.shade_front = ones_.data();
    dc.label = 1;
    raster_.reset(w, h, Rgb8{0, 0, 0});
    render::Rasterizer(K).draw(dc, raster_);
    std::size_t model = 0, sil = 0, both = 0;
    const float margin = float(opt_.energy.occlusion_margin_m);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const int fu = std::min(obs.width() - 1, int((u + 0.5) / sx)), fv = std::min(obs.height() - 1, int((v + 0.5) / sy));
        const bool in_sil = obs.silhouette(fu, fv) != 0;
        const float iz = raster_.inv_depth[std::size_t(v) * std::size_t(w) + std::size_t(u)];
        bool in_model = iz > 0;
        if (in_model && !in_sil) {
          const float zobs = obs.depth_m(fu, fv);
          if (zobs > 0 && zobs < 1.0f / iz - margin) in_model = false;  // occluded: unobservable
        }
        model += in_model;
        sil += in_sil;
        both += in_model && in_sil;
      }
    return model + sil == 0 ? 0.0 : 2.0 * double(both) / double(model + sil);
  }

  /// Visibility of each part at `pose` (seed 5.3.1.3): a part is frozen when
  /// its point projects outside the image, or when no person pixel lies
  /// around it and the scene there is nearer than the part (an occluder) or
  /// has no reading. Unlike the seed's rule (frozen whenever no person depth
  /// is around), a part whose point lands on farther background is free
  /// space, not occlusion: it stays free, so a limb that moved fast (an arm
  /// raised to drink) is pulled back by the data and reciprocal terms
  /// instead of staying frozen where it was.
  [[nodiscard]] std::array<bool, part_count> visibility(const Pose& pose, const Observation& obs) const {
    std::array<bool, part_count> vis;
    vis.fill(true);
    if (!opt_.visibility) return vis;
    const auto fk = model_->tree().forward(pose);
    const auto& K = obs.intrinsics;
    const int r = std::max(1, int(std::lround(opt_.visibility_radius_px * obs.width() / 320.0)));
    const float margin = float(opt_.energy.occlusion_margin_m);
    for (std::size_t i = 0; i < part_count; ++i) {
      const Eigen::Vector3d x = fk.point(i, model_->visibility_point(i));
      vis[i] = false;
      if (!(x.z() > 0.1)) continue;
      const double u = K.fx * x.x() / x.z() + K.cx, v = K.fy * x.y() / x.z() + K.cy;
      if (!(u >= 0 && v >= 0 && u <= obs.width() - 1 && v <= obs.height() - 1)) continue;
      const int ui = int(std::lround(u)), vi = int(std::lround(v));
      int farther = 0, nearer = 0;
      for (int dv = -r; dv <= r && !vis[i]; ++dv)
        for (int du = -r; du <= r; ++du) {
          const int uu = ui + du, vv = vi + dv;
          if (uu < 0 || vv < 0 || uu >= obs.width() || vv >= obs.height()) continue;
          if (obs.silhouette(uu, vv) != 0) {
            vis[i] = true;
            break;
          }
          const float z = obs.depth_m(uu, vv);
          if (z > 0 && z < float(x.z()) - margin) ++nearer;
          else if (z > 0) ++farther;
        }
      if (!vis[i] && farther > nearer) vis[i] = true;  // free space in front of background
    }
    return vis;
  }

  /// The 15 joints of a pose (camera frame; confidence 1).
  [[nodiscard]] Skeleton skeleton(const Pose& pose) const { return model_->rig().joints(model_->tree().forward(pose)); }

 private:
  template <class SourcePtr>
  Result track_impl(const Observation& obs, SourcePtr source) {
    Result res;
    if (!obs.usable()) {
      res.status = pose_ ? TrackStatus::no_observation : TrackStatus::not_initialised;
      if (pose_) res.skeleton = skeleton(*pose_);
      velocity_.setZero();
      return res;
    }
    bool reinit = false;
    if (!pose_) {
      if (!try_reinitialise(obs, source)) return res;  // not_initialised
      reinit = true;
    }
    res = step(obs);
    if (res.status == TrackStatus::lost && !reinit && try_reinitialise(obs, source)) {
      res = step(obs);
      reinit = true;
    }
    if (reinit && res.status == TrackStatus::tracking) res.status = TrackStatus::reinitialised;
    if (res.status == TrackStatus::lost) velocity_.setZero();
    return res;
  }

  template <class SourcePtr>
  bool try_reinitialise(const Observation& obs, SourcePtr source) {
    if constexpr (std::is_null_pointer_v<SourcePtr>) {
      return false;
    } else {
      const std::optional<Skeleton> s = (*source)(obs);
      return s && initialise(*s);
    }
  }

  [[nodiscard]] bool learning_scale() const noexcept {
    return opt_.energy.optimise_scale && scale_frames_ < opt_.scale_learning_frames;
  }

  Result step(const Observation& obs) {
    Result res;
    Pose start = *pose_;
    if (opt_.predict_translation) start.translation += velocity_;
    res.visible = visibility(start, obs);
    // g is learned only from frames that see every part: an occluded or cut
    // body says little about its size
    const bool whole = std::all_of(res.visible.begin(), res.visible.end(), [](bool v) { return v; });
    EnergyOptions eo = opt_.energy;
    eo.optimise_scale = learning_scale() && (whole || !opt_.scale_from_whole_body);
    if (opt_.energy.optimise_scale && !eo.optimise_scale) start.scale = scale_;  // fixed at what is learned
    ArticulatedEnergy<B> energy(*model_, obs, eo, res.visible);
    Pose pose = solve(energy, start, opt_.max_iterations, res.iterations);
    if (opt_.joint_limits) pose = model_->rig().limits().clamp(pose);
    clamp_scale(pose);

    if (opt_.leg_crossing) {
      const auto fk = model_->tree().forward(pose);
      res.collision = leg_collision(*model_, fk, opt_.collision_gamma);
      if (res.collision > opt_.collision_threshold) {
        Pose best = pose;
        double best_c = res.collision, best_e = energy.value(pose);
        const Skeleton sk = model_->rig().joints(fk);
        for (auto [a, b] : {std::pair{Joint::left_knee, Joint::right_knee}, std::pair{Joint::left_foot, Joint::right_foot}}) {
          Skeleton target = sk;
          std::swap(target[a], target[b]);
          std::array<bool, part_count> legs{};
          for (std::size_t s = 0; s < 4; ++s) legs[model_->rig().leg_part(s)] = true;
          JointFitOptions jo = opt_.init;
          jo.estimate_scale = false;
          const auto fit = fit_joints(*model_, target, pose, jo, legs);
          if (!fit) continue;
          int it = 0;
          Pose cand = solve(energy, fit->pose, std::max(5, opt_.max_iterations / 2), it);
          if (opt_.joint_limits) cand = model_->rig().limits().clamp(cand);
          clamp_scale(cand);
          const double c = leg_collision(*model_, model_->tree().forward(cand), opt_.collision_gamma);
          // legs that really cross (one knee over the other) collide too: a
          // swap must clearly untangle them and explain the points as well
          // as the pose it replaces, else the crossing was real
          const double e = energy.value(cand);
          if (c < 0.5 * best_c && e <= opt_.swap_energy_ratio * best_e) best = cand, best_c = c, best_e = e, res.legs_swapped = true;
        }
        pose = best;
        res.collision = best_c;
      }
    }

    res.energy = energy.value(pose);
    res.stats = energy.stats();
    res.overlap = opt_.failure_detection ? overlap(pose, obs) : 1.0;
    res.skeleton = skeleton(pose);
    for (std::size_t j = 0; j < kJointCount; ++j)
      if (!res.visible[model_->rig().anchor(Joint(j)).part]) res.skeleton.confidence[j] = 0.5f;
    const auto n = double(obs.points.cols());
    const bool explains = !(n > 0) || double(res.stats.inliers) >= opt_.min_explained_fraction * n;
    if (!explains || (opt_.failure_detection && res.overlap < opt_.overlap_threshold)) {
      res.status = TrackStatus::lost;
      pose_ = pose;  // kept, so a caller without a skeleton source may go on from it
      return res;
    }
    velocity_ = pose.translation - pose_->translation;
    if (velocity_.norm() > 0.2) velocity_.setZero();  // a jump is not a velocity
    pose_ = pose;
    if (eo.optimise_scale) {
      ++scale_frames_;
      scale_ += (pose.scale - scale_) / double(scale_frames_);
    }
    res.status = TrackStatus::tracking;
    return res;
  }

  void clamp_scale(Pose& p) const {
    if (learning_scale()) p.scale = std::clamp(p.scale, opt_.init.min_scale, opt_.init.max_scale);
  }

  Pose solve(const ArticulatedEnergy<B>& energy, const Pose& start, int iterations, int& used) const {
    optim::BfgsOptions<double> bo;
    bo.max_iterations = iterations;
    bo.gradient_tolerance = 1e-9;
    bo.value_tolerance = 1e-6;
    bo.first_step_length = 0.02;
    bo.max_step_length = opt_.max_step;
    const optim::Bfgs<double, Pose::tangent_dim> solver(bo);
    const auto r = solver.minimize(energy, start, [](const Pose& p, const Tangent& d) { return p.retract(d); });
    used = r.iterations;
    return r.x;
  }

  const Model* model_;
  TrackerOptions opt_;
  std::optional<Pose> pose_;
  double scale_ = 1.0;
  int scale_frames_ = 0;  // tracked frames behind scale_ (optimise_scale)
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();
  std::vector<float> ones_;
  mutable PosedBody posed_;
  mutable render::RasterTarget raster_;
};

}  // namespace hamon::track
