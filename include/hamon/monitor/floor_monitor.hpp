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
#include <optional>
#include <string>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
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
    std::vector<Eigen::Vector3f> flat_path;
    for (const auto& p : path_) flat_path.push_back(p - n * (n.dot(p) + floor_[3]));
    for (const auto& c : clusters) {
      ChangeCluster cc;
      for (int k : c) cc.points.push_back(added[std::size_t(k)]);
      cc.shape = detail::shape_on_plane(points, cc.points, n, floor_[3], u, v);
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
    track(time_s, out);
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
    double first_s, last_s;
    bool on_path, reported;
  };

  void track(double t, FloorFrame& f) {
    std::vector<bool> seen(cand_.size(), false);
    for (const auto& c : f.changes) {
      int best = -1;
      float bd = opt_.still_tolerance_m;
      for (std::size_t k = 0; k < cand_.size(); ++k) {
        const float dd = (cand_[k].shape.centroid_m - c.shape.centroid_m).norm();
        if (!seen[k] && dd < bd) bd = dd, best = int(k);
      }
      if (best < 0) {
        cand_.push_back({c.shape, t, t, c.on_path, false});
        seen.push_back(true);
        continue;
      }
      auto& cd = cand_[std::size_t(best)];
      seen[std::size_t(best)] = true;
      cd.shape = c.shape;
      cd.last_s = t;
      cd.on_path = c.on_path;
    }
    for (std::size_t k = 0; k < cand_.size();) {
      auto& cd = cand_[k];
      if (t - cd.last_s > opt_.forget_time_s) {
        cand_.erase(cand_.begin() + std::ptrdiff_t(k));
        seen.erase(seen.begin() + std::ptrdiff_t(k));
        continue;
      }
      if (!cd.reported && seen[k] && t - cd.first_s >= opt_.still_time_s) {
        cd.reported = true;
        // An object reported before, seen again after an occlusion shifted its
        // centroid, is not a new one.
        bool known = false;
        for (const auto& p : reported_)
          known |= (p - cd.shape.centroid_m).norm() < std::max(0.1f, cd.shape.extent_m.x());
        if (known) {
          ++k;
          continue;
        }
        reported_.push_back(cd.shape.centroid_m);
        const bool large = cd.shape.extent_m.x() > opt_.large_extent_m;
        WorkspaceEvent e;
        e.time_s = cd.first_s;
        e.reported_s = t;
        e.object_id = next_id_++;
        e.position_m = cd.shape.centroid_m;
        e.value = cd.shape.extent_m.x();
        if (cd.on_path) {
          e.kind = EventKind::path_obstacle;
          e.label = large ? "large" : "small";
          f.events.push_back(e);
        } else if (!large) {
          e.kind = EventKind::fallen_object;
          e.label = "unknown";
          f.events.push_back(e);
        }
      }
      ++k;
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
  std::vector<Eigen::Vector3f> reported_;
  int next_id_ = 0;
};

}  // namespace hamon::monitor
