#pragma once
/// \file
/// Action recognition in a continuous skeleton stream (seed section 6.2.1).
/// A classifier trained on segmented sequences is applied to segments whose
/// start comes from
///  (a) object interaction events (cup: drinking, pill box: take pill,
///      cupboard/fridge: open/close), with the segment length the average
///      training length of the candidate classes;
///  (b) motion rules on the skeleton: no motion = idle, a change of the torso
///      height = stand-to-sit or sit-to-stand;
///  (c) geometric criteria: the hand near the face after a cup or pill-box
///      event places the segment on the hand-to-mouth movement;
/// or from a sliding window. Pill intake is an eating-like action tied to a
/// pill-box event: the rule's action name replaces the class name.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <concepts>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hamon/action/joint_sequence.hpp"
#include "hamon/action/nbnn.hpp"
#include "hamon/action/object_event.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/skeleton.hpp"

namespace hamon::action {

/// A classifier of segmented sequences usable by ActionStream
/// (EigenJointsClassifier satisfies it).
template <class C>
concept SequenceClassifier = requires(const C& c, const JointSequence& s, std::span<const int> allowed) {
  { c(s) } -> std::convertible_to<Prediction>;
  { c.classify_among(s, allowed) } -> std::convertible_to<Prediction>;
  { c.mean_frames(0) } -> std::convertible_to<double>;
  { c.classes() } -> std::convertible_to<int>;
};

/// What started a segment.
enum class SegmentTrigger { object_event, hand_near_face, idle, height_change, sliding_window };

[[nodiscard]] constexpr std::string_view to_string(SegmentTrigger t) noexcept {
  switch (t) {
    case SegmentTrigger::object_event: return "object_event";
    case SegmentTrigger::hand_near_face: return "hand_near_face";
    case SegmentTrigger::idle: return "idle";
    case SegmentTrigger::height_change: return "height_change";
    case SegmentTrigger::sliding_window: return "sliding_window";
  }
  return "?";
}

/// An object rule: events of this kind and type start a segment classified
/// among `classes` (empty = all); `action`, if set, names the result (e.g.
/// "take_pill" for an eating-like class after a pill-box event).
struct ObjectRule {
  ObjectKind kind = ObjectKind::other;
  ObjectEventType type = ObjectEventType::picked_up;
  std::vector<int> classes;
  std::string action;
  bool hand_to_face = false;  ///< look for the hand near the face after the event (cup, pill box)
};

/// One recognised action in the stream.
struct StreamDetection {
  std::string action;  ///< class name, rule action or rule-based name (idle, stand_to_sit, sit_to_stand)
  int label = -1;      ///< classifier class, -1 for rule-only detections
  double start_s = 0, end_s = 0;
  std::int64_t start_frame = 0, end_frame = 0;  ///< [start, end) in the stream's frame numbers
  SegmentTrigger trigger = SegmentTrigger::sliding_window;
  float ratio = 1.f;         ///< best / second-best distance (small = confident); 1 for rules
  int object_id = -1;        ///< the triggering object, -1 if none
  bool hand_near_face = false;  ///< the geometric criterion held in the segment
};

/// Options of ActionStream. Times in seconds, lengths in metres.
struct ActionStreamOptions {
  JointLayout layout = JointLayout::nite15();
  std::vector<std::string> class_names;  ///< one per classifier class
  double train_fps = 15.0;               ///< frame rate of the training sequences (MSR Action3D: 15)
  std::vector<ObjectRule> object_rules;
  // (b) motion rules
  float idle_speed_mps = 0.08f;  ///< mean joint speed below this is "no motion"...
  /// ... and no joint faster than this over one motion_smoothing_s step (a
  /// waving hand barely moves the mean over 15 joints); 0 = no such test.
  float idle_joint_speed_mps = 0.4f;
  double idle_min_s = 2.0;       ///< so long without motion is an idle action
  double motion_baseline_s = 0.5;  ///< speed is measured over this interval
  /// Joint positions are averaged over this long at both ends of the
  /// baseline before the speed is taken, so that tracker jitter (1-2 cm per
  /// frame and joint) does not look like motion; 0 = single frames.
  double motion_smoothing_s = 0.25;
  float height_change_m = 0.25f; ///< torso height change (along layout.up) for sit/stand
  double height_window_s = 1.5;  ///< over this time
  // (c) geometric criteria
  float hand_face_m = 0.20f;     ///< hand to head distance that counts as "near the face"
  double hand_face_wait_s = 6.0; ///< how long after a hand_to_face event to look for it
  double hand_face_lead_s = 0.7; ///< the segment starts this long before the hand reaches the face
  // sliding window
  bool sliding_window = false;
  double hop_s = 0.5;
  double window_s = 0;           ///< 0 = the mean training length over all classes
  // bad input
  int min_frames = 4;            ///< shorter segments are not classified (counted in dropped())
  double buffer_s = 20;          ///< history kept

  void validate(int classes) const {
    if (layout.joints <= 0 || layout.head < 0 || layout.left_hand < 0 || layout.right_hand < 0 || layout.torso < 0)
      throw ConfigError("ActionStreamOptions.layout", "a layout naming head, hands and torso");
    if (!class_names.empty() && int(class_names.size()) != classes)
      throw ConfigError("ActionStreamOptions.class_names", "one name per class (" + std::to_string(classes) + ")");
    if (!(train_fps > 0)) throw ConfigError("ActionStreamOptions.train_fps", "a positive frame rate");
    if (!(idle_joint_speed_mps >= 0)) throw ConfigError("ActionStreamOptions.idle_joint_speed_mps", "a speed >= 0 (m/s; 0 = off)");
    if (!(motion_smoothing_s >= 0) || !std::isfinite(motion_smoothing_s))
      throw ConfigError("ActionStreamOptions.motion_smoothing_s", "a non-negative duration in seconds");
    if (!(motion_baseline_s > 0) || !(idle_min_s > 0) || !(height_window_s > 0) || !(hop_s > 0) || window_s < 0 || !(buffer_s > 0))
      throw ConfigError("ActionStreamOptions.*_s", "positive durations in seconds");
    if (min_frames < 1) throw ConfigError("ActionStreamOptions.min_frames", "at least 1");
    for (const auto& r : object_rules)
      for (int c : r.classes)
        if (c < 0 || c >= classes) throw ConfigError("ActionStreamOptions.object_rules.classes", "class indices in range");
  }
};

/// Segments a skeleton stream and classifies the segments (seed 6.2.1).
/// Feed frames in time order with push(); object events with push_event()
/// (any time up to the frames that follow them); call finish() at the end.
template <SequenceClassifier Classifier>
class ActionStream {
 public:
  ActionStream(const Classifier& clf, ActionStreamOptions opt) : clf_(&clf), opt_(std::move(opt)) {
    opt_.validate(clf.classes());
    double sum = 0;
    for (int c = 0; c < clf.classes(); ++c) sum += clf.mean_frames(c);
    mean_all_frames_ = sum / std::max(clf.classes(), 1);
  }

  /// Adds a frame (3 x N positions in metres, N confidences) at time t (s);
  /// returns the detections completed by it.
  std::vector<StreamDetection> push(const Eigen::Ref<const Eigen::Matrix3Xf>& p,
                                    const Eigen::Ref<const Eigen::VectorXf>& conf, double time_s) {
    if (p.cols() != opt_.layout.joints || conf.size() != opt_.layout.joints)
      throw InputError("ActionStream: frame with " + std::to_string(p.cols()) + " joints, layout " +
                       std::to_string(opt_.layout.joints));
    if (!frames_.empty() && !(time_s > frames_.back().time_s))
      throw InputError("ActionStream: frame times must increase (got " + std::to_string(time_s) + " after " +
                       std::to_string(frames_.back().time_s) + ")");
    frames_.push_back({p, conf, time_s, next_frame_++});
    while (!frames_.empty() && frames_.front().time_s < time_s - opt_.buffer_s) frames_.pop_front();
    std::vector<StreamDetection> out;
    update_fps();
    motion_rules(out);
    geometric(out);
    complete_segments(out, false);
    sliding(out);
    return out;
  }
  std::vector<StreamDetection> push(const Skeleton& s, double time_s) {
    auto [p, c] = frame_of(s);
    return push(p, c, time_s);
  }
  /// An object event; segments start at its time (it may lie slightly in the past).
  void push_event(const ObjectEvent& e) {
    for (const auto& r : opt_.object_rules)
      if (r.kind == e.kind && r.type == e.type) {
        Pending p;
        p.start_s = p.event_s = e.time_s;
        p.rule = &r;
        p.object_id = e.object_id;
        p.waiting_for_face = r.hand_to_face;
        double frames = 0;
        if (r.classes.empty()) frames = mean_all_frames_;
        else {
          for (int c : r.classes) frames += clf_->mean_frames(c);
          frames /= double(r.classes.size());
        }
        p.length_s = frames / opt_.train_fps;
        pending_.push_back(p);
      }
  }
  /// Ends the stream: classifies pending segments with the frames there are.
  std::vector<StreamDetection> finish() {
    std::vector<StreamDetection> out;
    if (idle_start_ && !idle_reported_ && frames_.back().time_s - *idle_start_ >= opt_.idle_min_s) emit_idle(out);
    complete_segments(out, true);
    return out;
  }
  /// Segments that could not be classified (too short, no usable joints).
  [[nodiscard]] std::size_t dropped() const noexcept { return dropped_; }
  [[nodiscard]] double fps() const noexcept { return fps_; }

 private:
  struct Frame {
    Eigen::Matrix3Xf p;
    Eigen::VectorXf c;
    double time_s;
    std::int64_t index;
  };
  struct Pending {
    double start_s = 0, length_s = 0;
    const ObjectRule* rule = nullptr;
    int object_id = -1;
    bool waiting_for_face = false, face = false;
    SegmentTrigger trigger = SegmentTrigger::object_event;
    double event_s = 0;  ///< the event's time (start_s may move to the hand-to-face movement)
  };

  void update_fps() {
    if (frames_.size() >= 2)
      fps_ = double(frames_.size() - 1) / std::max(frames_.back().time_s - frames_.front().time_s, 1e-9);
  }
  [[nodiscard]] bool known(const Frame& f, int j) const {
    return f.c(j) > 0 && f.p.col(j).allFinite() && !(f.p.col(j).array() == 0.f).all();
  }
  struct Motion {
    float mean = 0;     ///< mean joint speed over motion_baseline_s (m/s)
    float fastest = 0;  ///< fastest joint over one motion_smoothing_s step (m/s)
  };
  /// Joint speeds over joints known at both ends; nullopt if none. The mean
  /// is taken over the last motion_baseline_s, the fastest joint over the
  /// last motion_smoothing_s (one frame when that is 0). Each end is the
  /// mean position over motion_smoothing_s (at least one frame): the
  /// averaging keeps tracker jitter from looking like motion (with sigma of
  /// jitter per coordinate, single frames 0.5 s apart show about
  /// 3.2 sigma / 0.5 s of "speed" for a still joint; four-frame means half
  /// that).
  [[nodiscard]] std::optional<Motion> motion() const {
    if (frames_.size() < 2) return std::nullopt;
    const double now = frames_.back().time_s;
    const double w = opt_.motion_smoothing_s;
    // Frames [b0, end) are the recent end, [a0, a1) the end one baseline
    // earlier, [c0, b0) the window just before the recent one.
    std::size_t b0 = frames_.size() - 1;
    while (b0 > 0 && frames_[b0 - 1].time_s > now - w) --b0;
    if (b0 == 0) return std::nullopt;
    const auto window_before = [&](std::size_t end, double t_end) {
      std::size_t from = end - 1;
      while (from > 0 && frames_[from - 1].time_s > t_end - w) --from;
      return from;
    };
    std::size_t a1 = b0;
    while (a1 > 0 && frames_[a1 - 1].time_s > now - opt_.motion_baseline_s) --a1;
    if (a1 == 0) a1 = 1;  // not a full baseline yet: the oldest frame
    const std::size_t a0 = window_before(a1, frames_[a1 - 1].time_s);
    const std::size_t c0 = window_before(b0, frames_[b0 - 1].time_s);
    const auto mean = [&](int j, std::size_t from, std::size_t to, Eigen::Vector3f& p, double& t) {
      p.setZero();
      t = 0;
      int k = 0;
      for (std::size_t i = from; i < to; ++i)
        if (known(frames_[i], j)) { p += frames_[i].p.col(j); t += frames_[i].time_s; ++k; }
      if (k) { p /= float(k); t /= k; }
      return k > 0;
    };
    Motion m;
    int n = 0;
    for (int j = 0; j < opt_.layout.joints; ++j) {
      Eigen::Vector3f pa, pb, pc;
      double ta = 0, tb = 0, tc = 0;
      if (!mean(j, b0, frames_.size(), pb, tb)) continue;
      if (mean(j, a0, a1, pa, ta) && tb > ta) {
        m.mean += (pb - pa).norm() / float(tb - ta);
        ++n;
      }
      if (mean(j, c0, b0, pc, tc) && tb > tc) m.fastest = std::max(m.fastest, (pb - pc).norm() / float(tb - tc));
    }
    if (!n) return std::nullopt;
    m.mean /= float(n);
    return m;
  }

  /// True while an object-event segment covers the newest frame (from its
  /// event to its end; pending segments are erased once classified): a
  /// person holding a cup at the mouth is drinking, not idle.
  [[nodiscard]] bool interacting() const {
    const double now = frames_.back().time_s;
    for (const auto& p : pending_)
      if (p.event_s <= now) return true;  // start_s only moves later than the event
    return false;
  }

  void emit_idle(std::vector<StreamDetection>& out) {
    StreamDetection d;
    d.action = "idle";
    d.trigger = SegmentTrigger::idle;
    d.start_s = *idle_start_;
    d.end_s = frames_.back().time_s;
    d.start_frame = idle_frame_;
    d.end_frame = frames_.back().index + 1;
    out.push_back(d);
    idle_reported_ = true;
  }

  void motion_rules(std::vector<StreamDetection>& out) {
    const auto& f = frames_.back();
    // (b1) no motion: idle once it has lasted idle_min_s; one detection per still period.
    if (interacting()) {
      idle_start_.reset();  // the still period ends
    } else if (const auto v = motion()) {
      if (v->mean < opt_.idle_speed_mps && !(opt_.idle_joint_speed_mps > 0 && v->fastest >= opt_.idle_joint_speed_mps)) {
        if (!idle_start_) { idle_start_ = f.time_s; idle_frame_ = f.index; idle_reported_ = false; }
        else if (!idle_reported_ && f.time_s - *idle_start_ >= opt_.idle_min_s) emit_idle(out);
      } else {
        idle_start_.reset();
      }
    }
    // (b2) torso height along `up` compared with height_window_s ago.
    const int torso = opt_.layout.torso;
    if (!known(f, torso)) return;
    const float h = opt_.layout.up.normalized().dot(f.p.col(torso));
    heights_.push_back({f.time_s, h, f.index});
    while (!heights_.empty() && heights_.front().t < f.time_s - opt_.height_window_s) heights_.pop_front();
    if (f.time_s < height_block_until_ || heights_.size() < 3) return;
    if (heights_.back().t - heights_.front().t < 0.8 * opt_.height_window_s) return;
    const float dh = h - heights_.front().h;
    // A second change in the same direction counts only once the height has
    // been steady for a window: a tall person sitting down can drop twice
    // the threshold in one movement.
    if (!height_settled_) {
      const auto [lo, hi] = std::minmax_element(heights_.begin(), heights_.end(),
                                                [](const Height& a, const Height& b) { return a.h < b.h; });
      height_settled_ = hi->h - lo->h < 0.5f * opt_.height_change_m;
    }
    const int dir = dh < 0 ? -1 : 1;
    if (std::abs(dh) >= opt_.height_change_m && (height_settled_ || dir != last_height_dir_)) {
      StreamDetection d;
      d.action = dh < 0 ? "stand_to_sit" : "sit_to_stand";
      d.trigger = SegmentTrigger::height_change;
      // The change starts where the height first left the old level by 10 % of the threshold.
      std::size_t k = 0;
      while (k + 1 < heights_.size() && std::abs(heights_[k].h - heights_.front().h) < 0.1f * opt_.height_change_m) ++k;
      d.start_s = heights_[k > 0 ? k - 1 : 0].t;
      d.start_frame = heights_[k > 0 ? k - 1 : 0].frame;
      d.end_s = f.time_s;
      d.end_frame = f.index + 1;
      out.push_back(d);
      height_block_until_ = f.time_s + opt_.height_window_s;
      heights_.clear();
      last_height_dir_ = dir;
      height_settled_ = false;
    }
  }

  void geometric(std::vector<StreamDetection>&) {
    const auto& f = frames_.back();
    const auto& L = opt_.layout;
    bool near = false;
    if (known(f, L.head))
      for (int hand : {L.left_hand, L.right_hand})
        if (known(f, hand) && (f.p.col(hand) - f.p.col(L.head)).norm() < opt_.hand_face_m) near = true;
    for (auto& p : pending_) {
      if (p.face) continue;
      if (near && f.time_s >= p.start_s) {
        p.face = true;
        if (p.waiting_for_face) {
          // (c) Place the segment on the hand-to-mouth movement.
          p.start_s = std::max(p.start_s, f.time_s - opt_.hand_face_lead_s);
          p.trigger = SegmentTrigger::hand_near_face;
          p.waiting_for_face = false;
        }
      } else if (p.waiting_for_face && f.time_s > p.start_s + opt_.hand_face_wait_s) {
        p.waiting_for_face = false;  // no hand near the face: keep the event start
      }
    }
  }

  void complete_segments(std::vector<StreamDetection>& out, bool at_end) {
    if (frames_.empty()) return;
    const double now = frames_.back().time_s;
    for (auto it = pending_.begin(); it != pending_.end();) {
      const bool ready = !it->waiting_for_face && now >= it->start_s + it->length_s;
      if (!ready && !at_end) { ++it; continue; }
      classify_segment(*it, out);
      it = pending_.erase(it);
    }
  }

  /// The buffered frames in [t0, t1] as a repaired sequence, or nullopt.
  std::optional<JointSequence> window(double t0, double t1, std::int64_t& first, std::int64_t& last) {
    JointSequence s(opt_.layout.joints, 0);
    first = -1;
    for (const auto& f : frames_)
      if (f.time_s >= t0 - 1e-9 && f.time_s <= t1 + 1e-9) {
        if (first < 0) first = f.index;
        last = f.index;
        s.push_back(f.p, f.c);
      }
    if (s.frames() < opt_.min_frames) return std::nullopt;
    // The classifier was trained at train_fps: resample to that rate.
    const double dur = double(s.frames()) / std::max(fps_, 1e-6);
    const auto target = std::max<Eigen::Index>(opt_.min_frames, Eigen::Index(std::lround(dur * opt_.train_fps)));
    try {
      repair(s, {.min_confidence = 0.f, .min_known_fraction = 0.5f});
    } catch (const InputError&) {
      return std::nullopt;
    }
    if (s.frames() < opt_.min_frames) return std::nullopt;
    return resample(s, target);
  }

  void classify_segment(const Pending& p, std::vector<StreamDetection>& out) {
    std::int64_t first = 0, last = 0;
    auto s = window(p.start_s, p.start_s + p.length_s, first, last);
    if (!s) { ++dropped_; return; }
    const std::span<const int> allowed(p.rule->classes);
    const auto pred = clf_->classify_among(*s, allowed);
    if (pred.label < 0) { ++dropped_; return; }
    StreamDetection d;
    d.label = pred.label;
    d.action = !p.rule->action.empty() ? p.rule->action : class_name(pred.label);
    d.trigger = p.trigger;
    d.ratio = pred.ratio();
    d.object_id = p.object_id;
    d.hand_near_face = p.face;
    d.start_s = p.start_s;
    d.end_s = p.start_s + p.length_s;
    d.start_frame = first;
    d.end_frame = last + 1;
    out.push_back(d);
  }

  void sliding(std::vector<StreamDetection>& out) {
    if (!opt_.sliding_window) return;
    const double now = frames_.back().time_s;
    if (now < next_slide_s_) return;
    next_slide_s_ = now + opt_.hop_s;
    const double len = opt_.window_s > 0 ? opt_.window_s : mean_all_frames_ / opt_.train_fps;
    if (now - frames_.front().time_s < len) return;  // not enough history yet: wait
    std::int64_t first = 0, last = 0;
    auto s = window(now - len, now, first, last);
    if (!s) { ++dropped_; return; }
    const auto pred = (*clf_)(*s);
    StreamDetection d;
    d.label = pred.label;
    d.action = class_name(pred.label);
    d.trigger = SegmentTrigger::sliding_window;
    d.ratio = pred.ratio();
    d.start_s = now - len;
    d.end_s = now;
    d.start_frame = first;
    d.end_frame = last + 1;
    out.push_back(d);
  }

  [[nodiscard]] std::string class_name(int c) const {
    if (c >= 0 && c < int(opt_.class_names.size())) return opt_.class_names[std::size_t(c)];
    return "class_" + std::to_string(c);
  }

  struct Height {
    double t;
    float h;
    std::int64_t frame;
  };
  const Classifier* clf_;
  ActionStreamOptions opt_;
  double mean_all_frames_ = 0;
  std::deque<Frame> frames_;
  std::deque<Height> heights_;
  std::vector<Pending> pending_;
  std::int64_t next_frame_ = 0;
  double fps_ = 30;
  std::optional<double> idle_start_;
  std::int64_t idle_frame_ = 0;
  bool idle_reported_ = false;
  double height_block_until_ = -1e300;
  int last_height_dir_ = 0;      ///< -1 after stand_to_sit, +1 after sit_to_stand, 0 before any
  bool height_settled_ = true;   ///< the height has been steady since the last change
  double next_slide_s_ = -1e300;
  std::size_t dropped_ = 0;
};

}  // namespace hamon::action
