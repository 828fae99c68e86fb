#pragma once
/// \file
/// The workspace of a large object and its small-object clusters (seed 7.2,
/// component hamon::pcl): a coarse crop around the supporting surface known
/// from the semantic map, a RANSAC plane fit (PCL), the convex hull of the
/// plane points (PCL) as the workspace, the points above the plane inside the
/// hull with the person removed by a human mask, Euclidean clustering (PCL)
/// and an object-recogniser hook per cluster.
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hamon/core/cloud.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/linalg.hpp"
#include "hamon/detect/components.hpp"
#include "hamon/monitor/detail/pcl_steps.hpp"
#include "hamon/monitor/keyframe_tracker.hpp"
#include "hamon/monitor/semantic_map.hpp"
#include "hamon/octree.hpp"

namespace hamon::monitor {

/// A supporting surface in the cloud (camera) frame: a rectangle centred at
/// `center_m` with unit normal `normal` (pointing up, away from the object)
/// and half extents `half_size_m` along the unit in-plane axes `axis_u`,
/// `normal x axis_u`.
struct SurfaceInCloud {
  Eigen::Vector3f center_m = Eigen::Vector3f::Zero();
  Eigen::Vector3f normal = -Eigen::Vector3f::UnitY();
  Eigen::Vector3f axis_u = Eigen::Vector3f::UnitX();
  Eigen::Vector2f half_size_m = Eigen::Vector2f(0.5f, 0.5f);
};

/// The map's supporting surface of `obj` in the cloud frame, given the
/// camera pose `cloud_T_world` (the inverse of world_T_camera).
inline SurfaceInCloud surface_in_cloud(const LargeObject& obj, const Eigen::Isometry3d& cloud_T_world) {
  if (!obj.surface) throw InputError("large object '" + obj.id + "' has no supporting surface");
  const Eigen::Isometry3d T = cloud_T_world * obj.world_T_object;
  SurfaceInCloud s;
  s.center_m = (T * obj.surface->center_m).cast<float>();
  s.normal = T.linear().col(2).cast<float>();
  s.axis_u = T.linear().col(0).cast<float>();
  s.half_size_m = (0.5 * obj.surface->size_m).cast<float>();
  return s;
}

/// Options of find_workspace() and find_objects().
struct WorkspaceOptions {
  float crop_margin_m = 0.10f;      ///< coarse crop: margin around the map's surface rectangle
  float crop_below_m = 0.08f;       ///< coarse crop: depth below the map's surface
  float crop_above_m = 0.45f;       ///< coarse crop: height above the map's surface
  float plane_threshold_m = 0.012f; ///< RANSAC inlier distance
  int ransac_iterations = 300;
  float max_tilt_deg = 15.0f;       ///< plane normal vs the map's normal (when a surface is given)
  int min_plane_points = 300;       ///< fewer: no plane
  int max_fit_points = 20000;       ///< RANSAC runs on at most this many (evenly strided) points
  float min_height_m = 0.012f;      ///< object points: above the plane by more than this...
  float max_height_m = 0.40f;       ///< ... and less than this
  float hull_inset_m = 0.005f;      ///< object points must lie this far inside the hull
  float cluster_tolerance_m = 0.015f;  ///< Euclidean clustering distance
  int min_cluster_points = 25;
  int max_cluster_points = 200000;
  int mask_dilate_px = 3;           ///< the human mask grows by this many pixels (its edge is unreliable)
  /// A cluster with a point within `touch_m` (3D) of a person point no more
  /// than mask_dilate_px + touch_px pixels away is marked `touches_person`:
  /// it may be held, or be a part of the person the mask missed. Needs an
  /// organised cloud and a mask. 3D, not image adjacency: an object in front
  /// of the person's body is next to the mask in the image only.
  int touch_px = 3;
  float touch_m = 0.06f;
  /// Clustering runs on one point per voxel of this size (hamon's octree),
  /// then every point takes its voxel's cluster: dense VGA clouds have
  /// ~100 neighbours within the tolerance, which makes PCL's clustering slow.
  /// 0 clusters every point.
  float cluster_voxel_m = 0.005f;
  /// Clusters whose footprints on the plane (their bounding boxes along the
  /// workspace axes) come within this distance are one object; negative =
  /// never merged. Far away, one object's near face and the inside of its
  /// far wall (an open cup seen from above at 3 m) are split by a depth step
  /// larger than the clustering tolerance, but stand on the same footprint.
  /// Off by default (stacked objects, e.g. a cup on a plate, merge too); on
  /// in TableTopOptions::qvga().
  float footprint_merge_m = -1.f;

  void validate() const {
    if (!(crop_margin_m >= 0 && crop_below_m >= 0 && crop_above_m > 0))
      throw ConfigError("WorkspaceOptions::crop_*", "margins >= 0 and crop_above_m > 0 (metres)");
    if (!(plane_threshold_m > 0)) throw ConfigError("WorkspaceOptions::plane_threshold_m", "> 0 (metres)");
    if (ransac_iterations < 1) throw ConfigError("WorkspaceOptions::ransac_iterations", ">= 1");
    if (!(max_tilt_deg > 0 && max_tilt_deg < 90)) throw ConfigError("WorkspaceOptions::max_tilt_deg", "in (0, 90)");
    if (min_plane_points < 3) throw ConfigError("WorkspaceOptions::min_plane_points", ">= 3");
    if (max_fit_points < min_plane_points) throw ConfigError("WorkspaceOptions::max_fit_points", ">= min_plane_points");
    if (!(min_height_m >= 0 && max_height_m > min_height_m))
      throw ConfigError("WorkspaceOptions::min_height_m/max_height_m", "0 <= min < max (metres)");
    if (!(cluster_tolerance_m > 0)) throw ConfigError("WorkspaceOptions::cluster_tolerance_m", "> 0 (metres)");
    if (min_cluster_points < 1 || max_cluster_points < min_cluster_points)
      throw ConfigError("WorkspaceOptions::min/max_cluster_points", "1 <= min <= max");
    if (mask_dilate_px < 0) throw ConfigError("WorkspaceOptions::mask_dilate_px", ">= 0");
    if (touch_px < 0 || !(touch_m >= 0)) throw ConfigError("WorkspaceOptions::touch_px/touch_m", ">= 0 (pixels, metres)");
    if (!std::isfinite(footprint_merge_m)) throw ConfigError("WorkspaceOptions::footprint_merge_m", "a finite distance (metres; < 0 = off)");
    if (!(cluster_voxel_m >= 0 && cluster_voxel_m < cluster_tolerance_m))
      throw ConfigError("WorkspaceOptions::cluster_voxel_m", "0 <= voxel < cluster_tolerance_m (metres)");
  }
};

enum class WorkspaceStatus { ok, no_points, no_plane };

inline const char* to_string(WorkspaceStatus s) {
  switch (s) {
    case WorkspaceStatus::ok: return "ok";
    case WorkspaceStatus::no_points: return "no_points";
    case WorkspaceStatus::no_plane: return "no_plane";
  }
  return "?";
}

/// The supporting plane and its convex hull.
struct Workspace {
  WorkspaceStatus status = WorkspaceStatus::no_points;
  Eigen::Vector4f plane = Eigen::Vector4f::Zero();  ///< n.p + d = 0, n unit, towards the camera side
  Eigen::Vector3f origin_m = Eigen::Vector3f::Zero();  ///< centroid of the plane points
  Eigen::Vector3f axis_u = Eigen::Vector3f::UnitX(), axis_v = Eigen::Vector3f::UnitY();  ///< in-plane basis
  std::vector<Eigen::Vector2f> hull;  ///< CCW hull in (axis_u, axis_v) coordinates about origin_m
  std::vector<int> plane_points;      ///< column indices of the plane inliers
  std::size_t candidate_points = 0;   ///< points left after crop and mask

  [[nodiscard]] float height(const Eigen::Vector3f& p) const { return plane.head<3>().dot(p) + plane[3]; }
  [[nodiscard]] Eigen::Vector2f plane_coords(const Eigen::Vector3f& p) const {
    const Eigen::Vector3f r = p - origin_m;
    return {axis_u.dot(r), axis_v.dot(r)};
  }
  /// Hull corners in the cloud frame (for drawing).
  [[nodiscard]] std::vector<Eigen::Vector3f> hull_points() const {
    std::vector<Eigen::Vector3f> out;
    for (const auto& h : hull) out.push_back(origin_m + h.x() * axis_u + h.y() * axis_v);
    return out;
  }
};

/// One small-object cluster.
struct ObjectCluster {
  std::vector<int> points;  ///< column indices into the input cloud (pixel indices when organised)
  ClusterShape shape;       ///< centroid, oriented footprint extents and height, label
};

/// The default recogniser hook: every cluster is "unknown" (seed 7.2).
struct UnknownRecogniser {
  template <class Derived>
  std::string operator()(const Eigen::DenseBase<Derived>&, const ObjectCluster&) const {
    return "unknown";
  }
};

struct WorkspaceResult {
  Workspace workspace;
  std::vector<ObjectCluster> clusters;
  [[nodiscard]] WorkspaceStatus status() const noexcept { return workspace.status; }
  /// The clusters' shapes, as KeyFrameTracker takes them.
  [[nodiscard]] std::vector<ClusterShape> shapes() const {
    std::vector<ClusterShape> s;
    for (const auto& c : clusters) s.push_back(c.shape);
    return s;
  }
};

namespace detail {
/// Columns that are finite, outside the (dilated) mask and inside the coarse crop.
template <class Derived>
std::vector<int> candidates(const Eigen::DenseBase<Derived>& points, MaskView human_mask, int mask_dilate_px,
                            const std::optional<SurfaceInCloud>& surface, const WorkspaceOptions* ws) {
  HAMON_ASSERT(human_mask.empty() || Eigen::Index(human_mask.size()) == points.cols(),
               "human mask has " << human_mask.size() << " pixels, cloud " << points.cols() << " points");
  const Mask m = mask_dilate_px > 0 && !human_mask.empty() ? dilate(human_mask, mask_dilate_px) : Mask();
  const std::uint8_t* mk = human_mask.empty() ? nullptr : (m.empty() ? nullptr : m.data());
  const int W = human_mask.width();
  std::vector<int> idx;
  idx.reserve(std::size_t(points.cols()));
  Eigen::Vector3f v_axis = Eigen::Vector3f::Zero();
  if (surface) v_axis = surface->normal.cross(surface->axis_u);
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Vector3f p = points.derived().col(i).template cast<float>();
    if (!p.allFinite()) continue;
    if (!human_mask.empty()) {
      const bool masked = mk ? mk[i] != 0 : human_mask(int(i % W), int(i / W)) != 0;
      if (masked) continue;
    }
    if (surface && ws) {
      const Eigen::Vector3f r = p - surface->center_m;
      const float h = surface->normal.dot(r);
      if (h < -ws->crop_below_m || h > ws->crop_above_m) continue;
      if (std::abs(surface->axis_u.dot(r)) > surface->half_size_m.x() + ws->crop_margin_m) continue;
      if (std::abs(v_axis.dot(r)) > surface->half_size_m.y() + ws->crop_margin_m) continue;
    }
    idx.push_back(int(i));
  }
  return idx;
}

/// Euclidean clusters (PCL) of the points `idx`, run on one centroid per
/// voxel of `voxel_m` (0: on every point); returns positions into `idx`.
template <class Derived>
std::vector<std::vector<int>> voxel_clusters(const Eigen::DenseBase<Derived>& points, const std::vector<int>& idx, float voxel_m,
                                             float tolerance_m, int min_points, int max_points) {
  if (voxel_m <= 0 || idx.empty())
    return euclidean_clusters(gather(points, idx), tolerance_m, min_points, max_points);
  Cloudf sub(3, Eigen::Index(idx.size()));
  for (std::size_t k = 0; k < idx.size(); ++k) sub.col(Eigen::Index(k)) = points.derived().col(idx[k]).template cast<float>();
  const octree::Octree tree(octree::OctreeOptions::bounding(sub, voxel_m, voxel_m), sub);
  auto centroids = std::make_shared<XyzCloud>();
  centroids->resize(tree.leaf_count());
  for (std::size_t l = 0; l < tree.leaf_count(); ++l) {
    Eigen::Vector3f c = Eigen::Vector3f::Zero();
    for (auto k : tree.leaf_points(l)) c += sub.col(k);
    c /= float(tree.leaf_size(l));
    (*centroids)[l] = pcl::PointXYZ(c.x(), c.y(), c.z());
  }
  // Voxel centroids of touching surfaces can be up to a voxel diagonal further
  // apart than their points: the tolerance grows by it.
  const auto leaf_clusters = euclidean_clusters(centroids, tolerance_m + 0.87f * voxel_m, 1, 1 << 30);
  std::vector<std::vector<int>> out;
  for (const auto& lc : leaf_clusters) {
    std::vector<int> c;
    for (int l : lc)
      for (auto k : tree.leaf_points(std::size_t(l))) c.push_back(int(k));
    if (int(c.size()) >= min_points && int(c.size()) <= max_points) out.push_back(std::move(c));
  }
  return out;
}

/// Whether a point of `idx` (pixels of an organised cloud) lies within `dist_m`
/// of a masked pixel's point at most `radius_px` away (`near` = the mask dilated by it).
template <class Derived>
bool touches(const Eigen::DenseBase<Derived>& points, const std::vector<int>& idx, MaskView mask, const Mask& near, int radius_px,
             float dist_m) {
  const int W = mask.width(), H = mask.height();
  for (int i : idx) {
    if (!near.pixels()[std::size_t(i)]) continue;
    const Eigen::Vector3f p = points.derived().col(i).template cast<float>();
    const int u = i % W, v = i / W;
    for (int vv = std::max(0, v - radius_px); vv <= std::min(H - 1, v + radius_px); ++vv)
      for (int uu = std::max(0, u - radius_px); uu <= std::min(W - 1, u + radius_px); ++uu) {
        if (!mask(uu, vv)) continue;
        const Eigen::Vector3f q = points.derived().col(Eigen::Index(vv) * W + uu).template cast<float>();
        if (q.allFinite() && (q - p).squaredNorm() <= dist_m * dist_m) return true;
      }
  }
  return false;
}

/// Plane-aligned shape of a set of points: centroid, footprint extents along
/// the footprint's principal axes (larger first), height above the plane.
template <class Derived>
ClusterShape shape_on_plane(const Eigen::DenseBase<Derived>& points, const std::vector<int>& idx, const Eigen::Vector3f& n,
                            float d, const Eigen::Vector3f& u, const Eigen::Vector3f& v) {
  ClusterShape s;
  s.points = int(idx.size());
  if (idx.empty()) return s;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  float hmax = 0;
  std::vector<Eigen::Vector2f> q(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const Eigen::Vector3f p = points.derived().col(idx[k]).template cast<float>();
    c += p.cast<double>();
    q[k] = {u.dot(p), v.dot(p)};
    m += q[k].cast<double>();
    hmax = std::max(hmax, n.dot(p) + d);
  }
  c /= double(idx.size());
  m /= double(idx.size());
  for (const auto& x : q) cov += (x.cast<double>() - m) * (x.cast<double>() - m).transpose();
  const auto es = symmetric_eigen2(cov);
  const Eigen::Vector2f a0 = es.vectors.col(1).cast<float>(), a1 = es.vectors.col(0).cast<float>();
  float lo0 = 1e9f, hi0 = -1e9f, lo1 = 1e9f, hi1 = -1e9f;
  for (const auto& x : q) {
    lo0 = std::min(lo0, a0.dot(x)), hi0 = std::max(hi0, a0.dot(x));
    lo1 = std::min(lo1, a1.dot(x)), hi1 = std::max(hi1, a1.dot(x));
  }
  s.centroid_m = c.cast<float>();
  s.extent_m << std::max(hi0 - lo0, hi1 - lo1), std::min(hi0 - lo0, hi1 - lo1), hmax;
  return s;
}
}  // namespace detail

/// Finds the supporting plane and its hull in `points` (3xN, metres, cloud
/// frame; organised clouds keep pixel order so that `human_mask`, of the same
/// size, applies). `surface` (the map's, in the cloud frame) crops the scene
/// and constrains the plane normal; without it the dominant plane is taken.
template <class Derived>
Workspace find_workspace(const Eigen::DenseBase<Derived>& points, MaskView human_mask, const WorkspaceOptions& opt,
                         const std::optional<SurfaceInCloud>& surface = std::nullopt) {
  opt.validate();
  Workspace ws;
  const auto idx = detail::candidates(points, human_mask, opt.mask_dilate_px, surface, &opt);
  ws.candidate_points = idx.size();
  if (idx.size() < std::size_t(opt.min_plane_points)) {
    ws.status = WorkspaceStatus::no_points;
    return ws;
  }
  // RANSAC on an even subsample, then inliers over all candidates.
  const std::size_t stride = (idx.size() + std::size_t(opt.max_fit_points) - 1) / std::size_t(opt.max_fit_points);
  std::vector<int> fit;
  for (std::size_t k = 0; k < idx.size(); k += stride) fit.push_back(idx[k]);
  const std::optional<Eigen::Vector3f> axis = surface ? std::optional<Eigen::Vector3f>(surface->normal) : std::nullopt;
  const auto plane = detail::ransac_plane(detail::gather(points, fit), opt.plane_threshold_m, opt.ransac_iterations,
                                          std::size_t(opt.min_plane_points) / stride, axis,
                                          opt.max_tilt_deg * float(M_PI / 180.0));
  if (!plane) {
    ws.status = WorkspaceStatus::no_plane;
    return ws;
  }
  ws.plane = *plane;
  if (surface ? ws.plane.head<3>().dot(surface->normal) < 0 : ws.plane[3] < 0) ws.plane = -ws.plane;
  const Eigen::Vector3f n = ws.plane.head<3>();
  Eigen::Vector3d o = Eigen::Vector3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3f p = points.derived().col(i).template cast<float>();
    if (std::abs(n.dot(p) + ws.plane[3]) < opt.plane_threshold_m) ws.plane_points.push_back(i), o += p.cast<double>();
  }
  if (ws.plane_points.size() < std::size_t(opt.min_plane_points)) {
    ws.status = WorkspaceStatus::no_plane;
    return ws;
  }
  ws.origin_m = (o / double(ws.plane_points.size())).cast<float>();
  ws.origin_m -= n * (n.dot(ws.origin_m) + ws.plane[3]);  // onto the plane
  const Eigen::Vector3f ref = std::abs(n.x()) < 0.9f ? Eigen::Vector3f::UnitX() : Eigen::Vector3f::UnitY();
  ws.axis_u = (ref - n * n.dot(ref)).normalized();
  ws.axis_v = n.cross(ws.axis_u);
  std::vector<Eigen::Vector2f> flat;
  flat.reserve(ws.plane_points.size());
  for (int i : ws.plane_points) flat.push_back(ws.plane_coords(points.derived().col(i).template cast<float>()));
  ws.hull = detail::convex_hull_2d(flat);
  ws.status = ws.hull.size() >= 3 ? WorkspaceStatus::ok : WorkspaceStatus::no_plane;
  return ws;
}

/// The small-object clusters on workspace `ws` (see find_workspace()), each
/// labelled by `recognise(points, cluster)`.
template <class Derived, class Recogniser = UnknownRecogniser>
std::vector<ObjectCluster> find_clusters(const Eigen::DenseBase<Derived>& points, MaskView human_mask, const Workspace& ws,
                                         const WorkspaceOptions& opt, const Recogniser& recognise = {}) {
  opt.validate();
  std::vector<ObjectCluster> out;
  if (ws.status != WorkspaceStatus::ok) return out;
  const auto idx = detail::candidates(points, human_mask, opt.mask_dilate_px, std::nullopt, nullptr);
  std::vector<int> above;
  for (int i : idx) {
    const Eigen::Vector3f p = points.derived().col(i).template cast<float>();
    const float h = ws.height(p);
    if (h <= opt.min_height_m || h >= opt.max_height_m) continue;
    // projected onto the plane, the point must fall inside the hull
    if (detail::inside_depth(ws.hull, ws.plane_coords(p)) < opt.hull_inset_m) continue;
    above.push_back(i);
  }
  auto clusters = detail::voxel_clusters(points, above, opt.cluster_voxel_m, opt.cluster_tolerance_m,
                                         opt.min_cluster_points, opt.max_cluster_points);
  if (opt.footprint_merge_m >= 0 && clusters.size() > 1) {
    // Footprint boxes in plane coordinates, grown by half the distance each;
    // overlapping ones are one object (single linkage).
    const std::size_t C = clusters.size();
    const Eigen::Vector2f grow = Eigen::Vector2f::Constant(0.5f * opt.footprint_merge_m);
    std::vector<Eigen::AlignedBox2f> box(C);
    for (std::size_t c = 0; c < C; ++c) {
      for (int k : clusters[c]) box[c].extend(ws.plane_coords(points.derived().col(above[std::size_t(k)]).template cast<float>()));
      box[c] = Eigen::AlignedBox2f(box[c].min() - grow, box[c].max() + grow);
    }
    detect::UnionFind sets(C);
    for (std::size_t a = 0; a < C; ++a)
      for (std::size_t b = a + 1; b < C; ++b)
        if (box[a].intersects(box[b])) sets.unite(std::uint32_t(a), std::uint32_t(b));
    // Groups in the order of their first cluster.
    std::vector<std::vector<int>> merged;
    std::vector<int> group(C, -1);
    for (std::size_t c = 0; c < C; ++c) {
      int& g = group[sets.find(std::uint32_t(c))];
      if (g < 0) g = int(merged.size()), merged.emplace_back();
      auto& m = merged[std::size_t(g)];
      m.insert(m.end(), clusters[c].begin(), clusters[c].end());
    }
    clusters = std::move(merged);
  }
  bool any_person = false;
  for (int v = 0; v < human_mask.height() && !any_person; ++v)
    for (int u = 0; u < human_mask.width(); ++u)
      if (human_mask(u, v)) {
        any_person = true;
        break;
      }
  const Mask near_person = any_person ? detail::dilate(human_mask, opt.mask_dilate_px + opt.touch_px) : Mask();
  for (const auto& c : clusters) {
    ObjectCluster oc;
    for (int k : c) oc.points.push_back(above[std::size_t(k)]);
    std::sort(oc.points.begin(), oc.points.end());
    oc.shape = detail::shape_on_plane(points, oc.points, ws.plane.head<3>(), ws.plane[3], ws.axis_u, ws.axis_v);
    if (any_person) oc.shape.touches_person = detail::touches(points, oc.points, human_mask, near_person, opt.mask_dilate_px + opt.touch_px, opt.touch_m);
    oc.shape.label = recognise(points, oc);
    out.push_back(std::move(oc));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.points.size() > b.points.size(); });
  return out;
}

/// find_workspace() then find_clusters(): the whole 7.2 pipeline of one frame.
template <class Derived, class Recogniser = UnknownRecogniser>
WorkspaceResult find_objects(const Eigen::DenseBase<Derived>& points, MaskView human_mask, const WorkspaceOptions& opt,
                             const std::optional<SurfaceInCloud>& surface = std::nullopt, const Recogniser& recognise = {}) {
  WorkspaceResult r;
  r.workspace = find_workspace(points, human_mask, opt, surface);
  r.clusters = find_clusters(points, human_mask, r.workspace, opt, recognise);
  return r;
}

}  // namespace hamon::monitor
