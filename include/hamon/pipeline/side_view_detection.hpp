#pragma once
/// \file
/// The camera chain of `camera_detection()` with LINEMOD templates for the
/// views the geometric head-and-shoulders test cannot judge (seed 3.4, 3.7;
/// OpenCV, through `detect/linemod_verifier.hpp`).
///
/// Seen from the side, a person's shoulders are barely wider than the head
/// across the line of sight, so the geometric test rejects everyone walking
/// across the view. In eval-pipeline that was the largest part of the
/// frames in which the user was in view but nobody was found: the motion
/// blob and the single-image segment were the user, and both failed only
/// the widening test. `detect::GeometricOrSideView` keeps the geometric
/// verdict where it is sure (shoulders at least `sure_widening` times the
/// head) and asks the templates, rendered at 16 body yaws, everywhere else.
/// Here it checks the motion blobs as well as the single-image candidates.
#include "hamon/detect/head_verifier.hpp"
#include "hamon/detect/linemod_verifier.hpp"
#include "hamon/detect/motion_background.hpp"
#include "hamon/detect/single_image_detector.hpp"
#include "hamon/pipeline/detection_loop.hpp"

namespace hamon::pipeline {

/// The head test of side_view_camera_detection(): geometric where sure, the
/// templates otherwise.
using SideViewVerifier = detect::GeometricOrSideView<detect::LinemodVerifier>;

/// The detection loop type side_view_camera_detection() returns.
using SideViewDetectionLoop = CameraDetectionLoop<SideViewVerifier>;

/// The template match options for the side-view role: the looser similarity
/// and silhouette thresholds that eval-detect uses with the geometric test
/// (head and shoulder sizes are still required by GeometricOrSideView).
[[nodiscard]] inline detect::LinemodMatchOptions side_view_match_options() {
  detect::LinemodMatchOptions m;
  m.threshold = 80.0f;
  m.min_iou = 0.4f;
  return m;
}

/// camera_detection() with `templates` deciding the side views, for the
/// single-image detector and for the motion blobs. `templates` is copied
/// (copies share the trained set); its match options are used as they are
/// (side_view_match_options() for the values eval-detect measured).
/// `head_border_px` is camera_detection()'s border rule (0: whole people
/// only); `sure_widening` is GeometricOrSideView's (>= the geometric
/// test's min_widening).
[[nodiscard]] inline SideViewDetectionLoop side_view_camera_detection(const detect::LinemodVerifier& templates,
                                                                      DetectionLoopOptions opt = {}, int head_border_px = 0,
                                                                      float sure_widening = 1.5f) {
  const auto single = detail::camera_single_options(head_border_px, "side_view_camera_detection");
  if (templates.size() == 0) throw ConfigError("side_view_camera_detection: templates", "a built or loaded LinemodVerifier");
  if (!(sure_widening >= single.verification.min_widening))
    throw ConfigError("side_view_camera_detection: sure_widening",
                      ">= the geometric test's min_widening (" + std::to_string(single.verification.min_widening) + ")");
  return camera_only_detection(opt, single, SideViewVerifier{single.verification, templates, sure_widening});
}

/// The side-view templates from the cache at `path` with side_view_match_options(),
/// rendered, trained and written there first when the file is missing,
/// damaged or stale (detect::LinemodVerifier::load_or_build, default
/// template set).
[[nodiscard]] inline detect::LinemodVerifier side_view_templates(const std::filesystem::path& path, const Progress& progress = {},
                                                                 bool* rebuilt = nullptr) {
  return detect::LinemodVerifier::load_or_build(path, {}, side_view_match_options(), progress, rebuilt);
}

}  // namespace hamon::pipeline
