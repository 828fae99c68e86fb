#pragma once
/// \file
/// Fallen objects (seed 7.3) and changes on a human path (seed 7.1.1),
/// component hamon::pcl. The floor is the dominant plane farthest from the
/// camera (or, given the world's up direction, the lowest one); the
/// workspace is a band above it (30 cm for fallen objects, 0-40 cm for path
/// changes). The band of a reference frame, person removed by a mask, goes
/// into an octree; every later frame is diffed against it (hamon::octree),
/// the appeared points are clustered (PCL), and a cluster that stays still
/// for `still_time_s` becomes a fallen-object candidate, or a path obstacle
/// (small or large) when it lies on the predicted path polyline.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/detect/components.hpp"
#include "hamon/monitor/detail/pcl_steps.hpp"
#include "hamon/monitor/keyframe_tracker.hpp"
#include "hamon/monitor/workspace.hpp"
#include "hamon/monitor/workspace_event.hpp"
#include "hamon/octree.hpp"

namespace hamon::monitor {

/// Options of FloorMonitor.
struct FloorMonitorOptions {
  float plane_threshold_m = 0.02f;   ///< RANSAC inlier distance of the floor
  int ransac_iterations = 300;
  int max_planes = 4;                ///< planes extracted to choose the floor from
  float min_plane_fraction = 0.08f;  ///< a candidate plane holds at least this share of the points
  int max_fit_points = 20000;        ///< RANSAC runs on at most this many points
  /// World up in the cloud frame; when set the floor is the lowest plane whose
  /// normal is within max_tilt_deg of it, else the plane farthest from the camera.
  std::optional<Eigen::Vector3f> up;
  float max_tilt_deg = 20.0f;
  float min_height_m = 0.025f;       ///< band above the floor: from (floor noise) ...
  float max_height_m = 0.30f;        ///< ... to (30 cm: 7.3; use 0.4 for path changes, 7.1.1)
  double leaf_size_m = 0.02;         ///< octree leaf of the change detection
  std::uint32_t min_points_per_leaf = 2;
  float cluster_tolerance_m = 0.04f;
  int min_cluster_points = 25;
  int mask_dilate_px = 4;
  double still_time_s = 1.0;         ///< a new cluster still this long is reported
  float still_tolerance_m = 0.03f;   ///< centroid drift allowed while "still"
  double forget_time_s = 0.3;        ///< a candidate unseen this long is dropped
  float large_extent_m = 0.30f;      ///< footprint above this: a large object
  float path_half_width_m = 0.30f;   ///< corridor of the predicted path
  /// Changed clusters whose footprints on the floor come within this of each
  /// other are one object (0: off). The band [0, 0.4] m of 7.1.1 cuts a chair
  /// or a table to its legs, 30-40 cm apart; without grouping a chair moved
  /// onto the path was four "small" obstacles (and a fallen object).
  float group_distance_m = 0.40f;

  void validate() const {
    if (!(plane_threshold_m > 0)) throw ConfigError("FloorMonitorOptions::plane_threshold_m", "> 0 (metres)");
    if (ransac_iterations < 1 || max_planes < 1) throw ConfigError("FloorMonitorOptions::ransac_iterations/max_planes", ">= 1");
    if (!(min_plane_fraction > 0 && min_plane_fraction < 1)) throw ConfigError("FloorMonitorOptions::min_plane_fraction", "in (0, 1)");
    if (max_fit_points < 100) throw ConfigError("FloorMonitorOptions::max_fit_points", ">= 100");
    if (up && !(std::abs(up->norm() - 1) < 1e-3f)) throw ConfigError("FloorMonitorOptions::up", "a unit vector");
    if (!(min_height_m >= 0 && max_height_m > min_height_m))
      throw ConfigError("FloorMonitorOptions::min_height_m/max_height_m", "0 <= min < max (metres)");
    if (!(leaf_size_m > 0)) throw ConfigError("FloorMonitorOptions::leaf_size_m", "> 0 (metres)");
    if (min_points_per_leaf < 1) throw ConfigError("FloorMonitorOptions::min_points_per_leaf", ">= 1");
    if (!(cluster_tolerance_m > 0) || min_cluster_points < 1)
      throw ConfigError("FloorMonitorOptions::cluster_*", "tolerance > 0 and min points >= 1");
    if (mask_dilate_px < 0) throw ConfigError("FloorMonitorOptions::mask_dilate_px", ">= 0");
    if (!(still_time_s >= 0) || !(forget_time_s >= 0)) throw ConfigError("FloorMonitorOptions::*_time_s", ">= 0 (seconds)");
    if (!(still_tolerance_m > 0)) throw ConfigError("FloorMonitorOptions::still_tolerance_m", "> 0 (metres)");
    if (!(large_extent_m > 0) || !(path_half_width_m > 0))
      throw ConfigError("FloorMonitorOptions::large_extent_m/path_half_width_m", "> 0 (metres)");
    if (!(group_distance_m >= 0)) throw ConfigError("FloorMonitorOptions::group_distance_m", ">= 0 (metres)");
  }
};

enum class FloorStatus { ok, no_points, no_floor, no_reference };

inline const char* to_string(FloorStatus s) {
  switch (s) {
    case FloorStatus::ok: return "ok";
    case FloorStatus::no_points: return "no_points";
    case FloorStatus::no_floor: return "no_floor";
    case FloorStatus::no_reference: return "no_reference";
  }
  return "?";
}

/// A cluster of appeared points above the floor.
struct ChangeCluster {
  std::vector<int> points;  ///< column indices into the frame
  ClusterShape shape;       ///< centroid, footprint extents (larger first), height above the floor
  bool on_path = false;
};

/// Result of one FloorMonitor::update().
struct FloorFrame {
  FloorStatus status = FloorStatus::no_reference;
  std::vector<ChangeCluster> changes;
  std::vector<WorkspaceEvent> events;
  std::size_t added_points = 0, removed_points = 0;  ///< octree diff against the reference band
};

/// Finds the floor plane n.p + d = 0 (n unit, pointing up / towards the
/// camera) in `points` (3xN, metres); nullopt when no plane qualifies.
template <class Derived>
std::optional<Eigen::Vector4f> find_floor(const Eigen::DenseBase<Derived>& points, MaskView human_mask,
                                          const FloorMonitorOptions& opt) {
  opt.validate();
  auto idx = detail::candidates(points, human_mask, opt.mask_dilate_px, std::nullopt, nullptr);
  const std::size_t total = idx.size();
  const std::size_t stride = std::max<std::size_t>(1, (total + std::size_t(opt.max_fit_points) - 1) / std::size_t(opt.max_fit_points));
  std::vector<int> fit;
  for (std::size_t k = 0; k < idx.size(); k += stride) fit.push_back(idx[k]);
  std::optional<Eigen::Vector4f> best;
  float best_score = 0;
  const std::size_t min_in = std::max<std::size_t>(30, std::size_t(opt.min_plane_fraction * float(fit.size())));
  const float eps = opt.max_tilt_deg * float(M_PI / 180.0);
  for (int k = 0; k < opt.max_planes && fit.size() >= min_in; ++k) {
    std::vector<int> in;
    auto pl = detail::ransac_plane(detail::gather(points, fit), opt.plane_threshold_m, opt.ransac_iterations, min_in,
                                   opt.up, eps, &in);
    if (!pl) break;
    Eigen::Vector4f p = *pl;
    if (opt.up ? p.head<3>().dot(*opt.up) < 0 : p[3] < 0) p = -p;  // normal up / towards the camera
    // Lowest plane along up: the camera is highest above it, so d (the
    // camera's height above the plane) is largest in both rules.
    if (!best || p[3] > best_score) best = p, best_score = p[3];
    std::vector<char> drop(fit.size(), 0);
    for (int i : in) drop[std::size_t(i)] = 1;
    std::vector<int> rest;
    for (std::size_t i = 0; i < fit.size(); ++i)
      if (!drop[i]) rest.push_back(fit[i]);
    fit.swap(rest);
  }
  return best;
}

/// Distance (metres) from `q` to the polyline `path` (points on the floor).
inline float distance_to_polyline(const std::vector<Eigen::Vector3f>& path, const Eigen::Vector3f& q) {
  if (path.empty()) return std::numeric_limits<float>::max();
  if (path.size() == 1) return (q - path[0]).norm();
  float best = std::numeric_limits<float>::max();
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::Vector3f a = path[i], e = path[i + 1] - a;
    const float t = std::clamp(e.squaredNorm() > 0 ? (q - a).dot(e) / e.squaredNorm() : 0.0f, 0.0f, 1.0f);
    best = std::min(best, (q - (a + t * e)).norm());
  }
  return best;
}

/// Reference-frame change detection on the floor band (see the file comment).
class FloorMonitor {
 public:
  explicit FloorMonitor(const FloorMonitorOptions& opt = {}) : opt_(opt) { opt_.validate(); }

  /// The predicted human path (cloud frame, metres); points are projected onto the floor.
  void set_path(std::vector<Eigen::Vector3f> path) { path_ = std::move(path); }

  /// Takes the reference frame: finds the floor and stores the band's octree.
  template <class Derived>
  FloorStatus set_reference(const Eigen::DenseBase<Derived>& points, MaskView human_mask) {
    has_ref_ = false;
    cand_.clear();
    reported_.clear();
    const auto idx = detail::candidates(points, human_mask, 0, std::nullopt, nullptr);
    if (idx.size() < 100) return FloorStatus::no_points;
    const auto floor = find_floor(points, human_mask, opt_);
    if (!floor) return FloorStatus::no_floor;
    floor_ = *floor;
    // The octree box: the whole reference cloud (with a margin), so a point
    // anywhere in view later has a leaf.
    Cloudf all(3, Eigen::Index(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k) all.col(Eigen::Index(k)) = points.derived().col(idx[k]).template cast<float>();
    box_ = octree::OctreeOptions::bounding(all, opt_.leaf_size_m, 0.5);
    std::vector<int> band;
    const Mask grown = grow(human_mask);
    ref_pts_ = band_points(points, grown, band);
    ref_ = octree::Octree(box_, ref_pts_);
    // What the person hid in the reference is unknown, not empty: it joins
    // the reference when first seen (else every revealed patch is "new").
    ref_unknown_ = grown;
    has_ref_ = true;
    return FloorStatus::ok;
  }

  [[nodiscard]] bool has_reference() const noexcept { return has_ref_; }
  [[nodiscard]] const Eigen::Vector4f& floor() const noexcept { return floor_; }
  [[nodiscard]] float height(const Eigen::Vector3f& p) const { return floor_.head<3>().dot(p) + floor_[3]; }

  /// Diffs frame `points` (person masked) at `time_s` against the reference.
  template <class Derived>
  FloorFrame update(double time_s, const Eigen::DenseBase<Derived>& points, MaskView human_mask) {
    FloorFrame out;
    if (!has_ref_) return out;
    out.status = FloorStatus::ok;
    std::vector<int> band;
    const Mask grown = grow(human_mask);
    const Cloudf cur = band_points(points, grown, band);
    reveal(cur, band, grown, points.cols());
    octree::DiffOptions dopt;
    dopt.min_points_per_leaf = opt_.min_points_per_leaf;
    const auto d = octree::diff(ref_, octree::Octree(box_, cur), dopt);
    out.added_points = d.added.size();
    out.removed_points = d.removed.size();
    std::vector<int> added;
    for (auto k : d.added) added.push_back(band[k]);
    const auto clusters = detail::euclidean_clusters(detail::gather(points, added), opt_.cluster_tolerance_m,
                                                     opt_.min_cluster_points, 1 << 30);
    const Eigen::Vector3f n = floor_.head<3>();
    const Eigen::Vector3f ref = std::abs(n.x()) < 0.9f ? Eigen::Vector3f::UnitX() : Eigen::Vector3f::UnitY();
    const Eigen::Vector3f u = (ref - n * n.dot(ref)).normalized(), v = n.cross(u);
    u_ = u, v_ = v;
    std::vector<Eigen::Vector3f> flat_path;
    for (const auto& p : path_) flat_path.push_back(p - n * (n.dot(p) + floor_[3]));
    std::vector<std::vector<Eigen::Vector2f>> feet;
    for (const auto& c : clusters) {
      ChangeCluster cc;
      for (int k : c) cc.points.push_back(added[std::size_t(k)]);
      cc.shape = detail::shape_on_plane(points, cc.points, n, floor_[3], u, v);
      // A strided footprint (<= ~150 points) for grouping: gaps between
      // furniture legs are tens of centimetres, far above its spacing.
      std::vector<Eigen::Vector2f> foot;
      const std::size_t stride = std::max<std::size_t>(1, cc.points.size() / 150);
      for (std::size_t k = 0; k < cc.points.size(); k += stride) {
        const Eigen::Vector3f p = points.derived().col(cc.points[k]).template cast<float>();
        foot.emplace_back(u.dot(p), v.dot(p));
      }
      feet.push_back(std::move(foot));
      if (!flat_path.empty()) {
        for (int i : cc.points) {
          const Eigen::Vector3f p = points.derived().col(i).template cast<float>();
          if (distance_to_polyline(flat_path, p - n * (n.dot(p) + floor_[3])) < opt_.path_half_width_m) {
            cc.on_path = true;
            break;
          }
        }
      }
      out.changes.push_back(std::move(cc));
    }
    track(time_s, out, feet);
    return out;
  }

 private:
  Mask grow(MaskView m) const { return m.empty() ? Mask() : detail::dilate(m, opt_.mask_dilate_px); }

  /// Moves the band points of pixels hidden in the reference and visible now into the reference.
  void reveal(const Cloudf& cur, const std::vector<int>& band, const Mask& grown, Eigen::Index n_points) {
    if (ref_unknown_.empty() || Eigen::Index(ref_unknown_.size()) != n_points) return;
    std::vector<Eigen::Index> add;
    for (std::size_t k = 0; k < band.size(); ++k)
      if (ref_unknown_.pixels()[std::size_t(band[k])]) add.push_back(Eigen::Index(k));
    for (std::size_t i = 0; i < ref_unknown_.size(); ++i)
      if (grown.empty() || !grown.pixels()[i]) ref_unknown_.pixels()[i] = 0;
    if (add.empty()) return;
    Cloudf grown_ref(3, ref_pts_.cols() + Eigen::Index(add.size()));
    grown_ref.leftCols(ref_pts_.cols()) = ref_pts_;
    for (std::size_t k = 0; k < add.size(); ++k) grown_ref.col(ref_pts_.cols() + Eigen::Index(k)) = cur.col(add[k]);
    ref_pts_.swap(grown_ref);
    ref_ = octree::Octree(box_, ref_pts_);
  }

  template <class Derived>
  Cloudf band_points(const Eigen::DenseBase<Derived>& points, MaskView grown_mask, std::vector<int>& band) const {
    const auto idx = detail::candidates(points, grown_mask, 0, std::nullopt, nullptr);
    band.clear();
    for (int i : idx) {
      const float h = height(points.derived().col(i).template cast<float>());
      if (h > opt_.min_height_m && h < opt_.max_height_m) band.push_back(i);
    }
    Cloudf c(3, Eigen::Index(band.size()));
    for (std::size_t k = 0; k < band.size(); ++k) c.col(Eigen::Index(k)) = points.derived().col(band[k]).template cast<float>();
    return c;
  }

  struct Candidate {
    ClusterShape shape;
    std::vector<Eigen::Vector2f> foot;  ///< strided footprint on the floor (u, v)
    double first_s, last_s;
    bool on_path, reported;
  };

  /// Whether two footprints come within group_distance_m.
  bool near(const std::vector<Eigen::Vector2f>& a, const std::vector<Eigen::Vector2f>& b) const {
    const float d2 = opt_.group_distance_m * opt_.group_distance_m;
    for (const auto& p : a)
      for (const auto& q : b)
        if ((p - q).squaredNorm() <= d2) return true;
    return false;
  }

  void track(double t, FloorFrame& f, std::vector<std::vector<Eigen::Vector2f>>& feet) {
    std::vector<bool> seen(cand_.size(), false);
    for (std::size_t c = 0; c < f.changes.size(); ++c) {
      const auto& ch = f.changes[c];
      int best = -1;
      const float bd = opt_.still_tolerance_m;
      float best_d = 0;
      for (std::size_t k = 0; k < cand_.size(); ++k) {
        // The centroid of a still object jitters with depth noise and pieces
        // that come and go (a fifth of its size at QVGA, 2.5 m).
        const float tol = std::max(bd, 0.2f * std::max(cand_[k].shape.extent_m.x(), ch.shape.extent_m.x()));
        const float dd = (cand_[k].shape.centroid_m - ch.shape.centroid_m).norm();
        if (!seen[k] && dd < tol && (best < 0 || dd < best_d)) best_d = dd, best = int(k);
      }
      if (best < 0) {
        // Points on an object reported before (a leg that flickered out and
        // back) are that object: the new candidate is absorbed at once.
        cand_.push_back({ch.shape, std::move(feet[c]), t, t, ch.on_path, on_reported(ch.shape.centroid_m)});
        seen.push_back(true);
        continue;
      }
      auto& cd = cand_[std::size_t(best)];
      seen[std::size_t(best)] = true;
      cd.shape = ch.shape;
      cd.foot = std::move(feet[c]);
      cd.last_s = t;
      cd.on_path = ch.on_path;
    }
    for (std::size_t k = 0; k < cand_.size();) {
      if (t - cand_[k].last_s > opt_.forget_time_s) {
        cand_.erase(cand_.begin() + std::ptrdiff_t(k));
        seen.erase(seen.begin() + std::ptrdiff_t(k));
        continue;
      }
      ++k;
    }
    // The candidates seen now and not yet reported, grouped (single linkage)
    // by footprint distance: the legs of one chair are one object.
    std::vector<std::size_t> live;
    for (std::size_t k = 0; k < cand_.size(); ++k)
      if (!cand_[k].reported && seen[k]) live.push_back(k);
    detect::UnionFind groups(live.size());
    const auto id = [](std::size_t i) { return std::uint32_t(i); };
    if (opt_.group_distance_m > 0)
      for (std::size_t i = 0; i < live.size(); ++i)
        for (std::size_t j = i + 1; j < live.size(); ++j)
          // Parts of one object settle together; an object dropped later
          // next to another one is a new object.
          if (groups.find(id(i)) != groups.find(id(j)) &&
              std::abs(cand_[live[i]].first_s - cand_[live[j]].first_s) <= opt_.still_time_s &&
              near(cand_[live[i]].foot, cand_[live[j]].foot))
            groups.unite(id(i), id(j));
    // Groups in the order of their first candidate (cand_ is in order of appearance).
    std::vector<char> done(live.size(), 0);
    for (std::size_t g = 0; g < live.size(); ++g) {
      if (done[g]) continue;
      const std::uint32_t root = groups.find(id(g));
      std::vector<std::size_t> members;
      double oldest = t, newest = -1e300;
      for (std::size_t i = g; i < live.size(); ++i)
        if (groups.find(id(i)) == root) {
          done[i] = 1;
          members.push_back(live[i]);
          oldest = std::min(oldest, cand_[live[i]].first_s), newest = std::max(newest, cand_[live[i]].first_s);
        }
      // A group waits until every part has been still for still_time_s (the
      // parts of a chair settle within a frame or two of each other), but not
      // longer than twice that, so flickering clutter cannot hold it back.
      const bool all_still = t - newest >= opt_.still_time_s;
      if (!all_still && t - oldest < 2 * opt_.still_time_s) continue;
      // All parts go into the report: a part that flickers (a thin leg near
      // the minimum cluster size) is still part of the object.
      report(t, f, members);
    }
  }

  /// Whether `p` (cloud frame) lies on the footprint rectangle of a reported object (10 cm margin).
  [[nodiscard]] bool on_reported(const Eigen::Vector3f& p) const {
    const Eigen::Vector2f c2(u_.dot(p), v_.dot(p));
    for (const auto& r : reported_) {
      const Eigen::Vector2f d = c2 - r.foot_center;
      if (std::abs(d.dot(r.axis)) <= r.half.x() + 0.10f && std::abs(d.dot(Eigen::Vector2f(-r.axis.y(), r.axis.x()))) <= r.half.y() + 0.10f)
        return true;
    }
    return false;
  }

  /// Marks the candidates `ks` (one object) reported and raises its event.
  void report(double t, FloorFrame& f, const std::vector<std::size_t>& ks) {
    ClusterShape shape;
    double first = -1e300;
    bool on_path = false;
    std::vector<Eigen::Vector2f> foot;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (auto k : ks) {
      auto& cd = cand_[k];
      cd.reported = true;
      // The time the object settled: its last settled part (parts that
      // flickered back in later do not delay it).
      if (t - cd.first_s >= opt_.still_time_s) first = std::max(first, cd.first_s);
      on_path |= cd.on_path;
      foot.insert(foot.end(), cd.foot.begin(), cd.foot.end());
      c += double(cd.shape.points) * cd.shape.centroid_m.cast<double>();
      shape.points += cd.shape.points;
      shape.extent_m.z() = std::max(shape.extent_m.z(), cd.shape.extent_m.z());
    }
    if (first < -1e299)
      for (auto k : ks) first = std::max(first, cand_[k].first_s);
    shape.centroid_m = (c / double(std::max(1, shape.points))).cast<float>();
    Eigen::Vector2f foot_axis = Eigen::Vector2f::UnitX(), foot_center = Eigen::Vector2f::Zero(), foot_half = Eigen::Vector2f::Zero();
    if (!foot.empty()) {
      // The smallest bounding rectangle of the footprint over orientations in
      // 5 deg steps: three legs of a chair (one hidden) in an L still give the
      // chair's square, which a principal-axes box would cut diagonally.
      float best_area = std::numeric_limits<float>::max();
      for (int k = 0; k < 18; ++k) {
        const float ang = float(k) * float(M_PI) / 36.0f;
        const Eigen::Vector2f a0(std::cos(ang), std::sin(ang)), a1(-a0.y(), a0.x());
        float lo0 = 1e9f, hi0 = -1e9f, lo1 = 1e9f, hi1 = -1e9f;
        for (const auto& p : foot) {
          lo0 = std::min(lo0, a0.dot(p)), hi0 = std::max(hi0, a0.dot(p));
          lo1 = std::min(lo1, a1.dot(p)), hi1 = std::max(hi1, a1.dot(p));
        }
        const float area = (hi0 - lo0) * (hi1 - lo1);
        if (area >= best_area) continue;
        best_area = area;
        shape.extent_m.x() = std::max(hi0 - lo0, hi1 - lo1);
        shape.extent_m.y() = std::min(hi0 - lo0, hi1 - lo1);
        foot_axis = a0;
        foot_center = 0.5f * (lo0 + hi0) * a0 + 0.5f * (lo1 + hi1) * a1;
        foot_half = 0.5f * Eigen::Vector2f(hi0 - lo0, hi1 - lo1);
      }
    }
    if (ks.size() == 1) shape.extent_m = cand_[ks[0]].shape.extent_m;
    // An object reported before, seen again after an occlusion shifted its
    // centroid, or a part of it (a chair leg hidden when the chair was
    // reported), is not a new one.
    if (on_reported(shape.centroid_m)) return;
    for (const auto& r : reported_) {
      if ((r.centroid - shape.centroid_m).norm() < std::max(0.1f, shape.extent_m.x())) return;
      // A part that was already there when the object was reported (hidden
      // or too small in that frame) and lies within its group distance.
      if (first <= r.reported_s && opt_.group_distance_m > 0 && near(foot, r.foot)) return;
    }
    Reported rep;
    rep.centroid = shape.centroid_m;
    rep.foot_center = foot_center;
    rep.axis = foot_axis;
    rep.half = foot_half;
    rep.reported_s = t;
    rep.foot = std::move(foot);
    reported_.push_back(rep);
    const bool large = shape.extent_m.x() > opt_.large_extent_m;
    WorkspaceEvent e;
    e.time_s = first;
    e.reported_s = t;
    e.object_id = next_id_++;
    e.position_m = shape.centroid_m;
    e.value = shape.extent_m.x();
    if (on_path) {
      e.kind = EventKind::path_obstacle;
      e.label = large ? "large" : "small";
      f.events.push_back(e);
    } else if (!large) {
      e.kind = EventKind::fallen_object;
      e.label = "unknown";
      f.events.push_back(e);
    }
  }

  FloorMonitorOptions opt_;
  bool has_ref_ = false;
  Eigen::Vector4f floor_ = Eigen::Vector4f::Zero();
  octree::OctreeOptions box_;
  octree::Octree ref_;
  Cloudf ref_pts_;
  Mask ref_unknown_;
  std::vector<Eigen::Vector3f> path_;
  std::vector<Candidate> cand_;
  struct Reported {
    Eigen::Vector3f centroid;                 ///< cloud frame
    Eigen::Vector2f foot_center, axis, half;  ///< footprint rectangle on the floor (u, v): centre, long axis, half sizes
    std::vector<Eigen::Vector2f> foot;        ///< strided footprint (u, v)
    double reported_s = 0;
  };
  std::vector<Reported> reported_;
  Eigen::Vector3f u_ = Eigen::Vector3f::UnitX(), v_ = Eigen::Vector3f::UnitY();  ///< floor axes of the footprints
  int next_id_ = 0;
};

}  // namespace hamon::monitor
