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

}  // namespace hamon::detect
