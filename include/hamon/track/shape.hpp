#pragma once
/// \file
/// Body shape from the first frames (seed 5.3.1.1, Figure 8: the global
/// scale g and the width s that customise the template to a user).
///
/// - g comes from the initial skeleton: the joint fit of the initialisation
///   (JointFitOptions::estimate_scale) scales the template's bones to the
///   skeleton's.
/// - s changes the geometry the SDFs are built from, so it is chosen among
///   candidates: for each, a model is built (coarse 1 cm SDFs, a fraction of
///   a second), initialised from the skeleton and run over the first frames;
///   the width whose tracked template explains the frames best (least mean
///   energy: data term plus reciprocal term, so too thin leaves points
///   outside the parts and too wide leaves samples outside the silhouette)
///   wins. The user's model is then built once at full resolution.
#include <filesystem>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "hamon/track/tracker.hpp"

namespace hamon::track {

/// Outcome of estimate_shape.
struct ShapeEstimate {
  double width = 0;   ///< s of the best candidate
  double scale = 1;   ///< g fitted to the skeleton with that width
  std::vector<std::pair<double, double>> scores;  ///< (s, mean energy) per candidate; +inf when it could not track
};

/// Options of estimate_shape.
struct ShapeOptions {
  std::vector<double> widths = {-0.1, 0.0, 0.1, 0.2, 0.3, 0.4};  ///< candidate s, each in (-0.9, 5)
  ModelOptions model = [] {
    ModelOptions m;
    m.sdf.voxel_size = 0.01;
    m.sdf.padding = 0.05;
    return m;
  }();
  TrackerOptions tracker = [] {
    TrackerOptions t;
    t.init.estimate_scale = true;
    t.failure_detection = false;  // every candidate runs over the same frames
    return t;
  }();
  void validate() const {
    if (widths.empty()) throw ConfigError("ShapeOptions::widths", "at least one candidate width");
    model.validate();
    tracker.validate();
  }
};

/// Chooses the width s and scale g of body `b` for the person seen in
/// `frames` (the first few frames of a track, in order), starting from
/// `skeleton` (camera frame, of the first frame). Throws InputError when no
/// candidate can be initialised from the skeleton or no frame is usable.
template <class B>
[[nodiscard]] ShapeEstimate estimate_shape(const B& b, std::span<const Observation> frames, const Skeleton& skeleton,
                                           const ShapeOptions& opt = {}) {
  opt.validate();
  ShapeEstimate out;
  double best = std::numeric_limits<double>::infinity();
  for (double s : opt.widths) {
    auto rig = std::make_shared<const body::BodyRig<B>>(b, body::RigOptions{float(s)});
    const TrackerModel<B> model(rig, opt.model);
    Tracker<B> tr(model, opt.tracker);
    double score = std::numeric_limits<double>::infinity();
    if (tr.initialise(skeleton)) {
      const double g = tr.scale();
      double sum = 0;
      int n = 0;
      for (const auto& f : frames) {
        const auto r = tr.track(f);
        if (r.ok()) sum += r.energy, ++n;
      }
      if (n > 0) {
        score = sum / n;
        if (score < best) best = score, out.width = s, out.scale = g;
      }
    }
    out.scores.emplace_back(s, score);
  }
  if (!(best < std::numeric_limits<double>::infinity()))
    throw InputError("estimate_shape: no candidate width could track the frames (too few joints or no usable frame)");
  return out;
}

/// A person's own body for the tracker: the width and size measured by
/// estimate_shape and the model built at that width (pipeline::TrackingLoop
/// tracks an identified person with theirs, see TrackingLoop::set_body).
template <class B>
struct PersonBody {
  double width = 0;       ///< s
  ScaleEstimate size;     ///< g, and how many tracked frames it counts as
  std::shared_ptr<const TrackerModel<B>> model;
};

/// Options of measure_person.
struct PersonBodyOptions {
  /// Candidate widths, 0.05 apart: on the enrolment frame of each of
  /// eval-pipeline's six users (one standing view, the forest's skeleton)
  /// they gave s within 0.05 of the truth (docs/track.md).
  ShapeOptions shape = [] {
    ShapeOptions o;
    o.widths = {-0.1, -0.05, 0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3};
    return o;
  }();
  ModelOptions model;                  ///< the person's model (the tracker's resolution)
  std::filesystem::path sdf_cache;     ///< folder for its grids (TrackerModel's sdf_cache); empty: build every time
  /// The measured g counts as this many tracked frames of
  /// TrackerOptions::scale_learning_frames: at that count or more g is fixed,
  /// below it the tracker goes on learning g from the measured value. 10:
  /// eval-pipeline's 12 scenes tracked 85.9 % of the user's frames within
  /// 0.1 m, against 84.4 % with 1 and 83.2 % with 30 (fixed; docs/pipeline.md).
  int scale_frames = 10;
  void validate() const {
    shape.validate();
    model.validate();
    if (scale_frames < 1) throw ConfigError("PersonBodyOptions::scale_frames", ">= 1 (the measured g must count)");
  }
};

/// Measures the person seen in `frames` (one is enough: a standing view at
/// enrolment) from `skeleton` (camera frame, of the first frame), and builds
/// their model. Throws InputError as estimate_shape does.
template <class B>
[[nodiscard]] PersonBody<B> measure_person(const B& b, std::span<const Observation> frames, const Skeleton& skeleton,
                                           const PersonBodyOptions& opt = {}) {
  opt.validate();
  const ShapeEstimate est = estimate_shape(b, frames, skeleton, opt.shape);
  PersonBody<B> out;
  out.width = est.width;
  out.size = {est.scale, opt.scale_frames};
  auto rig = std::make_shared<const body::BodyRig<B>>(b, body::RigOptions{float(est.width)});
  out.model = std::make_shared<const TrackerModel<B>>(std::move(rig), opt.model, opt.sdf_cache);
  return out;
}

}  // namespace hamon::track
