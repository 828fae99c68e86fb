#pragma once
/// \file
/// An object interaction event (seed sections 6.2.1 and 7.2): produced by the
/// `monitor` module when a tracked home object is picked up, put back, opened
/// or closed; consumed by the action stream segmenter as a probable action
/// start. Kept free of other hamon headers so `monitor` can include it alone.
#include <cstdint>
#include <string_view>

namespace hamon::action {

/// Kinds of home objects whose use starts an action (seed 6.2.1).
enum class ObjectKind : std::uint8_t { cup, glass, pillbox, plate, cupboard, fridge, drawer, door, other };

/// What happened to the object.
enum class ObjectEventType : std::uint8_t { picked_up, put_back, opened, closed, moved };

/// One event: when (seconds on the skeleton stream's clock), which object.
struct ObjectEvent {
  double time_s = 0;
  ObjectKind kind = ObjectKind::other;
  ObjectEventType type = ObjectEventType::moved;
  int object_id = -1;  ///< the monitor's object identifier, -1 if unknown
};

[[nodiscard]] constexpr std::string_view to_string(ObjectKind k) noexcept {
  switch (k) {
    case ObjectKind::cup: return "cup";
    case ObjectKind::glass: return "glass";
    case ObjectKind::pillbox: return "pillbox";
    case ObjectKind::plate: return "plate";
    case ObjectKind::cupboard: return "cupboard";
    case ObjectKind::fridge: return "fridge";
    case ObjectKind::drawer: return "drawer";
    case ObjectKind::door: return "door";
    case ObjectKind::other: return "other";
  }
  return "other";
}

[[nodiscard]] constexpr std::string_view to_string(ObjectEventType t) noexcept {
  switch (t) {
    case ObjectEventType::picked_up: return "picked_up";
    case ObjectEventType::put_back: return "put_back";
    case ObjectEventType::opened: return "opened";
    case ObjectEventType::closed: return "closed";
    case ObjectEventType::moved: return "moved";
  }
  return "moved";
}

}  // namespace hamon::action
