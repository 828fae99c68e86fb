#pragma once
/// \file
/// A detected person: the result type every detector in `detect` returns.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "hamon/core/image.hpp"
#include "hamon/detect/human_blob.hpp"

namespace hamon::detect {

/// Which method found a person (seed 3.7 order).
enum class DetectionMethod { motion, map, single_image };

inline const char* to_string(DetectionMethod m) {
  switch (m) {
    case DetectionMethod::motion: return "motion";
    case DetectionMethod::map: return "map";
    case DetectionMethod::single_image: return "single_image";
  }
  return "?";
}

struct PersonDetection {
  Mask mask;                       ///< silhouette, 255 inside
  BlobGeometry geometry;           ///< ground-frame measurements
  BlobKind kind = BlobKind::upright;
  Eigen::Vector3f head_camera = Eigen::Vector3f::Zero();
  DetectionMethod method = DetectionMethod::single_image;
  float score = 0;                 ///< method-specific confidence in [0, 1]
  [[nodiscard]] bool fallen() const { return kind == BlobKind::lying; }
};

/// Status of a detector call that may legitimately find nothing.
enum class DetectStatus {
  ok,              ///< ran; `people` may still be empty
  no_depth,        ///< the frame has (almost) no depth readings
  warming_up,      ///< motion removal needs a previous frame
  camera_moving,   ///< most of the image changed: motion removal aborted (3.2)
  no_background,   ///< map removal: the map shows nothing in this view
  alignment_failed ///< map removal: ICP did not converge
};

inline const char* to_string(DetectStatus s) {
  switch (s) {
    case DetectStatus::ok: return "ok";
    case DetectStatus::no_depth: return "no_depth";
    case DetectStatus::warming_up: return "warming_up";
    case DetectStatus::camera_moving: return "camera_moving";
    case DetectStatus::no_background: return "no_background";
    case DetectStatus::alignment_failed: return "alignment_failed";
  }
  return "?";
}

struct DetectResult {
  DetectStatus status = DetectStatus::ok;
  std::vector<PersonDetection> people;
  [[nodiscard]] bool found() const { return status == DetectStatus::ok && !people.empty(); }
};

/// Intersection over union of two masks' foregrounds (0 when both are empty).
/// Masks of different sizes do not overlap: 0.
[[nodiscard]] inline float mask_iou(MaskView a, MaskView b) {
  if (a.width() != b.width() || a.height() != b.height()) return 0.f;
  std::size_t inter = 0, uni = 0;
  for (int v = 0; v < a.height(); ++v) {
    const auto* ra = a.row(v);
    const auto* rb = b.row(v);
    for (int u = 0; u < a.width(); ++u) {
      const bool x = ra[u] != 0, y = rb[u] != 0;
      inter += x && y;
      uni += x || y;
    }
  }
  return uni ? float(double(inter) / double(uni)) : 0.f;
}

/// Replaces each person of `r` by the person of `better` whose mask overlaps
/// it most, when that overlap (mask_iou) is at least `min_iou`; a person of
/// `better` replaces at most one. People without such a partner stay as
/// they are. For two detectors that see the same people with masks of
/// different quality (motion removal finds, map removal segments: the
/// detection loop's DetectionLoopOptions::map_mask_min_iou). Returns how many
/// were replaced; none when `better` found nobody.
inline int adopt_overlapping(DetectResult& r, const DetectResult& better, float min_iou) {
  if (!better.found() || r.people.empty()) return 0;
  std::vector<bool> used(better.people.size(), false);
  int replaced = 0;
  for (auto& p : r.people) {
    int best = -1;
    float best_iou = min_iou;
    for (std::size_t k = 0; k < better.people.size(); ++k) {
      if (used[k]) continue;
      const float o = mask_iou(p.mask.view(), better.people[k].mask.view());
      if (o >= best_iou && o > 0) best_iou = o, best = int(k);
    }
    if (best < 0) continue;
    used[std::size_t(best)] = true;
    p = better.people[std::size_t(best)];
    ++replaced;
  }
  return replaced;
}

}  // namespace hamon::detect
