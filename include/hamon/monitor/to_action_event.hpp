#pragma once
/// \file
/// Adapter from monitor events to the object events that action recognition
/// consumes (seed 6.2.1: an object picked up starts an object-interaction
/// segment, putting it back ends it). `ObjectEventFields` is a neutral form;
/// `to_action_event` gives `hamon::action::ObjectEvent` (a header with no
/// other hamon dependency, so this adds nothing to `monitor`'s needs).
#include <optional>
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

#include "hamon/action/object_event.hpp"
namespace hamon::monitor {

/// The object kind from a recogniser's label ("cup", "pillbox", ...; "other" when unknown).
inline action::ObjectKind object_kind_of(const std::string& label) {
  using K = action::ObjectKind;
  for (K k : {K::cup, K::glass, K::pillbox, K::plate, K::cupboard, K::fridge, K::drawer, K::door})
    if (label == action::to_string(k)) return k;
  return K::other;
}

/// A monitor event as action recognition's object event; events that do not
/// start or end an interaction (fallen objects, obstacles) give nullopt.
inline std::optional<action::ObjectEvent> to_action_event(const WorkspaceEvent& e) {
  using T = action::ObjectEventType;
  action::ObjectEvent out;
  out.time_s = e.time_s;
  out.object_id = e.object_id;
  out.kind = object_kind_of(e.label);
  switch (e.kind) {
    case EventKind::picked_up: out.type = T::picked_up; break;
    case EventKind::put_back: out.type = T::put_back; break;
    case EventKind::new_object: out.type = T::moved; break;
    case EventKind::door_opened: out.type = T::opened; break;
    case EventKind::door_closed: out.type = T::closed; break;
    default: return std::nullopt;
  }
  return out;
}

}  // namespace hamon::monitor
