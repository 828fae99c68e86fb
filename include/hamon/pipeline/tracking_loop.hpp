#pragma once
/// \file
/// The integrated pose-tracking loop of seed 5.4 (Figure 14), composed from
/// the modules and templated on every part, so a user swaps any of them at
/// compile time:
///
///  1. a frame arrives from the source;
///  2. human detection (`Detector`: frame -> std::optional<Mask>, e.g. the
///     detect module's motion/map/single-image chain); nobody: next frame;
///  3. identification before tracking starts (`Identifier`: (frame, mask) ->
///     Identity); a person who is not the designated user raises the
///     `stranger` signal and is not tracked;
///  4. a single-shot skeleton (`SkeletonSource`: (frame, mask, observation)
///     -> std::optional<Skeleton>, e.g. the body-part forest) initialises the
///     tracker; none: next frame;
///  5. tracking (track::Tracker) with failure detection; on failure the next
///     frame goes back to step 4 (the tracker asks the skeleton source);
///  6. every tracked skeleton goes to `Sink` ((const Skeleton&, double t)),
///     e.g. an action::ActionStream.
///
/// A source that ends, times out or keeps returning bad frames ends the loop
/// cleanly with a status; one bad frame is skipped and counted.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <exception>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "hamon/core/frame.hpp"
#include "hamon/track/shape.hpp"
#include "hamon/track/tracker.hpp"

namespace hamon::pipeline {

/// What the identifier says about the detected person.
struct Identity {
  std::string name;     ///< empty when unknown
  bool target = true;   ///< the designated user (tracked); false raises the stranger signal
  /// False: the identifier cannot tell yet (the person is cut by the image
  /// border, no usable features); the frame is `identifying`, and the
  /// identifier is asked again on the next one.
  bool decided = true;
};

/// The default identifier: everybody is the user (no identification configured).
struct EveryoneIsTheUser {
  Identity operator()(const Frame&, MaskView) const { return {"user", true}; }
};
/// The default sink: skeletons are only returned in the per-frame output.
struct NoSink {
  void operator()(const Skeleton&, double) const {}
};

/// Per-frame outcome.
enum class FrameOutcome {
  tracked,        ///< the skeleton is valid (tracking or re-initialised)
  no_person,      ///< the detector found nobody
  stranger,       ///< a person who is not the user: signal raised, not tracked
  identifying,    ///< a person the identifier cannot tell yet (not tracked this frame)
  no_skeleton,    ///< nobody to initialise from (no single-shot skeleton)
  lost,           ///< tracking failed this frame; the next frame re-initialises
  bad_frame,      ///< the source returned an unusable frame (skipped)
};

[[nodiscard]] constexpr const char* to_string(FrameOutcome o) noexcept {
  switch (o) {
    case FrameOutcome::tracked: return "tracked";
    case FrameOutcome::no_person: return "no_person";
    case FrameOutcome::stranger: return "stranger";
    case FrameOutcome::identifying: return "identifying";
    case FrameOutcome::no_skeleton: return "no_skeleton";
    case FrameOutcome::lost: return "lost";
    case FrameOutcome::bad_frame: return "bad_frame";
  }
  return "unknown";
}

/// The output of one frame.
struct TrackingFrame {
  std::int64_t index = 0;
  double timestamp_s = 0;
  FrameOutcome outcome = FrameOutcome::no_person;
  std::optional<Mask> mask;          ///< the detected person
  std::optional<Identity> identity;  ///< set on frames where identification ran
  std::optional<Skeleton> skeleton;  ///< when tracked (camera frame)
  track::TrackStatus track_status = track::TrackStatus::not_initialised;
  double overlap = 0;
  std::string message;               ///< why a frame was bad
};

/// Why run() stopped.
enum class LoopEnd { end_of_stream, source_failed, stopped_by_callback };

[[nodiscard]] constexpr const char* to_string(LoopEnd e) noexcept {
  switch (e) {
    case LoopEnd::end_of_stream: return "end_of_stream";
    case LoopEnd::source_failed: return "source_failed";
    case LoopEnd::stopped_by_callback: return "stopped_by_callback";
  }
  return "unknown";
}

/// Counts over a run.
struct LoopSummary {
  LoopEnd end = LoopEnd::end_of_stream;
  std::int64_t frames = 0, tracked = 0, no_person = 0, strangers = 0, identifying = 0, no_skeleton = 0, lost = 0, bad_frames = 0;
  std::int64_t initialisations = 0;
  std::int64_t jumps = 0;  ///< detections that jumped away from the identified person (identified again)
  double seconds = 0;  ///< wall time of the run
  std::string last_error;
};

/// The tracker options of the loops: the tracker's own defaults, but the
/// body's size g, unknown for whoever walks in, is taken from the first
/// skeleton and then learned from the depth data over the person's first
/// 30 tracked frames (track::TrackerOptions::scale_learning_frames), after
/// which it is fixed; TrackingLoop keeps it per identified person.
/// eval-pipeline, 6 scenes: joint error 0.0636 -> 0.0534 m, user tracked
/// 85.65 -> 92.57 % (the smallest user: 52.6 -> 85.4 %).
[[nodiscard]] inline track::TrackerOptions size_learning_tracker() {
  track::TrackerOptions t;
  t.init.estimate_scale = true;
  t.energy.optimise_scale = true;  // over TrackerOptions' default of 30 learning frames
  return t;
}

/// Options of the loop.
struct TrackingLoopOptions {
  track::TrackerOptions tracker = size_learning_tracker();
  track::ObservationOptions observation;
  int max_consecutive_failures = 30;  ///< bad frames or timeouts in a row that end the run, >= 1
  bool identify_every_frame = false;  ///< false: identify only before tracking starts (seed 5.4)
  /// A detection that shares less than `new_person_overlap` of its pixels
  /// with the previous frame's (intersection over the smaller mask) and whose
  /// centre (the per-axis median of its points) lies more than
  /// `new_person_jump_m` from the previous one is somebody, or something,
  /// else: it is identified again and the tracker starts over. Both are
  /// needed: a thin person walking across the view at 1 m/s, seen at 7.5
  /// fps, keeps only 19-46 % of the previous mask but moves 0.13 m; a mask
  /// that grows (an opening door joins the person) still contains the old
  /// one although its centre moves 0.5 m; the cupboard door detected beside
  /// the user in eval-pipeline shared no pixel and lay 0.71 m away.
  /// Either 0 = off: every detection after an identification is the
  /// identified person until nobody is detected.
  double new_person_overlap = 0.2;
  double new_person_jump_m = 0.4;
  void validate() const {
    tracker.validate();
    observation.validate();
    if (max_consecutive_failures < 1) throw ConfigError("TrackingLoopOptions::max_consecutive_failures", ">= 1");
    if (!(new_person_overlap >= 0 && new_person_overlap <= 1))
      throw ConfigError("TrackingLoopOptions::new_person_overlap", "a fraction in [0, 1] (0 = off)");
    if (!(new_person_jump_m >= 0) || !std::isfinite(new_person_jump_m))
      throw ConfigError("TrackingLoopOptions::new_person_jump_m", "finite metres >= 0 (0 = off)");
  }
};

/// Pixels the two masks share over the pixel count of the smaller one (0 when
/// either is empty or their sizes differ).
[[nodiscard]] inline double mask_overlap(MaskView a, MaskView b) {
  if (a.width() != b.width() || a.height() != b.height()) return 0;
  std::size_t na = 0, nb = 0, both = 0;
  for (int v = 0; v < a.height(); ++v)
    for (int u = 0; u < a.width(); ++u) {
      const bool x = a(u, v) != 0, y = b(u, v) != 0;
      na += x, nb += y, both += x && y;
    }
  const std::size_t n = std::min(na, nb);
  return n ? double(both) / double(n) : 0.0;
}

/// The centre of a detected person: the per-axis median of the camera-frame
/// points under `mask` (every `step`-th pixel); nullopt without depth there.
[[nodiscard]] inline std::optional<Eigen::Vector3f> mask_centre(DepthViewMm depth_mm, MaskView mask, const Intrinsics& K,
                                                                int step = 2) {
  std::vector<float> x, y, z;
  for (int v = 0; v < std::min(depth_mm.height(), mask.height()); v += step)
    for (int u = 0; u < std::min(depth_mm.width(), mask.width()); u += step)
      if (mask(u, v) && depth_mm(u, v)) {
        const Eigen::Vector3f p = K.back_project<float>(float(u), float(v), 0.001f * depth_mm(u, v));
        x.push_back(p.x()), y.push_back(p.y()), z.push_back(p.z());
      }
  if (x.empty()) return std::nullopt;
  const auto median = [](std::vector<float>& a) {
    std::nth_element(a.begin(), a.begin() + std::ptrdiff_t(a.size() / 2), a.end());
    return a[a.size() / 2];
  };
  return Eigen::Vector3f(median(x), median(y), median(z));
}

/// Drives `step` over a frame source until it ends or fails (shared by the
/// loops of this module). The source is `std::optional<Frame> next()` or
/// `FrameStatus next(Frame&)`; a frame that throws, or `max_failures` bad
/// frames in a row (from the source or judged by `is_bad` on the step's
/// output), end the run with `source_failed`; `on_frame(out)` may return
/// false to stop. Sets summary.end, .bad_frames, .last_error and .seconds.
template <class Source, class Step, class IsBad, class OnFrame>
void drive_frames(Source& source, int max_failures, LoopSummary& summary, Step&& step, IsBad&& is_bad, OnFrame&& on_frame) {
  const auto t0 = std::chrono::steady_clock::now();
  int failures = 0;
  summary.end = LoopEnd::end_of_stream;
  for (;;) {
    Frame f;
    FrameStatus st = FrameStatus::ok;
    try {
      if constexpr (requires { { source.next() } -> std::same_as<std::optional<Frame>>; }) {
        auto next = source.next();
        if (!next) st = FrameStatus::end_of_stream;
        else f = std::move(*next);
      } else {
        st = source.next(f);
      }
    } catch (const std::exception& e) {  // e.g. a truncated file in an image sequence
      st = FrameStatus::bad_frame;
      summary.last_error = e.what();
    }
    if (st == FrameStatus::end_of_stream) break;
    if (st != FrameStatus::ok) {
      ++summary.bad_frames;
      if (++failures >= max_failures) {
        summary.end = LoopEnd::source_failed;
        break;
      }
      continue;
    }
    const auto out = step(f);
    failures = is_bad(out) ? failures + 1 : 0;
    if (failures >= max_failures) {
      summary.end = LoopEnd::source_failed;
      break;
    }
    if constexpr (std::is_convertible_v<std::invoke_result_t<OnFrame, const std::remove_cvref_t<decltype(out)>&>, bool>) {
      if (!on_frame(out)) {
        summary.end = LoopEnd::stopped_by_callback;
        break;
      }
    } else {
      on_frame(out);
    }
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <class B, class Detector, class SkeletonSource, class Identifier = EveryoneIsTheUser, class Sink = NoSink>
class TrackingLoop {
 public:
  TrackingLoop(const track::TrackerModel<B>& model, Detector detector, SkeletonSource skeletons,
               Identifier identifier = {}, Sink sink = {}, TrackingLoopOptions options = {})
      : opt_((options.validate(), options)),
        model_(&model),
        tracker_(model, opt_.tracker),
        detector_(std::move(detector)),
        skeletons_(std::move(skeletons)),
        identifier_(std::move(identifier)),
        sink_(std::move(sink)) {}

  [[nodiscard]] const track::Tracker<B>& tracker() const noexcept { return tracker_; }
  [[nodiscard]] track::Tracker<B>& tracker() noexcept { return tracker_; }
  [[nodiscard]] const LoopSummary& summary() const noexcept { return summary_; }
  /// The body scale the tracker has learned for `name` (with the tracker's
  /// `energy.optimise_scale`): each identified person keeps their own, so a
  /// second target does not start from the first one's size.
  [[nodiscard]] track::ScaleEstimate size_of(const std::string& name) const {
    if (name == sized_) return tracker_.scale_estimate();
    const auto it = sizes_.find(name);
    if (it != sizes_.end()) return it->second;
    const auto b = bodies_.find(name);
    if (b != bodies_.end()) return b->second.size;
    return sized_ ? unknown_size_ : tracker_.scale_estimate();
  }
  /// Tracks `name` with their own body from now on (track::measure_person:
  /// their width's model and their measured size) whenever they are
  /// identified; everybody else keeps the loop's model. The size the
  /// tracker learns for them afterwards is kept as for anyone (size_of).
  /// The model is shared: it lives as long as the loop needs it.
  void set_body(const std::string& name, track::PersonBody<B> body) {
    if (!body.model) throw ConfigError("TrackingLoop::set_body", "a person body with a model (track::measure_person)");
    if (!(body.size.g > 0) || !std::isfinite(body.size.g) || body.size.frames < 0)
      throw ConfigError("TrackingLoop::set_body", "a finite size g > 0 and frames >= 0");
    sizes_.erase(name);
    bodies_[name] = std::move(body);
    if (sized_ && *sized_ == name) {  // the person tracked now: switch at once
      const track::PersonBody<B>& b = bodies_[name];
      if (&tracker_.model() != b.model.get()) tracker_.set_model(*b.model);
      tracker_.set_scale_estimate(b.size);
    }
  }
  /// The person body set for `name`, or nullptr.
  [[nodiscard]] const track::PersonBody<B>* body_of(const std::string& name) const {
    const auto b = bodies_.find(name);
    return b != bodies_.end() ? &b->second : nullptr;
  }

  /// Steps 2-6 for one frame.
  TrackingFrame step(const Frame& f) {
    TrackingFrame out;
    out.index = f.index;
    out.timestamp_s = f.timestamp_s;
    ++summary_.frames;
    if (f.depth_mm.empty() || f.depth_mm.width() != f.intrinsics.width || f.depth_mm.height() != f.intrinsics.height) {
      out.outcome = FrameOutcome::bad_frame;
      out.message = "empty depth or a size that differs from the intrinsics";
      ++summary_.bad_frames;
      return out;
    }
    std::optional<Mask> mask = detector_(f);
    if (!mask || mask->empty()) {
      out.outcome = FrameOutcome::no_person;
      ++summary_.no_person;
      tracker_.reset();  // the person left: identify and initialise again when they return
      identified_ = false;
      last_mask_.reset();
      last_centre_.reset();
      return out;
    }
    // Somebody else: the detection jumped away from the identified person's.
    const bool watch = opt_.new_person_overlap > 0 && opt_.new_person_jump_m > 0;
    const auto centre = watch ? mask_centre(f.depth_mm.view(), mask->view(), f.intrinsics) : std::nullopt;
    if (watch && identified_ && last_mask_ && centre && last_centre_ &&
        (*centre - *last_centre_).norm() > opt_.new_person_jump_m &&
        mask_overlap(mask->view(), last_mask_->view()) < opt_.new_person_overlap) {
      tracker_.reset();
      identified_ = false;
      ++summary_.jumps;
    }
    if (watch) last_mask_ = *mask, last_centre_ = centre;
    if (!identified_ || opt_.identify_every_frame) {
      out.identity = identifier_(f, mask->view());
      if (!out.identity->decided) {
        out.outcome = FrameOutcome::identifying;
        out.mask = std::move(mask);
        ++summary_.identifying;
        return out;
      }
      if (!out.identity->target) {
        out.outcome = FrameOutcome::stranger;
        out.mask = std::move(mask);
        ++summary_.strangers;
        tracker_.reset();
        identified_ = false;
        return out;
      }
      identified_ = true;
      use_size_of(out.identity->name);
    }
    const auto obs = track::Observation::from_depth(f.depth_mm.view(), mask->view(), f.intrinsics, opt_.observation,
                                                    f.timestamp_s);
    const bool had_pose = tracker_.initialised();
    bool asked = false;
    const auto r = tracker_.track(obs, [&](const track::Observation& o) {
      asked = true;
      return skeletons_(f, mask->view(), o);
    });
    out.track_status = r.status;
    out.overlap = r.overlap;
    if (asked && r.ok()) ++summary_.initialisations;
    if (r.ok()) {
      out.outcome = FrameOutcome::tracked;
      out.skeleton = r.skeleton;
      sink_(r.skeleton, f.timestamp_s);
      ++summary_.tracked;
    } else if (r.status == track::TrackStatus::lost) {
      out.outcome = FrameOutcome::lost;
      ++summary_.lost;
    } else {
      out.outcome = had_pose ? FrameOutcome::lost : FrameOutcome::no_skeleton;
      had_pose ? ++summary_.lost : ++summary_.no_skeleton;
    }
    out.mask = std::move(mask);
    return out;
  }

  /// Runs over a source until it ends or fails. The source is either
  /// `std::optional<Frame> next()` (image sequences, synthetic) or
  /// `FrameStatus next(Frame&)` (OpenNI2). `on_frame(const TrackingFrame&)`
  /// may return false to stop.
  template <class Source, class OnFrame>
  LoopSummary run(Source& source, OnFrame&& on_frame) {
    drive_frames(source, opt_.max_consecutive_failures, summary_, [this](const Frame& f) { return step(f); },
                 [](const TrackingFrame& t) { return t.outcome == FrameOutcome::bad_frame; }, on_frame);
    return summary_;
  }

 private:
  // The tracker's model and learned size belong to the person they are of.
  void use_size_of(const std::string& name) {
    if (sized_ && *sized_ == name) return;
    // the first person: the tracker's starting size (as the caller set it) is the unknown one's
    if (!sized_) unknown_size_ = tracker_.scale_estimate();
    else sizes_[*sized_] = tracker_.scale_estimate();
    const auto b = bodies_.find(name);
    const track::TrackerModel<B>& m = b != bodies_.end() ? *b->second.model : *model_;
    if (&tracker_.model() != &m) tracker_.set_model(m);
    const track::ScaleEstimate size = size_of(name);
    sized_ = name;
    tracker_.set_scale_estimate(size);
  }

  TrackingLoopOptions opt_;
  const track::TrackerModel<B>* model_;          // the model of people without their own body
  track::Tracker<B> tracker_;
  track::ScaleEstimate unknown_size_;            // a person seen for the first time
  std::map<std::string, track::ScaleEstimate> sizes_;  // per identified name, but the current one's
  std::optional<std::string> sized_;             // whose size the tracker holds
  std::map<std::string, track::PersonBody<B>> bodies_;  // people with their own model (set_body)
  Detector detector_;
  SkeletonSource skeletons_;
  Identifier identifier_;
  Sink sink_;
  bool identified_ = false;
  std::optional<Mask> last_mask_;               // the previous frame's detection
  std::optional<Eigen::Vector3f> last_centre_;  // and its centre
  LoopSummary summary_;
};

}  // namespace hamon::pipeline
