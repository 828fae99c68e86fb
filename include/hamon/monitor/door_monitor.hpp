#pragma once
/// \file
/// Door events of a large articulated object over time (seed 7, 8.7.2): a
/// door state (from estimate_doors()) must hold for `hold_time_s` before it
/// counts, so a person passing in front (occluded) or a noisy frame does not
/// toggle it; a door open longer than `left_open_s` raises "left open" once.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/monitor/articulated_object.hpp"
#include "hamon/monitor/semantic_map.hpp"
#include "hamon/monitor/workspace_event.hpp"

namespace hamon::monitor {

struct DoorMonitorOptions {
  double hold_time_s = 0.5;   ///< a new state must persist this long
  double left_open_s = 10.0;  ///< open this long: door_left_open
  void validate() const {
    if (!(hold_time_s >= 0)) throw ConfigError("DoorMonitorOptions::hold_time_s", ">= 0 (seconds)");
    if (!(left_open_s > 0)) throw ConfigError("DoorMonitorOptions::left_open_s", "> 0 (seconds)");
  }
};

class DoorMonitor {
 public:
  DoorMonitor(std::vector<std::string> door_names, const DoorMonitorOptions& opt = {})
      : opt_(opt), names_(std::move(door_names)), doors_(names_.size()) {
    opt_.validate();
  }

  /// Feeds the estimates of one frame (one per door, in order); returns events.
  std::vector<WorkspaceEvent> update(double time_s, const std::vector<DoorEstimate>& est) {
    if (est.size() != doors_.size())
      throw InputError("DoorMonitor::update: " + std::to_string(est.size()) + " estimates for " +
                       std::to_string(doors_.size()) + " doors");
    std::vector<WorkspaceEvent> ev;
    for (std::size_t i = 0; i < est.size(); ++i) {
      State& s = doors_[i];
      const DoorState obs = est[i].state;
      if (obs == DoorState::occluded) continue;  // no evidence either way
      if (!s.known) {
        s = {true, obs, obs, time_s, time_s, false};
        continue;
      }
      if (obs != s.pending) s.pending = obs, s.pending_since = time_s;
      if (s.pending != s.state && time_s - s.pending_since >= opt_.hold_time_s) {
        s.state = s.pending;
        s.since = s.pending_since;
        s.left_open_reported = false;
        ev.push_back(make(s.state == DoorState::open ? EventKind::door_opened : EventKind::door_closed, s.since, time_s, i,
                          est[i].angle_deg));
      }
      if (s.state == DoorState::open && !s.left_open_reported && time_s - s.since >= opt_.left_open_s) {
        s.left_open_reported = true;
        ev.push_back(make(EventKind::door_left_open, s.since + opt_.left_open_s, time_s, i, est[i].angle_deg));
      }
    }
    return ev;
  }

 private:
  struct State {
    bool known = false;
    DoorState state = DoorState::closed, pending = DoorState::closed;
    double since = 0, pending_since = 0;
    bool left_open_reported = false;
  };
  WorkspaceEvent make(EventKind k, double t, double rep, std::size_t i, double angle) const {
    WorkspaceEvent e;
    e.kind = k;
    e.time_s = t;
    e.reported_s = rep;
    e.object_id = int(i);
    e.label = names_[i];
    e.value = angle;
    return e;
  }
  DoorMonitorOptions opt_;
  std::vector<std::string> names_;
  std::vector<State> doors_;
};

/// Options of DoorWatcher.
struct DoorWatcherOptions {
  ArticulatedOptions model;    ///< registration and door-angle estimation
  DoorMonitorOptions monitor;  ///< hold time, "left open" time
  /// Points farther than this from the object's box (plus its doors' reach)
  /// are dropped before registration (metres).
  double crop_margin_m = 0.15;
  /// Refine the map's pose of the object on every update (ICP-like
  /// registration of the body box); false keeps the map pose.
  bool register_pose = true;
  void validate() const {
    model.validate();
    monitor.validate();
    if (!(crop_margin_m >= 0)) throw ConfigError("DoorWatcherOptions::crop_margin_m", ">= 0 (metres)");
  }
};

/// A large articulated object of the semantic map watched in a camera
/// stream (seed 7, 8.7.2): per frame, the object's points (the person's
/// pixels removed) register the body box from its map pose, the doors'
/// angles are estimated, and DoorMonitor turns the states into events.
class DoorWatcher {
 public:
  explicit DoorWatcher(LargeObject object, const DoorWatcherOptions& opt = {})
      : opt_((opt.validate(), opt)), object_(std::move(object)), model_(object_.articulated()), monitor_(names(object_), opt_.monitor) {
    model_.validate();
    if (model_.doors.empty()) throw ConfigError("DoorWatcher object '" + object_.id + "'", "a large object with at least one door");
  }

  /// One frame: `points` is an organised cloud (3 x W*H, cloud frame, NaN
  /// where there is no reading, see organised_cloud()), `person` the
  /// person's mask of the same size (may be empty), `cloud_T_world` the
  /// inverse of the camera pose. Returns this frame's door events.
  template <class Derived>
  std::vector<WorkspaceEvent> update(double time_s, const Eigen::DenseBase<Derived>& points, MaskView person,
                                     const Eigen::Isometry3d& cloud_T_world) {
    if (!person.empty() && std::size_t(points.cols()) != person.size())
      throw InputError("DoorWatcher::update: a mask of " + std::to_string(person.size()) + " pixels for " +
                       std::to_string(points.cols()) + " points");
    const Eigen::Isometry3d cloud_T_body = cloud_T_world * object_.world_T_object;
    const Eigen::Isometry3d body_T_cloud = cloud_T_body.inverse();
    double reach = 0;
    for (const auto& d : model_.doors) reach = std::max(reach, d.width_m);
    const Eigen::Vector3d lo = Eigen::Vector3d::Constant(-reach - opt_.crop_margin_m);
    const Eigen::Vector3d hi = model_.size_m + Eigen::Vector3d::Constant(reach + opt_.crop_margin_m);
    crop_.resize(3, points.cols());
    Eigen::Index n = 0;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      if (!person.empty() && person(int(i % person.width()), int(i / person.width()))) continue;
      const Eigen::Vector3d p = points.derived().col(i).template cast<double>();
      if (!p.allFinite()) continue;
      const Eigen::Vector3d q = body_T_cloud * p;
      if ((q.array() < lo.array()).any() || (q.array() > hi.array()).any()) continue;
      crop_.col(n++) = p;
    }
    const auto pts = crop_.leftCols(n);
    pose_ = cloud_T_body;
    if (opt_.register_pose && n > 0) {
      const Registration r = register_articulated(model_, cloud_T_body, pts, opt_.model);
      if (r.used_points >= opt_.model.min_points) pose_ = r.cloud_T_body;
    }
    last_ = estimate_doors(model_, pose_, pts, opt_.model);
    return monitor_.update(time_s, last_);
  }

  /// The door estimates of the last update, one per door.
  [[nodiscard]] const std::vector<DoorEstimate>& doors() const noexcept { return last_; }
  /// The object's pose in the cloud frame used by the last update.
  [[nodiscard]] const Eigen::Isometry3d& cloud_T_body() const noexcept { return pose_; }
  [[nodiscard]] const LargeObject& object() const noexcept { return object_; }

 private:
  static std::vector<std::string> names(const LargeObject& o) {
    std::vector<std::string> n;
    for (const auto& d : o.doors) n.push_back(d.name);
    return n;
  }
  DoorWatcherOptions opt_;
  LargeObject object_;
  ArticulatedObject model_;
  DoorMonitor monitor_;
  Eigen::Matrix3Xd crop_;
  Eigen::Isometry3d pose_ = Eigen::Isometry3d::Identity();
  std::vector<DoorEstimate> last_;
};

}  // namespace hamon::monitor
