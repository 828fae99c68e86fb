#pragma once
/// \file
/// Key-frame tracking of the small objects of a workspace (seed 7.2). The
/// clusters present when monitoring starts form the key frame; each new frame
/// is matched to it by cluster position and size. A key-frame object left
/// unmatched for `missing_time_s` was picked up by the user; a new cluster that
/// stays in place for `appear_time_s` was put back (when its shape and size
/// match an object picked up earlier, most recent first) or is a new object.
/// Eigen only: the clusters come from workspace.hpp or any other segmenter.
#include <Eigen/Core>
#include <algorithm>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/monitor/workspace_event.hpp"

namespace hamon::monitor {

/// Position and size of one object cluster.
struct ClusterShape {
  Eigen::Vector3f centroid_m = Eigen::Vector3f::Zero();  ///< cloud frame (metres)
  /// Footprint extents on the supporting plane, larger first, then the height (metres).
  Eigen::Vector3f extent_m = Eigen::Vector3f::Zero();
  int points = 0;
  std::string label = "unknown";  ///< recogniser output
  bool touches_person = false;    ///< next to the person's mask: maybe held (find_clusters sets it)
};

/// Options of KeyFrameTracker.
struct KeyFrameOptions {
  float match_distance_m = 0.05f;   ///< max centroid distance of a match
  float size_tolerance = 0.35f;     ///< max relative extent difference of a match
  float size_slack_m = 0.02f;       ///< absolute slack on extents (small objects, sensor noise)
  double missing_time_s = 1.0;      ///< unmatched this long: picked up
  double appear_time_s = 1.0;       ///< a new cluster in place this long: put back / new
  double forget_time_s = 0.3;       ///< a candidate unseen this long is dropped (passing clutter)
  double free_time_s = 0.3;         ///< a new cluster must be clear of the person this long before it is confirmed
  float same_object_tolerance = 0.3f;  ///< max relative extent difference to call a new cluster a put-back object

  void validate() const {
    if (!(match_distance_m > 0)) throw ConfigError("KeyFrameOptions::match_distance_m", "> 0 (metres)");
    if (!(size_tolerance >= 0)) throw ConfigError("KeyFrameOptions::size_tolerance", ">= 0");
    if (!(size_slack_m >= 0)) throw ConfigError("KeyFrameOptions::size_slack_m", ">= 0 (metres)");
    if (!(missing_time_s >= 0) || !(appear_time_s >= 0) || !(forget_time_s >= 0) || !(free_time_s >= 0))
      throw ConfigError("KeyFrameOptions::*_time_s", "times >= 0 (seconds)");
    if (!(same_object_tolerance >= 0)) throw ConfigError("KeyFrameOptions::same_object_tolerance", ">= 0");
  }
};

/// An object of the key frame, or one picked up and not yet put back.
struct TrackedObject {
  int id = -1;
  ClusterShape shape;
  double last_seen_s = 0;
  double first_missing_s = -1;  ///< first frame it went unmatched, -1 while matched
  double free_since_s = 0;      ///< candidates: last frame it touched the person (ClusterShape::touches_person)
  double occluded_s = 0;        ///< time unmatched but not seen gone (update's `occluded`) since first_missing_s
  /// Candidates: the fullest view clear of the person (most points). A far
  /// object's views come and go in pieces; the fullest one names it and is
  /// compared with the objects picked up.
  ClusterShape best_view = {};
  /// Recogniser labels of the frames that matched it: its label is the most
  /// frequent, so one noisy first view does not name the object for good.
  std::map<std::string, int> label_votes = {};
  void vote(const std::string& label) {
    const int n = ++label_votes[label];
    if (n > label_votes[shape.label]) shape.label = label;
  }
};

class KeyFrameTracker {
 public:
  explicit KeyFrameTracker(const KeyFrameOptions& opt = {}) : opt_(opt) { opt_.validate(); }

  /// Feeds one frame's clusters at `time_s` (seconds, increasing); returns the
  /// events it confirms. The first call sets the key frame and returns none.
  /// `occluded`, when given, has one flag per key_frame() object (in that
  /// order, before this update): true when its place is not seen empty (a
  /// hand over it, a person passing in front, the object merged with a hand
  /// into another cluster; see hidden_from_camera in table_top_watcher.hpp).
  /// Such an unmatched object cannot be seen to be gone, so that frame's
  /// time does not count toward missing_time_s.
  std::vector<WorkspaceEvent> update(double time_s, const std::vector<ClusterShape>& clusters,
                                     const std::vector<bool>& occluded = {}) {
    if (started_ && time_s < last_time_) throw InputError("KeyFrameTracker::update: time went backwards");
    if (!occluded.empty() && occluded.size() != key_.size())
      throw InputError("KeyFrameTracker::update: " + std::to_string(occluded.size()) + " occlusion flags for " +
                       std::to_string(key_.size()) + " key-frame objects");
    const double dt = started_ ? time_s - last_time_ : 0.0;
    std::vector<WorkspaceEvent> events;
    if (!started_) {
      started_ = true;
      last_time_ = time_s;
      // Largest first; a cluster within match_distance_m of one already kept
      // is another view of the same object (a cup's front and its inside
      // back wall, split by a depth step), not a second object.
      std::vector<std::size_t> order(clusters.size());
      for (std::size_t c = 0; c < order.size(); ++c) order[c] = c;
      std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return clusters[a].points > clusters[b].points; });
      for (std::size_t c : order) {
        if (near_key(clusters[c].centroid_m)) continue;
        key_.push_back({next_id_++, clusters[c], time_s, -1});
        key_.back().vote(clusters[c].label);
      }
      return events;
    }
    last_time_ = time_s;
    std::vector<bool> used(clusters.size(), false);
    // Key-frame objects take their best match first (greedy on distance).
    const auto pairs = matches(key_, clusters);
    std::vector<bool> key_matched(key_.size(), false);
    for (const auto& [k, c] : pairs) {
      if (key_matched[k] || used[c]) continue;
      key_matched[k] = used[c] = true;
      key_[k].vote(clusters[c].label);
      key_[k].last_seen_s = time_s;
      key_[k].first_missing_s = -1;
      key_[k].occluded_s = 0;
    }
    std::vector<bool> hidden = occluded;
    hidden.resize(key_.size(), false);
    for (std::size_t k = 0; k < key_.size();) {
      TrackedObject& o = key_[k];
      if (!key_matched[k]) {
        if (o.first_missing_s < 0) o.first_missing_s = time_s, o.occluded_s = 0;
        else if (hidden[k]) o.occluded_s += dt;
        if (time_s - o.first_missing_s - o.occluded_s >= opt_.missing_time_s) {
          events.push_back(make(EventKind::picked_up, o.first_missing_s, time_s, o.id, o.shape));
          picked_.push_back(o);
          key_.erase(key_.begin() + std::ptrdiff_t(k));
          key_matched.erase(key_matched.begin() + std::ptrdiff_t(k));
          hidden.erase(hidden.begin() + std::ptrdiff_t(k));
          continue;
        }
      }
      ++k;
    }
    // Unmatched clusters feed the candidates of new objects, except those
    // within match_distance_m of a key-frame object: another view or part of
    // it (see the key frame above), or it merged with a hand.
    std::vector<ClusterShape> fresh;
    for (std::size_t c = 0; c < clusters.size(); ++c)
      if (!used[c] && !near_key(clusters[c].centroid_m)) fresh.push_back(clusters[c]);
    std::vector<bool> cand_seen(cand_.size(), false), fresh_used(fresh.size(), false);
    for (std::size_t c = 0; c < fresh.size(); ++c) {
      int best = -1;
      float best_d = opt_.match_distance_m;
      for (std::size_t k = 0; k < cand_.size(); ++k) {
        const float d = (cand_[k].shape.centroid_m - fresh[c].centroid_m).norm();
        if (!cand_seen[k] && d < best_d) best_d = d, best = int(k);
      }
      if (best >= 0) {
        auto& cd = cand_[std::size_t(best)];
        cand_seen[std::size_t(best)] = true;
        cd.shape = fresh[c];  // the latest view: a hand leaving uncovers the whole object
        if (!fresh[c].touches_person && fresh[c].points > cd.best_view.points) cd.best_view = fresh[c];
        cd.last_seen_s = time_s;
        if (fresh[c].touches_person) cd.free_since_s = time_s;
        fresh_used[c] = true;
      }
    }
    for (std::size_t c = 0; c < fresh.size(); ++c)
      if (!fresh_used[c]) {
        cand_.push_back({-1, fresh[c], time_s, time_s, fresh[c].touches_person ? time_s : -1e300});
        if (!fresh[c].touches_person) cand_.back().best_view = fresh[c];
        cand_seen.push_back(true);
      }
    for (std::size_t k = 0; k < cand_.size();) {
      TrackedObject& cd = cand_[k];  // first_missing_s holds the candidate's first sighting
      if (time_s - cd.last_seen_s > opt_.forget_time_s) {
        cand_.erase(cand_.begin() + std::ptrdiff_t(k));
        cand_seen.erase(cand_seen.begin() + std::ptrdiff_t(k));
        continue;
      }
      // Confirmed once in place for appear_time_s and, when a mask is given,
      // free of the person for free_time_s: a hand resting on the table whose
      // mask was lost stays next to the rest of the person and is no object.
      if (cand_seen[k] && near_key(cd.shape.centroid_m)) {  // e.g. a second view of an object confirmed this frame
        cand_.erase(cand_.begin() + std::ptrdiff_t(k));
        cand_seen.erase(cand_seen.begin() + std::ptrdiff_t(k));
        continue;
      }
      if (cand_seen[k] && time_s - cd.first_missing_s >= opt_.appear_time_s && time_s - cd.free_since_s >= opt_.free_time_s) {
        const ClusterShape& view = cd.best_view.points > 0 ? cd.best_view : cd.shape;
        const int match = best_picked(view);
        TrackedObject obj;
        if (match >= 0) {
          obj = picked_[std::size_t(match)];
          obj.shape.centroid_m = view.centroid_m;
          obj.shape.extent_m = view.extent_m;
          obj.shape.points = view.points;
          picked_.erase(picked_.begin() + match);
          events.push_back(make(EventKind::put_back, cd.first_missing_s, time_s, obj.id, obj.shape));
        } else {
          obj = {next_id_++, view, time_s, -1};
          events.push_back(make(EventKind::new_object, cd.first_missing_s, time_s, obj.id, obj.shape));
        }
        obj.last_seen_s = time_s;
        obj.first_missing_s = -1;
        key_.push_back(obj);
        cand_.erase(cand_.begin() + std::ptrdiff_t(k));
        cand_seen.erase(cand_seen.begin() + std::ptrdiff_t(k));
        continue;
      }
      ++k;
    }
    return events;
  }

  [[nodiscard]] const std::vector<TrackedObject>& key_frame() const noexcept { return key_; }
  /// Objects picked up and not put back, oldest first.
  [[nodiscard]] const std::vector<TrackedObject>& picked_up() const noexcept { return picked_; }
  [[nodiscard]] const KeyFrameOptions& options() const noexcept { return opt_; }

  /// Whether two shapes have similar extents (relative tolerance plus slack).
  [[nodiscard]] bool similar_size(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float tol) const {
    for (int i = 0; i < 3; ++i)
      if (std::abs(a[i] - b[i]) > tol * std::max(a[i], b[i]) + opt_.size_slack_m) return false;
    return true;
  }

 private:
  std::vector<std::pair<std::size_t, std::size_t>> matches(const std::vector<TrackedObject>& objs,
                                                           const std::vector<ClusterShape>& cl) const {
    std::vector<std::tuple<float, std::size_t, std::size_t>> cand;
    for (std::size_t k = 0; k < objs.size(); ++k)
      for (std::size_t c = 0; c < cl.size(); ++c) {
        const float d = (objs[k].shape.centroid_m - cl[c].centroid_m).norm();
        if (d < opt_.match_distance_m && similar_size(objs[k].shape.extent_m, cl[c].extent_m, opt_.size_tolerance))
          cand.emplace_back(d, k, c);
      }
    std::sort(cand.begin(), cand.end());
    std::vector<std::pair<std::size_t, std::size_t>> out;
    for (const auto& [d, k, c] : cand) out.emplace_back(k, c);
    return out;
  }
  [[nodiscard]] bool near_key(const Eigen::Vector3f& p) const {
    for (const auto& o : key_)
      if ((o.shape.centroid_m - p).norm() < opt_.match_distance_m) return true;
    return false;
  }
  int best_picked(const ClusterShape& s) const {
    for (int i = int(picked_.size()) - 1; i >= 0; --i)  // the last object taken is the likeliest to return
      if (similar_size(picked_[std::size_t(i)].shape.extent_m, s.extent_m, opt_.same_object_tolerance)) return i;
    return -1;
  }
  static WorkspaceEvent make(EventKind k, double t, double reported, int id, const ClusterShape& s) {
    WorkspaceEvent e;
    e.kind = k;
    e.time_s = t;
    e.reported_s = reported;
    e.object_id = id;
    e.label = s.label;
    e.position_m = s.centroid_m;
    return e;
  }

  KeyFrameOptions opt_;
  bool started_ = false;
  double last_time_ = 0;
  int next_id_ = 0;
  std::vector<TrackedObject> key_, picked_, cand_;
};

}  // namespace hamon::monitor
