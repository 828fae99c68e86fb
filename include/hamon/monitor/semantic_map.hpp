#pragma once
/// \file
/// The hierarchical semantic map of seed 7.1: rooms, large objects (pose,
/// supporting surface, hinged doors) and small objects with their current
/// parent large object. Moving a small object updates its parent; each object
/// keeps a history of past sightings, whose per-place frequencies answer
/// "where to look for a missing object". Saved and loaded as JSON
/// (nlohmann_json, available with hamon::opencv or hamon::pcl); malformed
/// files throw FileError naming the field.
#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/monitor/articulated_object.hpp"

namespace hamon::monitor {

struct Room {
  std::string id;
  std::string name;
};

/// A horizontal rectangle on a large object where small objects rest (body frame).
struct SupportingSurface {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();  ///< centre of the rectangle (body frame, metres)
  Eigen::Vector2d size_m = Eigen::Vector2d(1, 1);      ///< extent along body x and y (metres); normal is body z
};

struct LargeObject {
  std::string id;
  std::string name;
  std::string room;                                     ///< id of its room
  Eigen::Isometry3d world_T_object = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size_m = Eigen::Vector3d(1, 1, 1);    ///< body box from the origin corner (metres)
  std::optional<SupportingSurface> surface;
  std::vector<HingedDoor> doors;

  /// The articulated model of this object (seed 8.7.2).
  [[nodiscard]] ArticulatedObject articulated() const { return {name, size_m, doors}; }
};

/// One past sighting of a small object.
struct Sighting {
  std::string parent;                                  ///< large object id
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< world frame
  double time_s = 0;
};

struct SmallObject {
  std::string id;
  std::string name;
  std::string parent;  ///< current (last known) parent large object id
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double last_seen_s = 0;
  std::vector<Sighting> history;  ///< every sighting that placed it, oldest first
};

/// A place a small object has been found, with how often.
struct PlaceFrequency {
  std::string parent;
  int count = 0;
  double frequency = 0;  ///< count / sightings of this object
  Eigen::Vector3d last_position_m = Eigen::Vector3d::Zero();
  double last_seen_s = 0;
};

class SemanticMap {
 public:
  void add_room(Room r) {
    if (r.id.empty()) throw InputError("SemanticMap::add_room: empty room id");
    if (rooms_.count(r.id)) throw InputError("SemanticMap::add_room: duplicate room id '" + r.id + "'");
    rooms_.emplace(r.id, std::move(r));
  }
  void add_large_object(LargeObject o) {
    if (o.id.empty()) throw InputError("SemanticMap::add_large_object: empty id");
    if (!rooms_.count(o.room)) throw InputError("large object '" + o.id + "': unknown room '" + o.room + "'");
    if (large_.count(o.id)) throw InputError("SemanticMap::add_large_object: duplicate id '" + o.id + "'");
    o.articulated().validate();
    large_.emplace(o.id, std::move(o));
  }
  /// Adds a small object first seen on `parent` at `position_m` (world, metres).
  void add_small_object(const std::string& id, const std::string& name, const std::string& parent,
                        const Eigen::Vector3d& position_m, double time_s) {
    if (id.empty()) throw InputError("SemanticMap::add_small_object: empty id");
    if (small_.count(id)) throw InputError("SemanticMap::add_small_object: duplicate id '" + id + "'");
    require_large(parent, "small object '" + id + "'");
    SmallObject s{id, name, parent, position_m, time_s, {}};
    s.history.push_back({parent, position_m, time_s});
    small_.emplace(id, std::move(s));
  }
  /// A sighting of small object `id` on `parent`: updates its parent, position
  /// and history. Returns true when the parent changed (it was moved).
  bool observe(const std::string& id, const std::string& parent, const Eigen::Vector3d& position_m, double time_s) {
    SmallObject& s = small_at(id);
    require_large(parent, "sighting of '" + id + "'");
    const bool moved = s.parent != parent;
    s.parent = parent;
    s.position_m = position_m;
    s.last_seen_s = time_s;
    s.history.push_back({parent, position_m, time_s});
    return moved;
  }

  /// Places of object `id` by frequency of past sightings (most frequent
  /// first, ties by most recent).
  [[nodiscard]] std::vector<PlaceFrequency> place_frequencies(const std::string& id) const {
    const SmallObject& s = small_at(id);
    std::map<std::string, PlaceFrequency> m;
    for (const Sighting& h : s.history) {
      auto& p = m[h.parent];
      p.parent = h.parent;
      ++p.count;
      if (h.time_s >= p.last_seen_s || p.count == 1) p.last_seen_s = h.time_s, p.last_position_m = h.position_m;
    }
    std::vector<PlaceFrequency> out;
    for (auto& [k, v] : m) {
      v.frequency = double(v.count) / double(s.history.size());
      out.push_back(v);
    }
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
      return a.count != b.count ? a.count > b.count : a.last_seen_s > b.last_seen_s;
    });
    return out;
  }
  /// Where to look for object `id` when it is not at its last known place:
  /// the other places it has been seen, most frequent first, at most `k`.
  [[nodiscard]] std::vector<PlaceFrequency> likely_places(const std::string& id, std::size_t k = 3) const {
    auto all = place_frequencies(id);
    const std::string& current = small_at(id).parent;
    std::erase_if(all, [&](const PlaceFrequency& p) { return p.parent == current; });
    if (all.size() > k) all.resize(k);
    return all;
  }

  /// Small objects whose current parent is `large_id`.
  [[nodiscard]] std::vector<std::string> children_of(const std::string& large_id) const {
    std::vector<std::string> out;
    for (const auto& [id, s] : small_)
      if (s.parent == large_id) out.push_back(id);
    return out;
  }

  [[nodiscard]] const std::map<std::string, Room>& rooms() const noexcept { return rooms_; }
  [[nodiscard]] const std::map<std::string, LargeObject>& large_objects() const noexcept { return large_; }
  [[nodiscard]] const std::map<std::string, SmallObject>& small_objects() const noexcept { return small_; }
  [[nodiscard]] const LargeObject& large_object(const std::string& id) const {
    auto it = large_.find(id);
    if (it == large_.end()) throw InputError("SemanticMap: unknown large object '" + id + "'");
    return it->second;
  }
  [[nodiscard]] const SmallObject& small_object(const std::string& id) const { return small_at(id); }

  [[nodiscard]] nlohmann::json to_json() const;
  /// Parses a map; errors name `file` and the JSON field.
  static SemanticMap from_json(const nlohmann::json& j, const std::filesystem::path& file = "<json>");
  void save(const std::filesystem::path& path) const {
    std::ofstream f(path);
    if (!f) throw FileError(path, "cannot be written");
    f << to_json().dump(2) << '\n';
    if (!f) throw FileError(path, "write failed");
  }
  static SemanticMap load(const std::filesystem::path& path) {
    std::ifstream f(path);
    if (!f) throw FileError(path, "no such map file or not readable");
    nlohmann::json j;
    try {
      f >> j;
    } catch (const nlohmann::json::exception& e) {
      throw FileError(path, std::string("not valid JSON: ") + e.what());
    }
    return from_json(j, path);
  }

 private:
  void require_large(const std::string& id, const std::string& who) const {
    if (!large_.count(id)) throw InputError(who + ": unknown large object '" + id + "'");
  }
  SmallObject& small_at(const std::string& id) {
    auto it = small_.find(id);
    if (it == small_.end()) throw InputError("SemanticMap: unknown small object '" + id + "'");
    return it->second;
  }
  const SmallObject& small_at(const std::string& id) const { return const_cast<SemanticMap*>(this)->small_at(id); }

  std::map<std::string, Room> rooms_;
  std::map<std::string, LargeObject> large_;
  std::map<std::string, SmallObject> small_;
};

namespace detail {
using nlohmann::json;
inline json vec_json(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}
/// Field access with errors that name the file and the field path.
struct JsonReader {
  const std::filesystem::path& file;
  [[noreturn]] void fail(const std::string& field, const std::string& expected) const {
    throw FileError(file, "field '" + field + "': expected " + expected);
  }
  const json& member(const json& j, const std::string& parent, const char* key) const {
    const std::string field = parent.empty() ? key : parent + "." + key;
    if (!j.is_object()) fail(parent.empty() ? "<root>" : parent, "an object");
    auto it = j.find(key);
    if (it == j.end()) fail(field, "to be present");
    return *it;
  }
  std::string str(const json& j, const std::string& parent, const char* key) const {
    const json& v = member(j, parent, key);
    if (!v.is_string()) fail(parent + "." + key, "a string");
    return v.get<std::string>();
  }
  double num(const json& j, const std::string& parent, const char* key) const {
    const json& v = member(j, parent, key);
    if (!v.is_number()) fail(parent + "." + key, "a number");
    return v.get<double>();
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vec(const json& j, const std::string& parent, const char* key) const {
    const json& v = member(j, parent, key);
    if (!v.is_array() || v.size() != std::size_t(N)) fail(parent + "." + key, "an array of " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) {
      if (!v[std::size_t(i)].is_number()) fail(parent + "." + key, "an array of " + std::to_string(N) + " numbers");
      out[i] = v[std::size_t(i)].get<double>();
    }
    return out;
  }
  const json& array(const json& j, const std::string& parent, const char* key) const {
    const json& v = member(j, parent, key);
    if (!v.is_array()) fail(parent.empty() ? key : parent + "." + key, "an array");
    return v;
  }
};
}  // namespace detail

inline nlohmann::json SemanticMap::to_json() const {
  using detail::json;
  using detail::vec_json;
  json j;
  j["format"] = "hamon-semantic-map";
  j["version"] = 1;
  j["rooms"] = json::array();
  for (const auto& [id, r] : rooms_) j["rooms"].push_back({{"id", r.id}, {"name", r.name}});
  j["large_objects"] = json::array();
  for (const auto& [id, o] : large_) {
    const Eigen::Quaterniond q(o.world_T_object.linear());
    json lo = {{"id", o.id}, {"name", o.name}, {"room", o.room},
               {"pose", {{"t", vec_json(o.world_T_object.translation())}, {"q_wxyz", {q.w(), q.x(), q.y(), q.z()}}}},
               {"size_m", vec_json(o.size_m)}};
    if (o.surface) lo["surface"] = {{"center_m", vec_json(o.surface->center_m)}, {"size_m", vec_json(o.surface->size_m)}};
    lo["doors"] = json::array();
    for (const auto& d : o.doors)
      lo["doors"].push_back({{"name", d.name}, {"hinge_origin", vec_json(d.hinge_origin)}, {"hinge_axis", vec_json(d.hinge_axis)},
                             {"closed_dir", vec_json(d.closed_dir)}, {"width_m", d.width_m}, {"height_m", d.height_m},
                             {"max_angle_deg", d.max_angle_deg}});
    j["large_objects"].push_back(lo);
  }
  j["small_objects"] = json::array();
  for (const auto& [id, s] : small_) {
    json so = {{"id", s.id}, {"name", s.name}, {"parent", s.parent}, {"position_m", vec_json(s.position_m)},
               {"last_seen_s", s.last_seen_s}, {"history", json::array()}};
    for (const auto& h : s.history)
      so["history"].push_back({{"parent", h.parent}, {"position_m", vec_json(h.position_m)}, {"time_s", h.time_s}});
    j["small_objects"].push_back(so);
  }
  return j;
}

inline SemanticMap SemanticMap::from_json(const nlohmann::json& j, const std::filesystem::path& file) {
  const detail::JsonReader R{file};
  if (!j.is_object()) R.fail("<root>", "an object");
  if (R.str(j, "", "format") != "hamon-semantic-map") R.fail("format", "\"hamon-semantic-map\"");
  SemanticMap m;
  const auto& rooms = R.array(j, "", "rooms");
  for (std::size_t i = 0; i < rooms.size(); ++i) {
    const std::string f = "rooms[" + std::to_string(i) + "]";
    Room r{R.str(rooms[i], f, "id"), R.str(rooms[i], f, "name")};
    if (m.rooms_.count(r.id)) R.fail(f + ".id", "a unique room id");
    m.rooms_.emplace(r.id, r);
  }
  const auto& large = R.array(j, "", "large_objects");
  for (std::size_t i = 0; i < large.size(); ++i) {
    const std::string f = "large_objects[" + std::to_string(i) + "]";
    const auto& L = large[i];
    LargeObject o;
    o.id = R.str(L, f, "id");
    o.name = R.str(L, f, "name");
    o.room = R.str(L, f, "room");
    if (!m.rooms_.count(o.room)) R.fail(f + ".room", "the id of a room in 'rooms'");
    if (m.large_.count(o.id)) R.fail(f + ".id", "a unique large object id");
    const auto& pose = R.member(L, f, "pose");
    const Eigen::Vector4d q = R.vec<4>(pose, f + ".pose", "q_wxyz");
    if (!(q.norm() > 1e-9)) R.fail(f + ".pose.q_wxyz", "a non-zero quaternion");
    o.world_T_object.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    o.world_T_object.translation() = R.vec<3>(pose, f + ".pose", "t");
    o.size_m = R.vec<3>(L, f, "size_m");
    if (!(o.size_m.array() > 0).all()) R.fail(f + ".size_m", "sizes > 0");
    if (L.contains("surface")) {
      const auto& S = L["surface"];
      o.surface = SupportingSurface{R.vec<3>(S, f + ".surface", "center_m"), R.vec<2>(S, f + ".surface", "size_m")};
      if (!(o.surface->size_m.array() > 0).all()) R.fail(f + ".surface.size_m", "sizes > 0");
    }
    if (L.contains("doors")) {
      const auto& D = R.array(L, f, "doors");
      for (std::size_t k = 0; k < D.size(); ++k) {
        const std::string g = f + ".doors[" + std::to_string(k) + "]";
        HingedDoor d;
        d.name = R.str(D[k], g, "name");
        d.hinge_origin = R.vec<3>(D[k], g, "hinge_origin");
        d.hinge_axis = R.vec<3>(D[k], g, "hinge_axis");
        d.closed_dir = R.vec<3>(D[k], g, "closed_dir");
        d.width_m = R.num(D[k], g, "width_m");
        d.height_m = R.num(D[k], g, "height_m");
        d.max_angle_deg = R.num(D[k], g, "max_angle_deg");
        try {
          d.validate(g);
        } catch (const ConfigError& e) {
          R.fail(e.field(), "a valid door (" + std::string(e.what()) + ")");
        }
        o.doors.push_back(d);
      }
    }
    m.large_.emplace(o.id, o);
  }
  const auto& small = R.array(j, "", "small_objects");
  for (std::size_t i = 0; i < small.size(); ++i) {
    const std::string f = "small_objects[" + std::to_string(i) + "]";
    const auto& S = small[i];
    SmallObject s;
    s.id = R.str(S, f, "id");
    s.name = R.str(S, f, "name");
    s.parent = R.str(S, f, "parent");
    if (!m.large_.count(s.parent)) R.fail(f + ".parent", "the id of a large object in 'large_objects'");
    if (m.small_.count(s.id)) R.fail(f + ".id", "a unique small object id");
    s.position_m = R.vec<3>(S, f, "position_m");
    s.last_seen_s = R.num(S, f, "last_seen_s");
    const auto& H = R.array(S, f, "history");
    for (std::size_t k = 0; k < H.size(); ++k) {
      const std::string g = f + ".history[" + std::to_string(k) + "]";
      Sighting h{R.str(H[k], g, "parent"), R.vec<3>(H[k], g, "position_m"), R.num(H[k], g, "time_s")};
      if (!m.large_.count(h.parent)) R.fail(g + ".parent", "the id of a large object in 'large_objects'");
      s.history.push_back(h);
    }
    m.small_.emplace(s.id, s);
  }
  return m;
}

}  // namespace hamon::monitor
