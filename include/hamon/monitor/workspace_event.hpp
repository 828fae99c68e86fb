#pragma once
/// \file
/// Events of home-environment monitoring (seed 7.1-7.3): small objects picked
/// up, put back or new in a workspace, fallen objects, obstacles on a human
/// path and doors left open, with timestamps and object ids. Action
/// recognition (seed 6.2.1) consumes them through to_action_event.hpp.
#include <Eigen/Core>
#include <string>

namespace hamon::monitor {

enum class EventKind {
  picked_up,       ///< a key-frame object went missing from the workspace (7.2)
  put_back,        ///< a new cluster matches an object picked up earlier (7.2)
  new_object,      ///< a new cluster matches no object picked up (7.2)
  fallen_object,   ///< a new small cluster on the floor stayed still (7.3)
  path_obstacle,   ///< a changed cluster on the predicted human path (7.1.1)
  door_opened,     ///< a door of a large object turned open (7, 8.7.2)
  door_closed,     ///< ... turned closed
  door_left_open,  ///< ... stayed open longer than allowed
};

inline const char* to_string(EventKind k) {
  switch (k) {
    case EventKind::picked_up: return "picked_up";
    case EventKind::put_back: return "put_back";
    case EventKind::new_object: return "new_object";
    case EventKind::fallen_object: return "fallen_object";
    case EventKind::path_obstacle: return "path_obstacle";
    case EventKind::door_opened: return "door_opened";
    case EventKind::door_closed: return "door_closed";
    case EventKind::door_left_open: return "door_left_open";
  }
  return "?";
}

/// One monitoring event.
struct WorkspaceEvent {
  EventKind kind = EventKind::new_object;
  double time_s = 0;      ///< when the change happened (e.g. the first frame an object was missing)
  double reported_s = 0;  ///< when it was confirmed (time_s + the confirmation delay)
  int object_id = -1;     ///< tracker object id (small objects), door index (doors), -1 when none
  std::string label = "unknown";             ///< recogniser label, door name, or "small"/"large" for obstacles
  Eigen::Vector3f position_m = Eigen::Vector3f::Zero();  ///< centroid in the cloud frame (metres)
  double value = 0;       ///< door angle (degrees) or obstacle extent (metres)
};

}  // namespace hamon::monitor
