#pragma once
/// \file
/// Door events of a large articulated object over time (seed 7, 8.7.2): a
/// door state (from estimate_doors()) must hold for `hold_time_s` before it
/// counts, so a person passing in front (occluded) or a noisy frame does not
/// toggle it; a door open longer than `left_open_s` raises "left open" once.
#include <string>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/monitor/articulated_object.hpp"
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

}  // namespace hamon::monitor
