#pragma once
/// \file
/// A table-top workspace of the semantic map watched in a camera stream
/// (seed 7.2): the workspace is found once from the map's supporting surface
/// (RANSAC plane and hull, PCL), then every update clusters the small
/// objects on it (the person removed), names them with a recogniser, and the
/// key-frame tracker turns appearances and disappearances into picked-up /
/// put-back / new-object events. Needs PCL (hamon::pcl).
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/monitor/keyframe_tracker.hpp"
#include "hamon/monitor/semantic_map.hpp"
#include "hamon/monitor/workspace.hpp"

namespace hamon::monitor {

/// Names a cluster ("cup", "pillbox", ...; "unknown" when it cannot tell).
using ClusterRecogniser = std::function<std::string(const ObjectCluster&)>;

/// A recogniser by shape alone, enough for a cup and a pill organiser on a
/// side table: an object narrower than `max_footprint_m` is a cup when its
/// height less half its width exceeds `cup_min_score_m`, else a pill box.
/// Neither the height nor the width alone separates them at 3 m: the plane
/// fit's offset moves every height by a centimetre from one noisy frame to
/// the next, and a half-seen cylinder's width varies as much (measured on
/// the home scene: cup 0.035-0.06, pill box 0.018-0.03). The key-frame
/// tracker votes over frames, which absorbs the remaining errors.
struct SizeRecogniser {
  float cup_min_score_m = 0.032f;
  float max_footprint_m = 0.16f;
  std::string operator()(const ObjectCluster& c) const {
    const auto& e = c.shape.extent_m;
    if (!(e.x() > 0) || e.x() >= max_footprint_m) return "unknown";
    return e.z() - 0.5f * e.x() > cup_min_score_m ? "cup" : "pillbox";
  }
};

/// When a key-frame object that is not seen counts as gone: only when its
/// place is seen empty. Its viewing cone (the direction of its centroid,
/// half its largest footprint extent plus `pad_m` wide) must show mostly
/// background: the supporting surface (within the plane clearance) or
/// something behind the object. A hand over it, a person passing in front,
/// the person's own pixels, or the object merged with a hand into one
/// cluster all leave the place not seen empty.
struct OcclusionOptions {
  bool enabled = true;
  float pad_m = 0.01f;
  /// Seen empty when at least this fraction of the cone's valid points are background.
  float min_background = 0.75f;
  /// ... and at least this many (a place without depth is not seen empty).
  int min_points = 3;
  void validate() const {
    if (!(pad_m >= 0)) throw ConfigError("OcclusionOptions.pad_m", ">= 0 (metres)");
    if (!(min_background > 0 && min_background <= 1)) throw ConfigError("OcclusionOptions.min_background", "in (0, 1]");
    if (min_points < 1) throw ConfigError("OcclusionOptions.min_points", ">= 1");
  }
};

/// For each shape (centroid and extents in the cloud's frame, the camera at
/// its origin), whether its place is *not* seen empty in `points` (3 x N,
/// NaN = no depth; `person` empty or one flag per point): true when it may
/// still be there, hidden or merged with something. `plane` (n.p + d = 0)
/// is the supporting surface; its points within `plane_clearance_m`, and
/// points farther than the shape's back, are background. One pass over the
/// points, no camera model needed: the test is on viewing directions.
template <class Derived>
[[nodiscard]] std::vector<bool> hidden_from_camera(const Eigen::DenseBase<Derived>& points, MaskView person,
                                                   const std::vector<ClusterShape>& shapes, const OcclusionOptions& opt,
                                                   const Eigen::Vector4f& plane, float plane_clearance_m) {
  const std::size_t K = shapes.size();
  std::vector<bool> out(K, true);
  if (K == 0) return out;
  const bool mask = !person.empty() && std::size_t(points.cols()) == person.size();
  std::vector<Eigen::Vector3f> dir(K);
  std::vector<float> dist(K), cos_min(K), radius(K);
  std::vector<int> total(K, 0), background(K, 0);
  for (std::size_t k = 0; k < K; ++k) {
    const Eigen::Vector3f c = shapes[k].centroid_m;
    dist[k] = c.norm();
    dir[k] = dist[k] > 0 ? Eigen::Vector3f(c / dist[k]) : Eigen::Vector3f::UnitZ();
    radius[k] = 0.5f * std::max(shapes[k].extent_m.x(), 0.f) + opt.pad_m;
    cos_min[k] = std::cos(std::atan2(radius[k], std::max(dist[k], 1e-3f)));
  }
  const std::uint8_t* pm = mask ? person.data() : nullptr;
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Vector3f p = points.col(i).template cast<float>();
    if (!p.allFinite()) continue;
    const float r = p.norm();
    if (!(r > 0)) continue;
    const bool on_plane = std::abs(plane.head<3>().dot(p) + plane[3]) <= plane_clearance_m;
    for (std::size_t k = 0; k < K; ++k) {
      if (p.dot(dir[k]) < cos_min[k] * r) continue;
      ++total[k];
      background[k] += !(pm && pm[i]) && (on_plane || r > dist[k] + radius[k]);
    }
  }
  for (std::size_t k = 0; k < K; ++k)
    out[k] = !(background[k] >= opt.min_points && float(background[k]) >= opt.min_background * float(total[k]));
  return out;
}

/// Options of TableTopWatcher.
struct TableTopOptions {
  WorkspaceOptions workspace;
  KeyFrameOptions keyframes;
  OcclusionOptions occlusion;
  void validate() const {
    workspace.validate();
    keyframes.validate();
    occlusion.validate();
  }
  /// Thresholds for QVGA at 2-4 m: a 50 cm table top is a few hundred
  /// pixels and the sensor's depth steps are 1-2 cm, so the VGA defaults are
  /// too strict.
  static TableTopOptions qvga() {
    TableTopOptions o;
    o.workspace.min_plane_points = 100;
    o.workspace.plane_threshold_m = 0.02f;
    o.workspace.min_height_m = 0.02f;
    o.workspace.min_cluster_points = 10;
    o.workspace.cluster_tolerance_m = 0.03f;
    o.workspace.cluster_voxel_m = 0.0f;
    o.workspace.footprint_merge_m = 0.03f;  // the clustering tolerance, on the footprint
    o.keyframes.missing_time_s = 0.8;
    return o;
  }
};

class TableTopWatcher {
 public:
  TableTopWatcher(LargeObject table, const TableTopOptions& opt = TableTopOptions::qvga(),
                  ClusterRecogniser recognise = SizeRecogniser{})
      : opt_((opt.validate(), opt)), table_(std::move(table)), recognise_(std::move(recognise)), keyframes_(opt_.keyframes) {
    if (!table_.surface) throw ConfigError("TableTopWatcher object '" + table_.id + "'", "a large object with a supporting surface");
    if (!recognise_) throw ConfigError("TableTopWatcher recogniser", "a callable");
  }

  /// One frame: `points` an organised cloud (see organised_cloud()),
  /// `person` the person's mask (may be empty), `cloud_T_world` the inverse
  /// of the camera pose. Returns this frame's events (none until the
  /// workspace has been found; see workspace().status).
  template <class Derived>
  std::vector<WorkspaceEvent> update(double time_s, const Eigen::DenseBase<Derived>& points, MaskView person,
                                     const Eigen::Isometry3d& cloud_T_world) {
    if (!person.empty() && std::size_t(points.cols()) != person.size())
      throw InputError("TableTopWatcher::update: a mask of " + std::to_string(person.size()) + " pixels for " +
                       std::to_string(points.cols()) + " points");
    if (workspace_.status != WorkspaceStatus::ok)
      workspace_ = find_workspace(points, person, opt_.workspace, surface_in_cloud(table_, cloud_T_world));
    clusters_.clear();
    if (workspace_.status != WorkspaceStatus::ok) return {};
    const auto rec = [this](const auto&, const ObjectCluster& c) { return recognise_(c); };
    clusters_ = find_clusters(points, person, workspace_, opt_.workspace, rec);
    std::vector<ClusterShape> shapes;
    shapes.reserve(clusters_.size());
    for (const auto& c : clusters_) shapes.push_back(c.shape);
    // Key-frame objects whose place is hidden (a hand over the pill box while
    // the cup is taken, a person walking in front) are not counted as gone.
    std::vector<bool> hidden;
    if (opt_.occlusion.enabled && !keyframes_.key_frame().empty()) {
      std::vector<ClusterShape> key;
      for (const auto& o : keyframes_.key_frame()) key.push_back(o.shape);
      hidden = hidden_from_camera(points, person, key, opt_.occlusion, workspace_.plane, opt_.workspace.min_height_m);
    }
    return keyframes_.update(time_s, shapes, hidden);
  }

  [[nodiscard]] const Workspace& workspace() const noexcept { return workspace_; }
  /// The clusters of the last update.
  [[nodiscard]] const std::vector<ObjectCluster>& clusters() const noexcept { return clusters_; }
  [[nodiscard]] const LargeObject& object() const noexcept { return table_; }

 private:
  TableTopOptions opt_;
  LargeObject table_;
  ClusterRecogniser recognise_;
  KeyFrameTracker keyframes_;
  Workspace workspace_;
  std::vector<ObjectCluster> clusters_;
};

}  // namespace hamon::monitor
