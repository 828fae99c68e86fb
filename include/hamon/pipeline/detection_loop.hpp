#pragma once
/// \file
/// The integrated human detection loop of seed 3.7: the laser leg tracker
/// runs on every scan; a person who stays within a small area for a while
/// (seed: 15 s) becomes the camera's target; then, on the depth frames, the
/// motion-based background removal (3.2), and when it finds nobody the
/// map-based removal (3.3) and the single-image detector (3.4), in that
/// order; the mask (and, when an orientation estimator is plugged in, the
/// body orientation) of the first method that succeeds is published.
///
/// Composition is compile-time: every component is a template parameter
/// with a default from `hamon::detect` (no virtual calls), so a user swaps
/// the leg detector, the background removals, the single-image detector or
/// the orientation estimator (e.g. the forest orientation estimator of
/// seed 5.2) for their own types. Bad input (an invalid scan, an empty or
/// depth-less frame, a non-finite pose or time stamp) gives a status in the
/// per-call output, never an exception; `run()` ends with a status when the
/// source ends.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/core/pose.hpp"
#include "hamon/detect/fallen_person.hpp"
#include "hamon/detect/ground_plane.hpp"
#include "hamon/detect/head_verifier.hpp"
#include "hamon/detect/leg_detector.hpp"
#include "hamon/detect/leg_scan.hpp"
#include "hamon/detect/leg_tracker.hpp"
#include "hamon/detect/map_background.hpp"
#include "hamon/detect/motion_background.hpp"
#include "hamon/detect/person.hpp"
#include "hamon/detect/single_image_detector.hpp"

namespace hamon::pipeline {

/// The seed's leg detector as one callable: segmentation, forest
/// probabilities and post-processing (probability, age, optional obstacle
/// map, and the partner leg when `LegFilterOptions::require_partner` is set)
/// of one scan. Stateful (the age filter).
class LegPipeline {
 public:
  explicit LegPipeline(detect::LegClassifier classifier, detect::LegFilterOptions filter = {},
                       detect::SegmentOptions segment = {})
      : clf_(std::move(classifier)), filter_(filter), seg_(segment) {}
  /// Leg detections of `scan`, in the scan's frame (metres).
  std::vector<detect::LegDetection> operator()(const detect::Scan2D& scan) {
    auto r = detect::detect_leg_candidates(scan, clf_, seg_);
    return filter_.update(std::move(r.candidates), scan.stamp_s, map_, map_T_scan_);
  }
  /// Drops legs on obstacles of `map` (scan pose `map_T_scan` in the map); nullptr switches it off.
  void set_obstacle_map(const detect::ObstacleMap* map, detect::Pose2D map_T_scan = {}) {
    map_ = map;
    map_T_scan_ = map_T_scan;
  }
  void reset() { filter_.reset(); }

 private:
  detect::LegClassifier clf_;
  detect::LegFilter filter_;
  detect::SegmentOptions seg_;
  const detect::ObstacleMap* map_ = nullptr;
  detect::Pose2D map_T_scan_;
};

/// No map-based removal (no 3D map of the room): the step reports `no_background`.
struct NoMapRemoval {
  [[nodiscard]] detect::DetectResult operator()(DepthViewMm, const Intrinsics&, const Transformf&) const {
    return {detect::DetectStatus::no_background, {}};
  }
};

/// No orientation estimator: the published orientation stays empty.
struct NoOrientation {
  [[nodiscard]] std::optional<float> operator()(DepthViewMm, const Intrinsics&, const detect::PersonDetection&) const {
    return std::nullopt;
  }
};

/// Leg detector: `std::vector<LegDetection> operator()(const Scan2D&)` (legs in the scan's frame).
template <class T>
concept LegDetectorFor = requires(T& t, const detect::Scan2D& s) {
  { t(s) } -> std::convertible_to<std::vector<detect::LegDetection>>;
};
/// Motion removal: a stream processor `update(depth, K, ground) -> DetectResult`.
template <class T>
concept MotionRemovalFor = requires(T& t, DepthViewMm d, const Intrinsics& K, const detect::GroundPlane& g) {
  { t.update(d, K, g) } -> std::convertible_to<detect::DetectResult>;
};
/// Map removal: `(depth, K, world_T_camera)` giving a DetectResult or an output with `.result`.
template <class T>
concept MapRemovalFor = requires(const T& t, DepthViewMm d, const Intrinsics& K, const Transformf& p) {
  t(d, K, p);
};
/// Single-image detector: `(depth, K, ground) -> DetectResult`.
template <class T>
concept SingleImageFor = requires(const T& t, DepthViewMm d, const Intrinsics& K, const detect::GroundPlane& g) {
  { t(d, K, g) } -> std::convertible_to<detect::DetectResult>;
};
/// Orientation estimator: `(depth, K, detection) -> optional<float>` (yaw, radians).
template <class T>
concept OrientationFor = requires(const T& t, DepthViewMm d, const Intrinsics& K, const detect::PersonDetection& p) {
  { t(d, K, p) } -> std::convertible_to<std::optional<float>>;
};

/// True when `mask` has a pixel within `px` of the left or right image
/// border (and of the top or bottom one too with `top_and_bottom`): the
/// person may be cut by the border. Always false for px <= 0.
[[nodiscard]] inline bool mask_near_border(MaskView mask, int px, bool top_and_bottom = false) {
  const int W = mask.width(), H = mask.height();
  if (px <= 0 || W <= 0 || H <= 0) return false;
  const int b = std::min(px, W);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < b; ++u)
      if (mask(u, v) || mask(W - 1 - u, v)) return true;
  if (top_and_bottom)
    for (int v = 0; v < std::min(px, H); ++v)
      for (int u = 0; u < W; ++u)
        if (mask(u, v) || mask(u, H - 1 - v)) return true;
  return false;
}

/// Options of DetectionLoop.
struct DetectionLoopOptions {
  detect::PeopleTrackerOptions tracker;
  double dwell_s = 15.0;         ///< a track staying this long (seconds) within dwell_radius_m becomes a target (seed: 15 s)
  double dwell_radius_m = 0.5;   ///< radius (metres) of the "limited area" around where the track settled
  /// Run the camera detectors only while there is a laser target (seed
  /// 3.7). False: on every frame (image-only input, no laser).
  bool camera_needs_target = true;
  /// Motion blobs must look like a person (head and shoulders from above by
  /// the loop's MotionVerifier, or the lying-body shape): moved furniture and
  /// shadows move too.
  bool verify_motion = true;
  /// A camera detection is the target when its head lies within this
  /// distance (metres, on the floor) of the target track; farther ones are
  /// published as other people. 0: no check.
  double target_match_m = 1.0;
  /// A camera candidate with a mask pixel this near the left or right image
  /// border is cut by it (the detectors' border rule,
  /// detect::HeadShoulderOptions::border_px, lets such people through). A
  /// method whose candidates are all cut does not end the chain: a later
  /// method's whole person is published instead, and the cut one only when
  /// no method finds a whole person. Within a method, without a laser
  /// target, the first whole candidate goes first. 0: no preference (the
  /// first method that finds anyone wins).
  int cut_border_px = 2;
  /// When motion removal finds people, the map-based removal runs on the
  /// same frame too, and a map person whose mask overlaps a motion person's
  /// by at least this IoU is published in its place (detect::adopt_overlapping).
  /// Motion removal finds a moving person cheaply, but its mask is cut from
  /// a frame difference; the map's is cut against the rendered room, and is
  /// better (eval-detect, walking people: mask accuracy 80 % for motion
  /// against 88 % for the map). A frame where motion finds someone then
  /// costs one map call, as every frame where it finds nobody already does.
  /// Motion people the map does not see stay as they are. 0: off (the seed's
  /// chain: the first method that finds someone gives the mask). Nothing
  /// runs for a loop without a map (NoMapRemoval).
  double map_mask_min_iou = 0.3;
  void validate() const {
    tracker.validate();
    if (!(dwell_s >= 0 && std::isfinite(dwell_s))) throw ConfigError("DetectionLoopOptions::dwell_s", "finite seconds >= 0");
    if (!(dwell_radius_m > 0)) throw ConfigError("DetectionLoopOptions::dwell_radius_m", "positive metres");
    if (!(target_match_m >= 0)) throw ConfigError("DetectionLoopOptions::target_match_m", "metres >= 0");
    if (cut_border_px < 0) throw ConfigError("DetectionLoopOptions::cut_border_px", ">= 0 pixels (0 = off)");
    if (!(map_mask_min_iou >= 0 && map_mask_min_iou <= 1)) throw ConfigError("DetectionLoopOptions::map_mask_min_iou", "in [0, 1] (0 = off)");
  }
};

/// One laser scan: the (merged) scan and its pose in the world (tracking) frame.
struct LaserInput {
  detect::Scan2D scan;
  detect::Pose2D world_T_laser;  ///< robot pose times the scanner's mounting, metres and radians
};

/// One depth frame with the camera's pose in the world frame (floor z = 0).
struct CameraInput {
  DepthViewMm depth_mm;
  Intrinsics intrinsics;
  Transformf world_T_camera;  ///< from localisation; the map removal corrects its drift
  double timestamp_s = 0;
};

/// What one call consumes: a scan, a frame, or both (sensors are not synchronised).
struct DetectionInput {
  std::optional<LaserInput> laser;
  std::optional<CameraInput> camera;
};

/// Outcome of one call.
enum class DetectionStatus {
  detected,       ///< the camera found a person (see `method`)
  tracking,       ///< laser only: tracks updated (no frame in this call)
  no_target,      ///< a frame came, but no track has dwelt long enough: camera detectors not run
  not_found,      ///< the camera detectors ran and no method found a person
  no_input,       ///< neither a scan nor a frame
  bad_scan,       ///< the scan is invalid (see `message`); tracks were not updated
  bad_frame,      ///< the frame is empty, without depth, or its pose/time is not finite (see `message`)
  end_of_input,   ///< run(): the source ended
};

[[nodiscard]] inline const char* to_string(DetectionStatus s) noexcept {
  switch (s) {
    case DetectionStatus::detected: return "detected";
    case DetectionStatus::tracking: return "tracking";
    case DetectionStatus::no_target: return "no_target";
    case DetectionStatus::not_found: return "not_found";
    case DetectionStatus::no_input: return "no_input";
    case DetectionStatus::bad_scan: return "bad_scan";
    case DetectionStatus::bad_frame: return "bad_frame";
    case DetectionStatus::end_of_input: return "end_of_input";
  }
  return "?";
}

/// A laser track that has dwelt in one place.
struct CameraTarget {
  int track_id = -1;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< world frame, metres
  double dwell_s = 0;                                   ///< how long it has stayed within the radius, seconds
};

/// The output of one call.
struct DetectionOutput {
  DetectionStatus status = DetectionStatus::no_input;
  std::string message;                         ///< why, for bad_scan / bad_frame
  std::vector<detect::PersonTrack> tracks;     ///< confirmed laser tracks (world frame), after this scan
  std::vector<CameraTarget> targets;           ///< tracks that have dwelt long enough, longest first
  // Camera result (status detected):
  std::optional<detect::PersonDetection> person;  ///< the published person (the target's when matched)
  std::vector<detect::PersonDetection> others;    ///< other people the same method found
  std::optional<float> orientation_rad;          ///< body yaw of `person` from the orientation estimator
  bool on_target = false;                        ///< `person` is within target_match_m of the first target
  /// Status of each method tried on this frame, in order (motion, map, single image).
  std::vector<std::pair<detect::DetectionMethod, detect::DetectStatus>> tried;
  [[nodiscard]] bool found() const noexcept { return status == DetectionStatus::detected; }
};

/// The detection loop of seed 3.7 over its components. `MotionVerifier`
/// checks the upright motion blobs (when DetectionLoopOptions::verify_motion)
/// with the blob's highest point as the head: the geometric head-and-shoulders
/// test by default, `detect::LinemodVerifier` or `detect::AllOf<...>` for the
/// template check (linemod_verifier.hpp, OpenCV).
template <LegDetectorFor Legs = LegPipeline, MotionRemovalFor Motion = detect::MotionBackgroundRemoval,
          MapRemovalFor Map = NoMapRemoval, SingleImageFor Single = detect::SingleImageDetector,
          OrientationFor Orientation = NoOrientation, detect::HeadVerifierFor MotionVerifier = detect::GeometricHeadVerifier>
class DetectionLoop {
 public:
  DetectionLoop(Legs legs, DetectionLoopOptions opt = {}, Motion motion = Motion(), Map map = Map(), Single single = Single(),
                Orientation orientation = Orientation(), MotionVerifier motion_verifier = MotionVerifier())
      : opt_((opt.validate(), opt)),
        legs_(std::move(legs)),
        tracker_(opt_.tracker),
        motion_(std::move(motion)),
        map_(std::move(map)),
        single_(std::move(single)),
        orientation_(std::move(orientation)),
        motion_verifier_(std::move(motion_verifier)) {}

  /// Consumes one scan and/or one frame (the scan first).
  DetectionOutput operator()(const DetectionInput& in) {
    DetectionOutput out;
    if (!in.laser && !in.camera) return out;
    if (in.laser) {
      if (!laser_step(*in.laser, out)) return out;
      out.status = DetectionStatus::tracking;
    }
    out.tracks = tracks_;
    out.targets = targets();
    if (in.camera) camera_step(*in.camera, out);
    return out;
  }

  /// Runs over a source `next()` returning `std::optional<DetectionInput>`
  /// (empty at the end), calling `sink(const DetectionOutput&)` per input.
  /// Returns the number of inputs consumed; the source's end is reported to
  /// the sink as a last output with status end_of_input. Bad inputs do not
  /// stop the run: they reach the sink with their status.
  template <class Source, class Sink>
  std::size_t run(Source&& next, Sink&& sink) {
    std::size_t n = 0;
    while (auto in = next()) {
      sink(static_cast<const DetectionOutput&>((*this)(*in)));
      ++n;
    }
    DetectionOutput end;
    end.status = DetectionStatus::end_of_input;
    end.tracks = tracks_;
    end.targets = targets();
    sink(static_cast<const DetectionOutput&>(end));
    return n;
  }

  /// Tracks that have dwelt long enough, longest first.
  [[nodiscard]] std::vector<CameraTarget> targets() const {
    std::vector<CameraTarget> out;
    for (const auto& tr : tracks_) {
      const auto it = dwell_.find(tr.id);
      if (it == dwell_.end()) continue;
      const double d = time_s_ - it->second.since_s;
      if (d >= opt_.dwell_s) out.push_back({tr.id, tr.position(), d});
    }
    std::sort(out.begin(), out.end(), [](const CameraTarget& a, const CameraTarget& b) { return a.dwell_s > b.dwell_s; });
    return out;
  }

  [[nodiscard]] const DetectionLoopOptions& options() const noexcept { return opt_; }
  Legs& legs() noexcept { return legs_; }
  Motion& motion() noexcept { return motion_; }
  const Map& map() const noexcept { return map_; }
  const Single& single_image() const noexcept { return single_; }
  const Orientation& orientation() const noexcept { return orientation_; }
  const MotionVerifier& motion_verifier() const noexcept { return motion_verifier_; }

 private:
  struct Dwell {
    Eigen::Vector2d anchor;
    double since_s = 0;
  };

  bool laser_step(const LaserInput& l, DetectionOutput& out) {
    try {
      l.scan.validate();
      if (!std::isfinite(l.scan.stamp_s)) throw InputError("scan: time stamp is not finite");
      if (!std::isfinite(l.world_T_laser.x) || !std::isfinite(l.world_T_laser.y) || !std::isfinite(l.world_T_laser.yaw))
        throw InputError("scan: pose world_T_laser is not finite");
      if (has_time_ && l.scan.stamp_s < time_s_) throw InputError("scan: time went backwards");
      auto legs = legs_(l.scan);
      for (auto& g : legs) g.position = l.world_T_laser * g.position;  // track in the world frame
      tracks_ = tracker_.update(l.scan.stamp_s, legs);
    } catch (const InputError& e) {
      out.status = DetectionStatus::bad_scan;
      out.message = e.what();
      out.tracks = tracks_;
      out.targets = targets();
      return false;
    }
    time_s_ = l.scan.stamp_s;
    has_time_ = true;
    // Dwelling: the anchor follows a track that leaves its radius.
    std::map<int, Dwell> next;
    for (const auto& tr : tracks_) {
      auto it = dwell_.find(tr.id);
      Dwell d = it == dwell_.end() ? Dwell{tr.position(), time_s_} : it->second;
      if ((tr.position() - d.anchor).norm() > opt_.dwell_radius_m) d = {tr.position(), time_s_};
      next[tr.id] = d;
    }
    dwell_ = std::move(next);
    return true;
  }

  void camera_step(const CameraInput& c, DetectionOutput& out) {
    const auto bad = [&](std::string why) {
      out.status = DetectionStatus::bad_frame;
      out.message = std::move(why);
    };
    if (c.depth_mm.empty()) return bad("frame: empty depth image");
    if (c.intrinsics.width != c.depth_mm.width() || c.intrinsics.height != c.depth_mm.height())
      return bad("frame: intrinsics are " + std::to_string(c.intrinsics.width) + "x" + std::to_string(c.intrinsics.height) +
                 " but the depth image is " + std::to_string(c.depth_mm.width()) + "x" + std::to_string(c.depth_mm.height()));
    if (!std::isfinite(c.timestamp_s)) return bad("frame: time stamp is not finite");
    if (!c.world_T_camera.translation.allFinite() || !c.world_T_camera.rotation.coeffs().allFinite())
      return bad("frame: camera pose is not finite");
    if (count_valid_depth(c.depth_mm) < c.depth_mm.size() / 50) return bad("frame: (almost) no depth readings");
    const auto ground = detect::GroundPlane::from_world_pose(c.world_T_camera);
    // Motion removal learns its background from every frame, target or not.
    detect::DetectResult motion = motion_.update(c.depth_mm, c.intrinsics, ground);
    if (opt_.camera_needs_target && out.targets.empty()) {
      out.status = DetectionStatus::no_target;
      return;
    }
    if (opt_.verify_motion)
      std::erase_if(motion.people, [&](const detect::PersonDetection& p) {
        if (p.kind == detect::BlobKind::lying)
          return !detect::fallen_shape(c.depth_mm, c.intrinsics, p.mask.view(), ground).ok;
        return !detect::verify_blob_with(motion_verifier_, c.depth_mm, c.intrinsics, ground, p.mask.view()).ok;
      });
    out.tried.emplace_back(detect::DetectionMethod::motion, motion.status);
    std::optional<detect::DetectResult> map;  // run at most once per frame
    const auto run_map = [&]() -> detect::DetectResult& {
      if (!map) {
        map = as_result(map_(c.depth_mm, c.intrinsics, c.world_T_camera));
        out.tried.emplace_back(detect::DetectionMethod::map, map->status);
      }
      return *map;
    };
    if constexpr (!std::is_same_v<Map, NoMapRemoval>)
      if (opt_.map_mask_min_iou > 0 && motion.found()) detect::adopt_overlapping(motion, run_map(), float(opt_.map_mask_min_iou));
    std::optional<detect::DetectResult> cut;  // the first result whose people are all cut by the border
    const auto offer = [&](detect::DetectResult r) {
      if (!r.found()) return false;
      if (std::none_of(r.people.begin(), r.people.end(), [&](const auto& p) { return !cut_by_border(p); })) {
        if (!cut) cut = std::move(r);
        return false;
      }
      return publish(std::move(r), c, out);
    };
    if (offer(std::move(motion))) return;
    if (offer(std::move(run_map()))) return;
    detect::DetectResult single = single_(c.depth_mm, c.intrinsics, ground);
    out.tried.emplace_back(detect::DetectionMethod::single_image, single.status);
    if (offer(std::move(single))) return;
    if (cut && publish(std::move(*cut), c, out)) return;
    out.status = DetectionStatus::not_found;
  }

  bool cut_by_border(const detect::PersonDetection& p) const { return mask_near_border(p.mask.view(), opt_.cut_border_px); }

  template <class R>
  static detect::DetectResult as_result(R&& r) {
    if constexpr (requires { r.result; }) return std::move(r.result);
    else return detect::DetectResult(std::forward<R>(r));
  }

  // Publishes the person of `r` nearest to the first target (or the first one).
  bool publish(detect::DetectResult r, const CameraInput& c, DetectionOutput& out) {
    if (!r.found()) return false;
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    if (!out.targets.empty()) {
      const Eigen::Vector2d t = out.targets.front().position;
      for (std::size_t i = 0; i < r.people.size(); ++i) {
        const Eigen::Vector3f w = c.world_T_camera * r.people[i].head_camera;
        const double d = (Eigen::Vector2d(w.x(), w.y()) - t).norm();
        if (d < best_d) best_d = d, best = i;
      }
      out.on_target = opt_.target_match_m <= 0 || best_d <= opt_.target_match_m;
    } else {
      for (std::size_t i = 0; i < r.people.size(); ++i)
        if (!cut_by_border(r.people[i])) {
          best = i;
          break;
        }
    }
    out.person = std::move(r.people[best]);
    for (std::size_t i = 0; i < r.people.size(); ++i)
      if (i != best) out.others.push_back(std::move(r.people[i]));
    out.orientation_rad = orientation_(c.depth_mm, c.intrinsics, *out.person);
    out.status = DetectionStatus::detected;
    return true;
  }

  DetectionLoopOptions opt_;
  Legs legs_;
  detect::PeopleTracker tracker_;
  Motion motion_;
  Map map_;
  Single single_;
  Orientation orientation_;
  MotionVerifier motion_verifier_;
  std::vector<detect::PersonTrack> tracks_;
  std::map<int, Dwell> dwell_;
  double time_s_ = 0;
  bool has_time_ = false;
};

/// The camera-only loop (no laser target needed) with the head verifier
/// policy V in both head tests: the single-image detector's and the motion
/// blobs'. camera_detection() (activity_monitor.hpp) is V =
/// GeometricHeadVerifier, side_view_camera_detection() the side-view policy.
template <detect::HeadVerifierFor V>
using CameraDetectionLoop =
    DetectionLoop<LegPipeline, detect::MotionBackgroundRemoval, NoMapRemoval, detect::BasicSingleImageDetector<V>, NoOrientation, V>;

/// Builds a CameraDetectionLoop<V>: `opt` with camera_needs_target off, the
/// single-image detector from `single`, and `verifier` for both head tests.
template <detect::HeadVerifierFor V>
[[nodiscard]] CameraDetectionLoop<V> camera_only_detection(DetectionLoopOptions opt, const detect::SingleImageOptions& single,
                                                           const V& verifier) {
  opt.camera_needs_target = false;
  return CameraDetectionLoop<V>(LegPipeline(detect::LegClassifier{}), opt, detect::MotionBackgroundRemoval(), NoMapRemoval(),
                                detect::BasicSingleImageDetector<V>(single, verifier), NoOrientation(), verifier);
}

namespace detail {
/// The single-image options of the camera chains: the detector's defaults
/// with the head-and-shoulders border rule at `head_border_px` (0 = whole
/// people only); `caller` names the function in the error.
[[nodiscard]] inline detect::SingleImageOptions camera_single_options(int head_border_px, const char* caller) {
  if (head_border_px < 0) throw ConfigError(std::string(caller) + ": head_border_px", ">= 0 pixels (0 = whole people only)");
  detect::SingleImageOptions single;
  single.verification.border_px = head_border_px;
  return single;
}
}  // namespace detail

}  // namespace hamon::pipeline
