#pragma once
/// \file
/// `ActivityMonitor`: the whole system of the seed on one RGB-D stream, as
/// one object (seed 3.7, 4.4, 5.4, 6.2.1, 7.2, 8.7.2). Per frame:
///
///  1. human detection (a DetectionLoop: motion-based, map-based and
///     single-image removal, and the laser when the caller feeds scans);
///  2. identification before tracking (IdentificationLoop: body shape and
///     clothing colour against the enrolled people, then the face when a
///     face identifier is plugged in); anyone else raises the stranger signal;
///  3. the body-part forest's skeleton initialises the articulated tracker;
///     tracking with failure detection and re-initialisation (TrackingLoop);
///  4. action recognition on the tracked skeletons in the world frame
///     (ActionStream: object-started segments, motion rules, a window);
///  5. object monitors (table tops, doors of large objects, anything with
///     the same `update`) at a few hertz on the organised cloud with the
///     person removed; their events start the action segments.
///
/// Templates over the body, the detection loop, the face identifier and the
/// action classifier; object monitors are added at run time (they run a few
/// times a second, so a type-erased call costs nothing). The monitor is
/// neither copied nor moved: its parts refer to each other.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "hamon/action/action_stream.hpp"
#include "hamon/action/eigen_joints_classifier.hpp"
#include "hamon/action/object_event.hpp"
#include "hamon/core/cloud.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/frame.hpp"
#include "hamon/core/pose.hpp"
#include "hamon/core/skeleton.hpp"
#include "hamon/forest/body_parts.hpp"
#include "hamon/monitor/to_action_event.hpp"
#include "hamon/monitor/workspace_event.hpp"
#include "hamon/pipeline/detection_loop.hpp"
#include "hamon/pipeline/forest_input.hpp"
#include "hamon/pipeline/identification_loop.hpp"
#include "hamon/pipeline/tracking_loop.hpp"

namespace hamon::pipeline {

/// A camera-only detection loop (no laser: the camera detectors run on every
/// frame) that by default finds whole people only: `head_border_px` = 0
/// turns the head-and-shoulders tests' border rule off
/// (`HeadShoulderOptions::border_px`), so a person cut by the image border
/// is not detected. ActivityMonitor's skeleton forest and identification
/// need the whole body, and on eval-pipeline the rule (2) gains nothing
/// while it lets a cupboard door opened at the border through where nobody
/// else is seen (docs/pipeline.md).
[[nodiscard]] inline DetectionLoop<> camera_detection(DetectionLoopOptions opt = {}, int head_border_px = 0) {
  static_assert(std::is_same_v<DetectionLoop<>, CameraDetectionLoop<detect::GeometricHeadVerifier>>);
  const auto single = detail::camera_single_options(head_border_px, "camera_detection");
  return camera_only_detection(opt, single, detect::GeometricHeadVerifier{single.verification});
}

/// The count behind the stranger signal (ActivityMonitorOptions::
/// stranger_frames): alert frames since the last frame that named someone.
/// Frames that decide nothing (`undetermined`, bad input) leave it as it is.
class StrangerCount {
 public:
  explicit StrangerCount(int needed) : needed_(needed) {
    if (needed < 1) throw ConfigError("StrangerCount: needed", ">= 1 frames");
  }
  /// Counts one identification result; true when it is an alert that
  /// completes the run (and every alert after it until someone is named).
  bool operator()(const IdentificationOutput& r) noexcept {
    if (r.identified()) alerts_ = 0;
    else if (r.alert()) ++alerts_;
    return r.alert() && alerts_ >= needed_;
  }
  [[nodiscard]] int alerts() const noexcept { return alerts_; }

 private:
  int needed_;
  int alerts_ = 0;
};

/// The name ActivityMonitor tracks people under when nobody is enrolled
/// (and no face identifier is plugged in).
inline constexpr const char* kUnenrolledName = "unknown";

/// Options of ActivityMonitor.
struct ActivityMonitorOptions {
  TrackingLoopOptions tracking;
  IdentificationLoopOptions identification = no_face_identification();
  /// How enrol() with a body template measures the person's own body
  /// (track::measure_person; set `sdf_cache` to keep the built grids).
  track::PersonBodyOptions person_body;
  action::ActionStreamOptions actions;
  /// Object monitors run at most this often (seconds): the table top and the
  /// doors change slowly and their PCL steps cost more than a frame.
  double objects_period_s = 0.2;
  /// A person touching the image border (within this many pixels) is not
  /// identified yet: half a body gives wrong anthropometrics.
  int border_px = 2;
  /// The stranger signal needs this many alert frames (frames that name
  /// nobody) with no frame between them that names someone: one odd view
  /// of the user (turning, half occluded) must not raise it. Frames that
  /// decide nothing (nobody detected, or `undetermined`: a cut mask, a
  /// profile whose colour is no evidence) neither count nor break the run.
  /// Until then the frames are `identifying`.
  int stranger_frames = 5;
  /// Image width the body-part forest was trained at (hamon-train-parts:
  /// QVGA). Wider frames that are an integer multiple of it (VGA) are
  /// subsampled to it for the forest's joints and orientation, whose depth
  /// features are in pixel·metres at that width; the tracker and the other
  /// steps keep the full frame. 0 = the forest sees every frame as it is.
  int forest_width = 320;
  /// The people to track (targets); empty: every identified person. With
  /// nobody enrolled, everybody is tracked as kUnenrolledName ("unknown").
  std::vector<std::string> targets;

  void validate() const {
    tracking.validate();
    identification.validate();
    person_body.validate();
    if (!(objects_period_s >= 0) || !std::isfinite(objects_period_s))
      throw ConfigError("ActivityMonitorOptions::objects_period_s", "finite seconds >= 0");
    if (border_px < 0) throw ConfigError("ActivityMonitorOptions::border_px", ">= 0 pixels");
    if (stranger_frames < 1) throw ConfigError("ActivityMonitorOptions::stranger_frames", ">= 1 frames");
    if (forest_width < 0) throw ConfigError("ActivityMonitorOptions::forest_width", "pixels >= 0 (0 = off)");
  }
  /// The identification of a system without a face camera: a body that
  /// matches no enrolled model raises the alert.
  static IdentificationLoopOptions no_face_identification() {
    IdentificationLoopOptions o;
    o.alert_without_face = true;
    return o;
  }
};

/// The inputs of an object monitor for one frame.
struct ObjectMonitorInput {
  double time_s = 0;
  const Cloudf* points = nullptr;        ///< organised cloud of the frame (camera frame, NaN = no reading)
  MaskView person;                       ///< the detected person (may be empty)
  Eigen::Isometry3d cloud_T_world = Eigen::Isometry3d::Identity();
};
/// An object monitor: this frame's events.
using ObjectMonitor = std::function<std::vector<monitor::WorkspaceEvent>(const ObjectMonitorInput&)>;

/// The output of one frame.
struct ActivityFrame {
  TrackingFrame tracking;                               ///< outcome, mask, identity, skeleton (camera frame)
  std::optional<DetectionOutput> detection;             ///< what the detection loop said
  std::optional<IdentificationOutput> identification;   ///< when identification ran on this frame
  std::optional<Skeleton> skeleton_world;               ///< the tracked skeleton in the world frame
  std::vector<action::StreamDetection> actions;         ///< actions completed on this frame
  std::vector<monitor::WorkspaceEvent> object_events;   ///< object events confirmed on this frame
  bool objects_ran = false;                             ///< the object monitors ran on this frame
  [[nodiscard]] bool stranger() const noexcept { return tracking.outcome == FrameOutcome::stranger; }
  [[nodiscard]] bool fallen() const noexcept { return detection && detection->person && detection->person->fallen(); }
};

template <class Body = body::Human10, class Detection = DetectionLoop<>, FaceIdentifierFor Face = NoFaceIdentifier,
          class Classifier = action::EigenJointsClassifier<>>
class ActivityMonitor {
 public:
  /// `model`, `parts` and `actions` are held by reference (they are big and
  /// may be shared by several monitors) and must outlive the monitor.
  ActivityMonitor(const track::TrackerModel<Body>& model, const forest::BodyPartClassifier& parts, const Classifier& actions,
                  ActivityMonitorOptions opt, Detection detection, Face face = {})
      : opt_((opt.validate(), std::move(opt))),
        parts_(&parts),
        classifier_(&actions),
        stream_(actions, opt_.actions),
        detection_(std::move(detection)),
        identification_(std::move(face), opt_.identification),
        loop_(model, Detect{this}, Skeletons{this}, Identify{this}, Sink{this}, opt_.tracking) {}

  ActivityMonitor(const ActivityMonitor&) = delete;
  ActivityMonitor& operator=(const ActivityMonitor&) = delete;

  /// The body/colour signature of the person in `mask` (for enrolment);
  /// nullopt when the forest finds no skeleton or the frame has no colour.
  [[nodiscard]] std::optional<identify::BodySignature> signature(const Frame& f, MaskView mask) const {
    if (!f.color || f.depth_mm.empty()) return std::nullopt;
    const auto est = forest_joints(f, mask);
    return est ? signature(f, mask, est->skeleton) : std::nullopt;
  }
  /// Enrols `name` from a frame and the person's mask in it (e.g. at the
  /// door). Throws InputError when the frame gives no signature.
  void enrol(const std::string& name, const Frame& f, MaskView mask) {
    const auto s = signature(f, mask);
    if (!s) throw InputError("ActivityMonitor::enrol: no body signature of '" + name + "' in the frame");
    identification_.enrol_body(name, *s, f.timestamp_s);
  }
  void enrol(const std::string& name, const identify::BodySignature& s, double time_s) {
    identification_.enrol_body(name, s, time_s);
  }
  /// Enrols `name` as above and measures their own body from the same frame
  /// (track::measure_person with `person_body`: the width s and size g of
  /// `body_template` that explain the frame, from the forest's skeleton),
  /// so the tracker follows them with their own model: a few seconds once
  /// (the candidate models and the person's SDFs; cached with
  /// `person_body.sdf_cache`). Throws InputError when the frame gives no
  /// signature or no skeleton the shape can be fitted from; nothing is
  /// enrolled then.
  void enrol(const std::string& name, const Frame& f, MaskView mask, const Body& body_template) {
    const auto est = f.color && !f.depth_mm.empty() ? forest_joints(f, mask) : std::nullopt;
    const auto s = est ? signature(f, mask, est->skeleton) : std::nullopt;
    if (!s) throw InputError("ActivityMonitor::enrol: no body signature of '" + name + "' in the frame");
    const track::Observation obs =
        track::Observation::from_depth(f.depth_mm.view(), mask, f.intrinsics, opt_.tracking.observation, f.timestamp_s);
    auto body = track::measure_person(body_template, std::span<const track::Observation>(&obs, 1), est->skeleton,
                                      opt_.person_body);
    identification_.enrol_body(name, *s, f.timestamp_s);
    loop_.set_body(name, std::move(body));
  }
  /// Tracks `name` with their own body (TrackingLoop::set_body).
  void set_body(const std::string& name, track::PersonBody<Body> body) { loop_.set_body(name, std::move(body)); }
  /// The body set for `name` (enrol with a template, or set_body), or nullptr.
  [[nodiscard]] const track::PersonBody<Body>* body_of(const std::string& name) const { return loop_.body_of(name); }

  /// Adds an object monitor: anything with
  /// `std::vector<WorkspaceEvent> update(double t, const Cloudf&, MaskView, const Eigen::Isometry3d&)`
  /// (monitor::TableTopWatcher, monitor::DoorWatcher), held by reference:
  /// it must outlive the monitor.
  template <class Watcher>
  void watch(Watcher& w) {
    objects_.push_back([&w](const ObjectMonitorInput& in) { return w.update(in.time_s, *in.points, in.person, in.cloud_T_world); });
  }
  void watch(ObjectMonitor m) {
    if (!m) throw ConfigError("ActivityMonitor::watch", "a callable object monitor");
    objects_.push_back(std::move(m));
  }

  /// One frame, with the camera pose in the world (z up) at that time.
  ActivityFrame operator()(const Frame& f, const Transformf& world_T_camera) {
    if (!world_T_camera.translation.allFinite() || !world_T_camera.rotation.coeffs().allFinite())
      throw InputError("ActivityMonitor: the camera pose is not finite");
    world_T_camera_ = world_T_camera;
    frame_ = ActivityFrame{};
    frame_.tracking = loop_.step(f);
    if (frame_.tracking.skeleton) frame_.skeleton_world = to_world(*frame_.tracking.skeleton);
    if (!objects_.empty() && !f.depth_mm.empty() && f.timestamp_s >= next_objects_s_) {
      next_objects_s_ = f.timestamp_s + opt_.objects_period_s;
      frame_.objects_ran = true;
      const Cloudf pts = organised_cloud(f.depth_mm.view(), f.intrinsics);
      ObjectMonitorInput in;
      in.time_s = f.timestamp_s;
      in.points = &pts;
      if (frame_.tracking.mask) in.person = frame_.tracking.mask->view();
      in.cloud_T_world = isometry(world_T_camera).inverse();
      for (auto& m : objects_)
        for (auto& e : m(in)) {
          if (const auto ae = monitor::to_action_event(e)) stream_.push_event(*ae);
          frame_.object_events.push_back(std::move(e));
        }
    }
    return std::move(frame_);
  }

  /// Runs over a frame source (`std::optional<Frame> next()` or
  /// `FrameStatus next(Frame&)`, as TrackingLoop::run) seen from a fixed
  /// camera pose, until it ends or fails; `on_frame(const ActivityFrame&)`
  /// may return false to stop. The actions still open at the end are in
  /// finish().
  template <class Source, class OnFrame>
  LoopSummary run(Source& source, const Transformf& world_T_camera, OnFrame&& on_frame) {
    LoopSummary drive;
    drive_frames(source, opt_.tracking.max_consecutive_failures, drive,
                 [&](const Frame& f) { return (*this)(f, world_T_camera); },
                 [](const ActivityFrame& a) { return a.tracking.outcome == FrameOutcome::bad_frame; }, on_frame);
    LoopSummary s = loop_.summary();
    s.end = drive.end;
    s.seconds = drive.seconds;
    s.bad_frames += drive.bad_frames;
    if (!drive.last_error.empty()) s.last_error = drive.last_error;
    return s;
  }

  /// The end of the stream: the actions still open.
  std::vector<action::StreamDetection> finish() { return stream_.finish(); }

  [[nodiscard]] const LoopSummary& summary() const noexcept { return loop_.summary(); }
  /// The body size g the tracker has learned for `name` (TrackingLoop::size_of).
  [[nodiscard]] track::ScaleEstimate size_of(const std::string& name) const { return loop_.size_of(name); }
  /// The tracker (its model, pose and scale estimate).
  [[nodiscard]] const track::Tracker<Body>& tracker() const noexcept { return loop_.tracker(); }
  [[nodiscard]] const ActivityMonitorOptions& options() const noexcept { return opt_; }
  [[nodiscard]] const Classifier& classifier() const noexcept { return *classifier_; }
  [[nodiscard]] const forest::BodyPartClassifier& parts() const noexcept { return *parts_; }
  Detection& detection() noexcept { return detection_; }

 private:
  static Eigen::Isometry3d isometry(const Transformf& T) {
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.linear() = T.rotation.toRotationMatrix().cast<double>();
    out.translation() = T.translation.cast<double>();
    return out;
  }
  Skeleton to_world(const Skeleton& s) const {
    Skeleton w = s;
    for (auto& p : w.positions) p = world_T_camera_ * p;
    return w;
  }
  // The forest's skeleton of a frame at the forest's width (forest_input); `small` keeps the
  // subsampled frame (or nothing: the frame is used as it is) for orientation().
  std::optional<forest::JointEstimate> run_forest(const Frame& f, MaskView mask,
                                                  std::optional<ForestInput>& small) const {
    small = forest_input(f.depth_mm.view(), mask, f.intrinsics, opt_.forest_width);
    const auto in = forest_view(small, f.depth_mm.view(), mask, f.intrinsics);
    return parts_->estimate_joints(in.depth, in.mask, in.intrinsics);
  }
  // The forest's skeleton of a frame (not cached: enrolment).
  std::optional<forest::JointEstimate> forest_joints(const Frame& f, MaskView mask) const {
    std::optional<ForestInput> small;
    return run_forest(f, mask, small);
  }
  // The body/colour signature from the forest's skeleton of the frame.
  std::optional<identify::BodySignature> signature(const Frame& f, MaskView mask, const Skeleton& skeleton) const {
    identify::BodySignature s{identify::anthropometrics(skeleton, opt_.identification.min_joint_confidence),
                              identify::body_colour(f.color->view(), mask, skeleton, f.intrinsics, opt_.identification.colour)};
    if (!s.anthropometrics || !s.colour) return std::nullopt;
    return s;
  }
  // The forest's skeleton of one frame, computed once for identification and initialisation.
  const std::optional<forest::JointEstimate>& joints(const Frame& f, MaskView mask) {
    if (!cached_ || cached_index_ != f.index || cached_time_ != f.timestamp_s) {
      estimate_ = run_forest(f, mask, small_);
      cached_ = true, cached_index_ = f.index, cached_time_ = f.timestamp_s;
    }
    return estimate_;
  }
  // The forest's body orientation of the frame joints() last ran on (with the same mask).
  forest::OrientationEstimate orientation(const Frame& f, MaskView mask) const {
    const auto in = forest_view(small_, f.depth_mm.view(), mask, f.intrinsics);
    return parts_->estimate_orientation(in.depth, in.mask);
  }
  bool is_target(const std::string& name) const {
    return opt_.targets.empty() || std::find(opt_.targets.begin(), opt_.targets.end(), name) != opt_.targets.end();
  }

  struct Detect {
    ActivityMonitor* self;
    std::optional<Mask> operator()(const Frame& f) const {
      DetectionInput in;
      in.camera = CameraInput{f.depth_mm.view(), f.intrinsics, self->world_T_camera_, f.timestamp_s};
      self->frame_.detection = self->detection_(in);
      const auto& d = *self->frame_.detection;
      if (!d.found() || !d.person) return std::nullopt;
      return d.person->mask;
    }
  };
  struct Skeletons {
    ActivityMonitor* self;
    std::optional<Skeleton> operator()(const Frame& f, MaskView mask, const track::Observation&) const {
      const auto& est = self->joints(f, mask);
      if (!est) return std::nullopt;
      return est->skeleton;
    }
  };
  struct Identify {
    ActivityMonitor* self;
    Identity operator()(const Frame& f, MaskView mask) const {
      auto& id = self->identification_;
      if (id.body_models().empty() && std::is_same_v<Face, NoFaceIdentifier>) return {kUnenrolledName, true};
      if (mask_near_border(mask, self->opt_.border_px, true)) return {"", false, false};
      const auto& est = self->joints(f, mask);
      if (!est || !f.color) return {"", false, false};
      PersonView view;
      view.color = f.color->view();
      view.silhouette = mask;
      view.skeleton = est->skeleton;
      view.intrinsics = f.intrinsics;
      view.timestamp_s = f.timestamp_s;
      if (self->opt_.identification.side_view_deg > 0 && self->parts_->has_orientation()) {
        const auto o = self->orientation(f, mask);
        if (o.valid) view.orientation_deg = o.orientation_deg;
      }
      self->frame_.identification = id(view);
      const auto& r = *self->frame_.identification;
      const bool signal = self->strangers_(r);
      if (r.identified()) return {r.name, self->is_target(r.name)};
      if (signal) return {"stranger", false};
      return {"", false, false};
    }
  };
  struct Sink {
    ActivityMonitor* self;
    void operator()(const Skeleton& s, double t) const {
      for (auto& d : self->stream_.push(self->to_world(s), t)) self->frame_.actions.push_back(std::move(d));
    }
  };

  ActivityMonitorOptions opt_;
  const forest::BodyPartClassifier* parts_;
  const Classifier* classifier_;
  action::ActionStream<Classifier> stream_;
  Detection detection_;
  IdentificationLoop<Face> identification_;
  TrackingLoop<Body, Detect, Skeletons, Identify, Sink> loop_;
  std::vector<ObjectMonitor> objects_;
  Transformf world_T_camera_;
  ActivityFrame frame_;
  double next_objects_s_ = -std::numeric_limits<double>::infinity();
  StrangerCount strangers_{opt_.stranger_frames};
  bool cached_ = false;
  std::int64_t cached_index_ = -1;
  double cached_time_ = 0;
  std::optional<forest::JointEstimate> estimate_;
  std::optional<ForestInput> small_;
};

}  // namespace hamon::pipeline
