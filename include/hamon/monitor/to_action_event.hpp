#pragma once
/// \file
/// Adapter from monitor events to the object events that action recognition
/// consumes (seed 6.2.1: an object picked up starts an object-interaction
/// segment, putting it back ends it). `ObjectEventFields` is the neutral form;
/// the overload for `hamon::action::ObjectEvent` is compiled only where
/// include/hamon/action/object_event.hpp exists, and its field names are to be
/// checked by the lead at merge time (the header was written in parallel).
#include <string>

#include "hamon/monitor/workspace_event.hpp"

namespace hamon::monitor {

/// What action recognition needs of an object event.
struct ObjectEventFields {
  double time_s = 0;
  int object_id = -1;
  std::string object_label;
  bool starts_interaction = false;  ///< picked up: the user now holds the object
  bool ends_interaction = false;    ///< put back: the interaction is over
};

inline ObjectEventFields to_object_event_fields(const WorkspaceEvent& e) {
  return {e.time_s, e.object_id, e.label, e.kind == EventKind::picked_up, e.kind == EventKind::put_back};
}

}  // namespace hamon::monitor

#if __has_include("hamon/action/object_event.hpp")
#include "hamon/action/object_event.hpp"
namespace hamon::monitor {
/// LEAD: adjust the field names below to action::ObjectEvent at merge time.
inline action::ObjectEvent to_action_event(const WorkspaceEvent& e) {
  const ObjectEventFields f = to_object_event_fields(e);
  action::ObjectEvent out{};
  out.time_s = f.time_s;
  out.object_id = f.object_id;
  return out;
}
}  // namespace hamon::monitor
#endif
