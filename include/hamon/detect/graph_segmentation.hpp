#pragma once
/// \file
/// Person segmentation of seed 3.4, third stage: a graph over 4-connected
/// pixels with Euclidean edge lengths, connected components without the small
/// ones, "bridges" joining components whose closest 4-adjacent pixel pair is
/// shorter than a threshold (self-occlusion: an arm in front of the torso),
/// then region growing from the top of the head. Growing is confined to a
/// vertical cylinder about the head, which keeps a person standing next to a
/// cupboard or a wall out of the furniture (a failure case of the seed).
#include <Eigen/Core>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/detect/components.hpp"
#include "hamon/detect/ground_plane.hpp"

namespace hamon::detect {

struct GraphSegmentationOptions {
  float edge_m = 0.03f;             ///< an edge joins neighbours closer than edge_m + edge_per_m2 * z^2
  float edge_per_m2 = 0.006f;
  float bridge_m = 0.12f;           ///< components whose closest adjacent pair is nearer are bridged
  int bridge_gap_px = 3;            ///< pairs this many pixels apart along a row or column count (1 = adjacent)
  int min_component_px = 12;        ///< smaller components are noise (at QVGA)
  float floor_margin_m = 0.06f;     ///< points this close to the floor are floor
  float radius_m = 0.75f;           ///< growing stays within this horizontal distance of the head
  float above_head_m = 0.10f;       ///< and no higher than this above the head point

  void validate() const {
    if (!(edge_m > 0)) throw ConfigError("GraphSegmentationOptions::edge_m", "> 0");
    if (!(bridge_m >= 0)) throw ConfigError("GraphSegmentationOptions::bridge_m", ">= 0");
    if (bridge_gap_px < 1) throw ConfigError("GraphSegmentationOptions::bridge_gap_px", ">= 1");
    if (!(radius_m > 0)) throw ConfigError("GraphSegmentationOptions::radius_m", "> 0");
  }
};

/// The person's mask grown from the head pixel (u, v); empty (all zero) when
/// the head pixel has no depth or is not part of any component.
/// Pixels of `exclude` (e.g. large_planes()) never join.
inline Mask segment_from_head(DepthViewMm depth_mm, const Intrinsics& K, const GroundPlane& ground, int head_u,
                              int head_v, const GraphSegmentationOptions& opt = {}, MaskView exclude = {}) {
  opt.validate();
  const int W = depth_mm.width(), H = depth_mm.height();
  Mask out(W, H, 0);
  if (!depth_mm.contains(head_u, head_v) || !depth_mm(head_u, head_v)) return out;
  const Transformf g_T_c = ground.ground_T_camera();
  const Eigen::Matrix3f R = g_T_c.rotation.toRotationMatrix();
  std::vector<Eigen::Vector3f> pc(std::size_t(W) * H, Eigen::Vector3f::Zero());
  std::vector<std::uint8_t> member(std::size_t(W) * H, 0);
  const Eigen::Vector3f head_c = K.back_project<float>(float(head_u), float(head_v), 0.001f * depth_mm(head_u, head_v));
  const Eigen::Vector3f head_g = R * head_c + g_T_c.translation;
  // Only the bounding box of the cylinder's projection needs visiting.
  int u0 = 0, u1 = W - 1, v0 = 0, v1 = H - 1;
  {
    const float zmin = std::max(0.3f, head_c.z() - opt.radius_m);
    const int ru = int(K.fx * opt.radius_m / zmin) + 2;
    u0 = std::max(0, head_u - ru);
    u1 = std::min(W - 1, head_u + ru);
    v0 = std::max(0, head_v - int(K.fy * opt.above_head_m / zmin) - 2);
  }
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const std::uint16_t d = depth_mm(u, v);
      if (!d || (!exclude.empty() && exclude(u, v))) continue;
      const std::size_t i = std::size_t(v) * W + u;
      pc[i] = K.back_project<float>(float(u), float(v), 0.001f * d);
      const Eigen::Vector3f g = R * pc[i] + g_T_c.translation;
      if (g.z() < opt.floor_margin_m || g.z() > head_g.z() + opt.above_head_m) continue;
      if ((g.head<2>() - head_g.head<2>()).norm() > opt.radius_m) continue;
      member[i] = 1;
    }
  auto edge_ok = [&](std::size_t a, std::size_t b, float limit_scale) {
    const float z = std::min(pc[a].z(), pc[b].z());
    return (pc[a] - pc[b]).norm() < limit_scale * (opt.edge_m + opt.edge_per_m2 * z * z);
  };
  Components comps = label_components(
      W, H, [&](int u, int v) { return member[std::size_t(v) * W + u] != 0; },
      [&](int ua, int va, int ub, int vb) { return edge_ok(std::size_t(va) * W + ua, std::size_t(vb) * W + ub, 1.0f); },
      opt.min_component_px);
  // Bridges between components whose closest 4-adjacent pixels are near.
  comps = bridge_components(comps, [&](int u, int v) -> const Eigen::Vector3f& { return pc[std::size_t(v) * W + u]; },
                            opt.bridge_m, opt.bridge_gap_px);
  // Region growing from the head: the head pixel's component, or the nearest
  // labelled pixel within a few pixels (the topmost pixel is often an edge pixel).
  int seed = comps.labels(head_u, head_v);
  for (int r = 1; seed == 0 && r <= 4; ++r)
    for (int dv = -r; dv <= r && seed == 0; ++dv)
      for (int du = -r; du <= r && seed == 0; ++du)
        if (comps.labels.contains(head_u + du, head_v + dv)) seed = comps.labels(head_u + du, head_v + dv);
  if (seed == 0) return out;
  for (std::size_t i = 0; i < out.size(); ++i) out.pixels()[i] = comps.labels.pixels()[i] == seed ? 255 : 0;
  return out;
}

}  // namespace hamon::detect
