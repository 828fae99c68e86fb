#pragma once
/// \file
/// PCL steps shared by the workspace and floor monitors: RANSAC plane fit,
/// 2D convex hull and Euclidean clustering, all on pcl::PointXYZ copies so
/// that only PCL's precompiled instantiations are used, plus mask dilation.
#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/convex_hull.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "hamon/core/image.hpp"

namespace hamon::monitor::detail {

using XyzCloud = pcl::PointCloud<pcl::PointXYZ>;

/// Points of `points` (3xN) at `idx` as a PCL cloud.
template <class Derived>
XyzCloud::Ptr gather(const Eigen::DenseBase<Derived>& points, const std::vector<int>& idx) {
  auto c = std::make_shared<XyzCloud>();
  c->resize(idx.size());
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const auto col = points.derived().col(idx[i]);
    (*c)[i] = pcl::PointXYZ(float(col[0]), float(col[1]), float(col[2]));
  }
  return c;
}

/// A RANSAC plane n.p + d = 0 with unit n; `axis` (when given) constrains n
/// to within `eps_rad` of it. Returns nullopt when fewer than `min_inliers`.
inline std::optional<Eigen::Vector4f> ransac_plane(const XyzCloud::Ptr& cloud, float threshold_m, int iterations,
                                                   std::size_t min_inliers, const std::optional<Eigen::Vector3f>& axis,
                                                   float eps_rad, std::vector<int>* inliers = nullptr) {
  if (cloud->size() < std::max<std::size_t>(3, min_inliers)) return std::nullopt;
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(axis ? pcl::SACMODEL_PERPENDICULAR_PLANE : pcl::SACMODEL_PLANE);
  if (axis) {
    seg.setAxis(*axis);
    seg.setEpsAngle(eps_rad);
  }
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(threshold_m);
  seg.setMaxIterations(iterations);
  seg.setInputCloud(cloud);
  pcl::PointIndices in;
  pcl::ModelCoefficients coef;
  seg.segment(in, coef);
  if (in.indices.size() < min_inliers || coef.values.size() != 4) return std::nullopt;
  Eigen::Vector4f p(coef.values[0], coef.values[1], coef.values[2], coef.values[3]);
  const float n = p.head<3>().norm();
  if (!(n > 0) || !p.allFinite()) return std::nullopt;
  p /= n;
  if (inliers) inliers->assign(in.indices.begin(), in.indices.end());
  return p;
}

/// Ordered 2D convex hull (PCL/qhull) of points already on one plane.
inline std::vector<Eigen::Vector2f> convex_hull_2d(const std::vector<Eigen::Vector2f>& pts) {
  if (pts.size() < 3) return {};
  auto c = std::make_shared<XyzCloud>();
  c->resize(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) (*c)[i] = pcl::PointXYZ(pts[i].x(), pts[i].y(), 0.0f);
  pcl::ConvexHull<pcl::PointXYZ> hull;
  hull.setDimension(2);
  hull.setInputCloud(c);
  XyzCloud out;
  hull.reconstruct(out);
  std::vector<Eigen::Vector2f> h;
  for (const auto& q : out) h.emplace_back(q.x, q.y);
  if (h.size() < 3) return {};
  // counter-clockwise about the centroid, whatever order qhull returned
  Eigen::Vector2f c0 = Eigen::Vector2f::Zero();
  for (const auto& q : h) c0 += q;
  c0 /= float(h.size());
  std::sort(h.begin(), h.end(), [&](const auto& a, const auto& b) {
    return std::atan2(a.y() - c0.y(), a.x() - c0.x()) < std::atan2(b.y() - c0.y(), b.x() - c0.x());
  });
  return h;
}

/// Signed distance inside a CCW convex polygon (> 0 inside, metres).
inline float inside_depth(const std::vector<Eigen::Vector2f>& hull, const Eigen::Vector2f& q) {
  float best = std::numeric_limits<float>::max();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2f a = hull[i], b = hull[(i + 1) % hull.size()];
    const Eigen::Vector2f e = b - a;
    const float len = e.norm();
    if (len <= 0) continue;
    best = std::min(best, (e.x() * (q.y() - a.y()) - e.y() * (q.x() - a.x())) / len);
  }
  return best;
}

/// Euclidean clusters (PCL) of `cloud`, as indices into it.
inline std::vector<std::vector<int>> euclidean_clusters(const XyzCloud::Ptr& cloud, float tolerance_m, int min_size,
                                                        int max_size) {
  std::vector<std::vector<int>> out;
  if (cloud->empty()) return out;
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(tolerance_m);
  ec.setMinClusterSize(min_size);
  ec.setMaxClusterSize(max_size);
  ec.setSearchMethod(tree);
  ec.setInputCloud(cloud);
  std::vector<pcl::PointIndices> cl;
  ec.extract(cl);
  for (auto& c : cl) out.emplace_back(c.indices.begin(), c.indices.end());
  return out;
}

/// `mask` dilated by a square of radius `r` pixels (r = 0: a copy).
inline Mask dilate(MaskView mask, int r) {
  Mask out(mask.width(), mask.height(), 0);
  if (mask.empty()) return out;
  // separable: rows then columns
  Mask tmp(mask.width(), mask.height(), 0);
  for (int v = 0; v < mask.height(); ++v)
    for (int u = 0; u < mask.width(); ++u)
      if (mask(u, v))
        for (int k = std::max(0, u - r); k <= std::min(mask.width() - 1, u + r); ++k) tmp(k, v) = 255;
  for (int v = 0; v < mask.height(); ++v)
    for (int u = 0; u < mask.width(); ++u)
      if (tmp(u, v))
        for (int k = std::max(0, v - r); k <= std::min(mask.height() - 1, v + r); ++k) out(u, k) = 255;
  return out;
}

}  // namespace hamon::monitor::detail
