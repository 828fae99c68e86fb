#pragma once
/// \file
/// The body orientation estimator of seed 3.5 (forest/body_parts.hpp,
/// forest/orientation.hpp) as the orientation step of `DetectionLoop`
/// (seed 3.7: the detection publishes the person's mask and a rough
/// orientation, which the pose tracker's initialisation needs).
///
/// ```cpp
/// const auto clf = hamon::forest::BodyPartClassifier::load("models/body_parts.hbp");
/// hamon::pipeline::DetectionLoop<LegPipeline, detect::MotionBackgroundRemoval, NoMapRemoval,
///                                detect::SingleImageDetector, hamon::pipeline::ForestOrientation>
///     loop(legs, {}, {}, {}, {}, hamon::pipeline::ForestOrientation(clf));
/// ```
#include <cmath>
#include <numbers>
#include <optional>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/detect/person.hpp"
#include "hamon/forest/body_parts.hpp"
#include "hamon/pipeline/forest_input.hpp"

namespace hamon::pipeline {

/// Options of ForestOrientation (validated once).
struct ForestOrientationOptions {
  /// Image width the model was trained at (hamon-train-parts: QVGA). The
  /// depth features' offsets are in pixel·metres, so a frame an integer
  /// multiple of this wide is subsampled to it (forest_input()) before the
  /// forests run.
  int model_width = 320;
  /// Estimates whose confidence (share of the votes in the peak window) is
  /// below this are not published.
  float min_confidence = 0.f;
  void validate() const {
    if (model_width < 16) throw ConfigError("ForestOrientationOptions::model_width", ">= 16 pixels");
    if (!(min_confidence >= 0 && min_confidence <= 1)) throw ConfigError("ForestOrientationOptions::min_confidence", "in [0, 1]");
  }
};

/// `(depth, K, person) -> optional<float>`: the person's orientation in
/// radians, 0 = facing the camera, positive = turned to the person's left
/// (forest/orientation.hpp), or nothing when the estimate is not valid (too
/// few person pixels with depth) or below `min_confidence`.
class ForestOrientation {
 public:
  /// `classifier` is held by reference (the model is large) and must
  /// outlive this object; it needs an orientation forest.
  explicit ForestOrientation(const forest::BodyPartClassifier& classifier, ForestOrientationOptions opt = {})
      : clf_(&classifier), opt_((opt.validate(), opt)) {
    if (!classifier.has_orientation()) throw ConfigError("ForestOrientation classifier", "a model with an orientation forest");
  }

  /// A temporary classifier would dangle.
  ForestOrientation(forest::BodyPartClassifier&&, ForestOrientationOptions = {}) = delete;

  [[nodiscard]] std::optional<float> operator()(DepthViewMm depth, const Intrinsics& K, const detect::PersonDetection& person) const {
    if (person.mask.width() != depth.width() || person.mask.height() != depth.height())
      throw InputError("ForestOrientation: person mask " + std::to_string(person.mask.width()) + "x" + std::to_string(person.mask.height()) +
                       " differs from depth " + std::to_string(depth.width()) + "x" + std::to_string(depth.height()));
    if (K.width != depth.width() || K.height != depth.height())
      throw InputError("ForestOrientation: intrinsics " + std::to_string(K.width) + "x" + std::to_string(K.height) + " differ from depth");
    const auto small = forest_input(depth, person.mask.view(), K, opt_.model_width);
    const auto in = forest_view(small, depth, person.mask.view(), K);
    const forest::OrientationEstimate e = clf_->estimate_orientation(in.depth, in.mask);
    if (!e.valid || e.confidence < opt_.min_confidence) return std::nullopt;
    return float(double(e.orientation_deg) * std::numbers::pi / 180.0);
  }

 private:
  const forest::BodyPartClassifier* clf_;
  ForestOrientationOptions opt_;
};

}  // namespace hamon::pipeline
