#pragma once
/// \file
/// A table-top workspace of the semantic map watched in a camera stream
/// (seed 7.2): the workspace is found once from the map's supporting surface
/// (RANSAC plane and hull, PCL), then every update clusters the small
/// objects on it (the person removed), names them with a recogniser, and the
/// key-frame tracker turns appearances and disappearances into picked-up /
/// put-back / new-object events. Needs PCL (hamon::pcl).
#include <Eigen/Geometry>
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

/// Options of TableTopWatcher.
struct TableTopOptions {
  WorkspaceOptions workspace;
  KeyFrameOptions keyframes;
  void validate() const {
    workspace.validate();
    keyframes.validate();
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
    return keyframes_.update(time_s, shapes);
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
