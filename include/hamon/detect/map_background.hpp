#pragma once
/// \file
/// Map-based background removal (seed 3.3): from a 3D map of the room and
/// the robot's pose estimate, render the expected background view, align the
/// current view to it with ICP (to absorb localisation drift), take what is in
/// front of the background as changed, cluster, and keep human-shaped blobs.
/// Works with a completely still person.
///
/// The seed detects changes with an octree over the two clouds; here the
/// change test runs in the image after alignment, which compares exactly the
/// surfaces the camera can see (an octree diff also reports map points hidden
/// behind the person as "removed"). `hamon::octree` offers the cloud diff for
/// uses without a camera model.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

#include "hamon/core/cloud.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/core/pose.hpp"
#include "hamon/detect/components.hpp"
#include "hamon/detect/ground_plane.hpp"
#include "hamon/detect/human_blob.hpp"
#include "hamon/detect/person.hpp"
#include "hamon/octree/octree.hpp"

namespace hamon::detect {

struct MapBackgroundOptions {
  float splat_spacing_m = 0.01f;   ///< the map's point spacing: each point covers a disc this wide (larger splats bias ICP)
  /// The map is thinned once, to one centroid per voxel of this edge
  /// (octree::voxel_centroids), so that the render does not splat the
  /// same surface many times over. A map stitched from overlapping
  /// views holds several points per centimetre; each splat already covers
  /// splat_spacing_m. 0: the map as given.
  float map_voxel_m = 0.01f;
  /// The map is rendered once per frame, this share of the image width
  /// larger on every side, so that the points the pose correction moves
  /// past the image's edge still find their background.
  float render_margin = 0.05f;
  int icp_iterations = 20;         ///< the seed's ~20
  int icp_stride = 4;              ///< pixel stride of the points used by ICP
  float icp_max_dist_m = 0.15f;    ///< pairs farther apart are outliers (people, clutter)
  float icp_final_dist_m = 0.05f;  ///< the outlier distance shrinks to this
  float change_m = 0.05f;          ///< a pixel is foreground when nearer than the background by this + change_per_m2 z^2
  float change_per_m2 = 0.01f;
  float floor_margin_m = 0.06f;
  int min_blob_px = 150;
  DepthContinuity cluster{0.03f, 0.008f};
  float bridge_m = 0.15f;           ///< blobs this near (within bridge_gap_px) are one blob
  int bridge_gap_px = 3;
  float stack_cell_m = 0.10f;       ///< top-down footprint cells for joining the pieces of one body (0: off)
  int stack_reach_cells = 2;        ///< pieces whose footprints come this many cells near are one body
  bool require_human_shape = true;
  HumanCriteria human;

  void validate() const {
    if (!(splat_spacing_m > 0)) throw ConfigError("MapBackgroundOptions::splat_spacing_m", "> 0");
    if (!(map_voxel_m >= 0) || !std::isfinite(map_voxel_m)) throw ConfigError("MapBackgroundOptions::map_voxel_m", ">= 0 metres (0: off)");
    if (!(render_margin >= 0 && render_margin <= 1)) throw ConfigError("MapBackgroundOptions::render_margin", "a share of the image width in [0, 1]");
    if (icp_iterations < 0) throw ConfigError("MapBackgroundOptions::icp_iterations", ">= 0");
    if (icp_stride < 1) throw ConfigError("MapBackgroundOptions::icp_stride", ">= 1");
    if (!(icp_max_dist_m > 0)) throw ConfigError("MapBackgroundOptions::icp_max_dist_m", "> 0");
  }
};

/// Renders a world-frame map cloud as the depth image a camera at
/// `world_T_camera` would see, by z-buffered splats of `spacing_m` discs.
inline DepthImageMm render_map_depth(const Cloudf& map_world, const Transformf& world_T_camera, const Intrinsics& K,
                                     float spacing_m = 0.01f) {
  DepthImageMm out(K.width, K.height, 0);
  const Transformf c_T_w = world_T_camera.inverse();
  const Eigen::Matrix3f R = c_T_w.rotation.toRotationMatrix();
  for (Eigen::Index i = 0; i < map_world.cols(); ++i) {
    const Eigen::Vector3f p = R * map_world.col(i) + c_T_w.translation;
    if (p.z() < 0.2f) continue;
    const float u = float(K.fx) * p.x() / p.z() + float(K.cx), v = float(K.fy) * p.y() / p.z() + float(K.cy);
    const int r = std::max(0, int(std::ceil(0.5f * spacing_m * float(K.fx) / p.z())) - 1);
    const int ui = round_to_pixel(u), vi = round_to_pixel(v);
    if (ui + r < 0 || vi + r < 0 || ui - r >= K.width || vi - r >= K.height) continue;
    const auto z = std::uint16_t(std::min(65535.0f, std::round(p.z() * 1000.0f)));
    for (int dv = -r; dv <= r; ++dv)
      for (int du = -r; du <= r; ++du) {
        const int uu = ui + du, vv = vi + dv;
        if (uu < 0 || vv < 0 || uu >= K.width || vv >= K.height) continue;
        auto& o = out(uu, vv);
        if (o == 0 || z < o) o = z;
      }
  }
  return out;
}

/// Result of the projective point-to-plane ICP.
struct IcpResult {
  Transformf correction;   ///< maps current-view points onto the rendered view (camera frame)
  int iterations = 0;
  int pairs = 0;           ///< inlier pairs of the last iteration
  float rms_m = 0;         ///< point-to-plane RMS of the last iteration
  bool converged = false;
};

/// Projective point-to-plane ICP of the current depth (intrinsics `K`) onto
/// a reference depth seen from the same pose (intrinsics `Kr`: the same
/// camera, possibly with a larger image; data association by projection,
/// normals from the reference image): fast enough to run per frame.
inline IcpResult align_projective(DepthViewMm current, const Intrinsics& K, DepthViewMm reference, const Intrinsics& Kr,
                                  const MapBackgroundOptions& opt) {
  HAMON_ASSERT(Kr.width == reference.width() && Kr.height == reference.height(), "reference intrinsics differ from its size");
  const int W = K.width, H = K.height, Wr = Kr.width, Hr = Kr.height;
  auto point = [](const Intrinsics& I, DepthViewMm d, int u, int v) {
    return I.back_project<float>(float(u), float(v), 0.001f * d(u, v));
  };
  // Reference points and normals from central differences.
  IcpResult res;
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  Eigen::Vector3f t = Eigen::Vector3f::Zero();
  for (int it = 0; it < opt.icp_iterations; ++it) {
    const float frac = opt.icp_iterations > 1 ? float(it) / float(opt.icp_iterations - 1) : 1.0f;
    const float max_d = opt.icp_max_dist_m + (opt.icp_final_dist_m - opt.icp_max_dist_m) * frac;
    Eigen::Matrix<float, 6, 6> A = Eigen::Matrix<float, 6, 6>::Zero();
    Eigen::Matrix<float, 6, 1> b = Eigen::Matrix<float, 6, 1>::Zero();
    int pairs = 0;
    float sq = 0;
    for (int v = 1; v < H - 1; v += opt.icp_stride)
      for (int u = 1; u < W - 1; u += opt.icp_stride) {
        if (!current(u, v)) continue;
        const Eigen::Vector3f p = R * point(K, current, u, v) + t;
        if (p.z() <= 0.2f) continue;
        const int ru = round_to_pixel(Kr.fx * p.x() / p.z() + Kr.cx), rv = round_to_pixel(Kr.fy * p.y() / p.z() + Kr.cy);
        if (ru < 1 || rv < 1 || ru >= Wr - 1 || rv >= Hr - 1) continue;
        if (!reference(ru, rv) || !reference(ru + 1, rv) || !reference(ru - 1, rv) || !reference(ru, rv + 1) ||
            !reference(ru, rv - 1))
          continue;
        const Eigen::Vector3f q = point(Kr, reference, ru, rv);
        const Eigen::Vector3f dx = point(Kr, reference, ru + 1, rv) - point(Kr, reference, ru - 1, rv);
        const Eigen::Vector3f dy = point(Kr, reference, ru, rv + 1) - point(Kr, reference, ru, rv - 1);
        Eigen::Vector3f n = dx.cross(dy);
        const float nn = n.norm();
        if (nn < 1e-9f) continue;
        n /= nn;
        if (dx.norm() > 0.1f || dy.norm() > 0.1f) continue;  // a depth edge: no stable normal
        const float r = n.dot(p - q);
        if (std::abs(r) > max_d || (p - q).norm() > 2 * max_d) continue;
        // J = [p x n; n], the cross product written out: GCC 12 warns
        // (-Warray-bounds, a false positive) on Eigen's SSE cross of a
        // temporary inside the comma initialiser.
        Eigen::Matrix<float, 6, 1> J;
        J << p.y() * n.z() - p.z() * n.y(), p.z() * n.x() - p.x() * n.z(), p.x() * n.y() - p.y() * n.x(), n.x(), n.y(), n.z();
        A += J * J.transpose();
        b -= J * r;
        sq += r * r;
        ++pairs;
      }
    res.iterations = it + 1;
    res.pairs = pairs;
    res.rms_m = pairs ? std::sqrt(sq / float(pairs)) : 0.0f;
    if (pairs < 50) return res;  // not converged: too little overlap
    const Eigen::Matrix<float, 6, 1> x = A.ldlt().solve(b);
    if (!x.allFinite()) return res;
    const Eigen::Vector3f w = x.head<3>();
    const float angle = w.norm();
    const Eigen::Matrix3f dR =
        angle > 1e-12f ? Eigen::AngleAxisf(angle, w / angle).toRotationMatrix() : Eigen::Matrix3f::Identity();
    R = dR * R;
    t = dR * t + x.tail<3>();
    if (angle < 1e-5f && x.tail<3>().norm() < 1e-5f) {
      res.converged = true;
      break;
    }
  }
  res.converged = res.converged || res.pairs >= 50;
  res.correction.rotation = Eigen::Quaternionf(R);
  res.correction.translation = t;
  return res;
}

/// The same, the reference seen by the same camera with the same image.
inline IcpResult align_projective(DepthViewMm current, DepthViewMm reference, const Intrinsics& K,
                                  const MapBackgroundOptions& opt) {
  return align_projective(current, K, reference, K, opt);
}

/// Map-based background removal. The map is given once; each call takes the
/// current depth and the localisation's camera pose.
class MapBackgroundRemoval {
 public:
  MapBackgroundRemoval(Cloudf map_world, MapBackgroundOptions opt = {}) : map_(std::move(map_world)), opt_(opt) {
    opt_.validate();
    if (opt_.map_voxel_m > 0 && map_.cols() > 0) map_ = octree::voxel_centroids(map_, opt_.map_voxel_m);
  }
  /// The map as rendered (after thinning).
  [[nodiscard]] const Cloudf& map() const noexcept { return map_; }

  struct Output {
    DetectResult result;
    /// The rendered background, seen from the localisation's pose with the
    /// image `margin_px` larger on every side (`K.padded(margin_px)`).
    DepthImageMm background;
    int margin_px = 0;
    IcpResult icp;
    Transformf world_T_camera;   ///< the corrected camera pose
  };

  [[nodiscard]] Output operator()(DepthViewMm depth_mm, const Intrinsics& K, const Transformf& world_T_camera) const {
    HAMON_ASSERT(K.width == depth_mm.width() && K.height == depth_mm.height(), "intrinsics differ from the image size");
    Output out;
    out.world_T_camera = world_T_camera;
    if (count_valid_depth(depth_mm) < depth_mm.size() / 50) {
      out.result.status = DetectStatus::no_depth;
      return out;
    }
    out.margin_px = int(std::ceil(opt_.render_margin * float(K.width)));
    const Intrinsics Kr = K.padded(out.margin_px);
    DepthImageMm bg = render_map_depth(map_, world_T_camera, Kr, opt_.splat_spacing_m);
    if (count_valid_depth(bg) < bg.size() / 20) {
      out.result.status = DetectStatus::no_background;
      out.background = std::move(bg);
      return out;
    }
    out.icp = align_projective(depth_mm, K, bg.view(), Kr, opt_);
    if (!out.icp.converged) {
      out.result.status = DetectStatus::alignment_failed;
      out.background = std::move(bg);
      return out;
    }
    // current = correction * camera point; the background camera sits at
    // world_T_camera, so the corrected pose is world_T_camera * correction.
    out.world_T_camera = world_T_camera * out.icp.correction;
    // The change test looks each current point up where the correction puts
    // it in the render (as the ICP associates), so the map is rendered once.
    const Eigen::Matrix3f Rc = out.icp.correction.rotation.toRotationMatrix();
    const Eigen::Vector3f tc = out.icp.correction.translation;
    const GroundPlane ground = GroundPlane::from_world_pose(out.world_T_camera);
    const Transformf g_T_c = ground.ground_T_camera();
    const Eigen::Matrix3f Rg = g_T_c.rotation.toRotationMatrix();
    const int W = K.width, H = K.height;
    Mask changed(W, H, 0);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const std::uint16_t d = depth_mm(u, v);
        if (!d) continue;
        const Eigen::Vector3f pc = K.back_project<float>(float(u), float(v), 0.001f * d);
        const Eigen::Vector3f pg = Rg * pc + g_T_c.translation;
        if (pg.z() < opt_.floor_margin_m) continue;
        const Eigen::Vector3f pr = Rc * pc + tc;  // in the rendered camera
        if (pr.z() <= 0.2f) continue;
        const int ru = round_to_pixel(Kr.fx * pr.x() / pr.z() + Kr.cx), rv = round_to_pixel(Kr.fy * pr.y() / pr.z() + Kr.cy);
        if (ru < 0 || rv < 0 || ru >= Kr.width || rv >= Kr.height) continue;  // beyond the margin: unknown
        const std::uint16_t b = bg(ru, rv);
        const float z = pr.z();
        const bool in_front = b == 0 || 0.001f * b - z > opt_.change_m + opt_.change_per_m2 * z * z;
        if (in_front) changed(u, v) = 255;
      }
    auto blobs = depth_blobs(depth_mm, K, [&](int u, int v) { return changed(u, v) != 0; }, opt_.cluster, opt_.bridge_m,
                             opt_.bridge_gap_px, opt_.min_blob_px);
    // A person bent towards the camera: torso and legs apart in depth, one footprint.
    if (opt_.stack_cell_m > 0)
      blobs = merge_stacked(
          blobs,
          [&](int u, int v) -> Eigen::Vector2f {
            return (Rg * K.back_project<float>(float(u), float(v), 0.001f * depth_mm(u, v)) + g_T_c.translation).head<2>();
          },
          opt_.stack_cell_m, opt_.stack_reach_cells);
    for (const auto& c : blobs.list) {
      Mask m = component_mask(blobs, c.label);
      PersonDetection p;
      p.geometry = measure_blob(depth_mm, K, m.view(), ground);
      p.kind = classify_blob(p.geometry, opt_.human);
      if (opt_.require_human_shape && p.kind == BlobKind::not_human) continue;
      p.mask = std::move(m);
      p.head_camera = p.geometry.top_point;
      p.method = DetectionMethod::map;
      p.score = 1.0f;
      out.result.people.push_back(std::move(p));
    }
    out.background = std::move(bg);
    return out;
  }

 private:
  Cloudf map_;
  MapBackgroundOptions opt_;
};

}  // namespace hamon::detect
