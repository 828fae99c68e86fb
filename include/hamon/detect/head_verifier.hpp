#pragma once
/// \file
/// Verification of a head candidate (seed 3.4, second stage) by the shape of
/// head and shoulders in the segmented person: the slab just below the top
/// must be head-wide and the slab a head lower shoulder-wide and clearly
/// wider. Walls, cupboard tops and poles fail one of the two. This geometric
/// test needs no training and no colour; it stands where the seed matches
/// LINEMOD head-and-shoulders templates.
#include <Eigen/Core>
#include <algorithm>
#include <concepts>
#include <optional>
#include <vector>

#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/detect/ground_plane.hpp"
#include "hamon/detect/head_detector.hpp"

namespace hamon::detect {

struct HeadShoulderOptions {
  float head_slab_top_m = 0.06f, head_slab_bottom_m = 0.18f;        ///< below the head point
  float shoulder_slab_top_m = 0.28f, shoulder_slab_bottom_m = 0.45f;
  float min_head_w_m = 0.09f, max_head_w_m = 0.34f;
  float min_shoulder_w_m = 0.18f, max_shoulder_w_m = 0.85f;
  float min_widening = 1.15f;    ///< shoulders / head width (a side view is barely wider)
  int min_points = 8;            ///< per slab
  /// A slab with a pixel this near the left or right image border may be
  /// cut by it (a person at the edge of the view): its measured width is
  /// only a lower bound, so its minimum width is scaled by
  /// `truncated_min_fraction`. 0 = no border rule.
  int border_px = 2;
  float truncated_min_fraction = 0.5f;
  /// The minimum width `w` of a slab, scaled when the border cuts it.
  [[nodiscard]] float min_width(float w, bool truncated) const { return w * (truncated ? truncated_min_fraction : 1.f); }
};

struct HeadShoulderScore {
  bool ok = false;
  bool sizes_ok = false;  ///< every check but the widening (ok, or a person seen from the side)
  bool head_truncated = false, shoulders_truncated = false;  ///< the slab reaches the image border
  float head_width_m = 0, shoulder_width_m = 0;
  int head_points = 0, shoulder_points = 0;
  /// Confidence in [0, 1] of an accepted test: how much wider the shoulders are.
  [[nodiscard]] float confidence() const { return std::min(1.0f, shoulder_width_m / (head_width_m * 2.5f)); }
};

/// Measures the widths across the line of sight (ground frame) of the two
/// slabs of the `mask` below the head point `head_ground`.
inline HeadShoulderScore verify_head_shoulders(DepthViewMm depth_mm, const Intrinsics& K, const GroundPlane& ground,
                                               MaskView mask, const Eigen::Vector3f& head_ground,
                                               const HeadShoulderOptions& opt = {}) {
  const Transformf g_T_c = ground.ground_T_camera();
  const Eigen::Matrix3f R = g_T_c.rotation.toRotationMatrix();
  // Across the line of sight from the camera (at ground (0, 0)) to the head.
  Eigen::Vector2f across(-head_ground.y(), head_ground.x());
  if (across.norm() < 1e-6f) across = Eigen::Vector2f::UnitY();
  across.normalize();
  std::vector<float> head, shoulder;
  HeadShoulderScore s;
  const int W = depth_mm.width();
  for (int v = 0; v < depth_mm.height(); ++v)
    for (int u = 0; u < W; ++u) {
      if (!mask(u, v) || !depth_mm(u, v)) continue;
      const Eigen::Vector3f g = R * K.back_project<float>(float(u), float(v), 0.001f * depth_mm(u, v)) + g_T_c.translation;
      const float below = head_ground.z() - g.z();
      const float a = (g.head<2>() - head_ground.head<2>()).dot(across);
      const bool at_border = u < opt.border_px || u >= W - opt.border_px;
      if (below >= opt.head_slab_top_m && below <= opt.head_slab_bottom_m) {
        head.push_back(a);
        s.head_truncated |= at_border;
      }
      if (below >= opt.shoulder_slab_top_m && below <= opt.shoulder_slab_bottom_m) {
        shoulder.push_back(a);
        s.shoulders_truncated |= at_border;
      }
    }
  s.head_points = int(head.size());
  s.shoulder_points = int(shoulder.size());
  auto width = [](std::vector<float>& x) {
    if (x.size() < 2) return 0.0f;
    std::sort(x.begin(), x.end());
    return x[x.size() * 97 / 100] - x[x.size() * 3 / 100];
  };
  s.head_width_m = width(head);
  s.shoulder_width_m = width(shoulder);
  const float min_head = opt.min_width(opt.min_head_w_m, s.head_truncated);
  const float min_shoulder = opt.min_width(opt.min_shoulder_w_m, s.shoulders_truncated);
  s.sizes_ok = s.head_points >= opt.min_points && s.shoulder_points >= opt.min_points &&
               s.head_width_m >= min_head && s.head_width_m <= opt.max_head_w_m &&
               s.shoulder_width_m >= min_shoulder && s.shoulder_width_m <= opt.max_shoulder_w_m;
  s.ok = s.sizes_ok && s.shoulder_width_m >= opt.min_widening * s.head_width_m;
  return s;
}

/// The verdict of a head verifier policy (seed 3.4, second stage).
struct HeadVerdict {
  bool ok = false;
  float score = 0;  ///< confidence in [0, 1]
};

/// A head verifier policy: `v(depth, K, ground, mask, candidate) -> HeadVerdict`,
/// where `mask` is the candidate's segmented silhouette (255 inside) and the
/// candidate its head point. `GeometricHeadVerifier` (below, Eigen only) and
/// `LinemodVerifier` (linemod_verifier.hpp, OpenCV) are the two policies;
/// `AllOf` requires both.
template <class V>
concept HeadVerifierFor = requires(const V& v, DepthViewMm d, const Intrinsics& K, const GroundPlane& g, MaskView m,
                                   const HeadCandidate& c) {
  { v(d, K, g, m, c) } -> std::convertible_to<HeadVerdict>;
};

/// The geometric head-and-shoulders test as a policy.
struct GeometricHeadVerifier {
  HeadShoulderOptions options;

  [[nodiscard]] HeadVerdict operator()(DepthViewMm depth_mm, const Intrinsics& K, const GroundPlane& ground, MaskView mask,
                                       const HeadCandidate& c) const {
    const auto hs = verify_head_shoulders(depth_mm, K, ground, mask, c.head_ground, options);
    if (!hs.ok) return {};
    return {true, hs.confidence()};
  }
};

/// Both policies must accept (the score is the smaller one). The cheap one
/// goes first: `b` only runs when `a` accepted.
template <HeadVerifierFor A, HeadVerifierFor B>
struct AllOf {
  A a;
  B b;
  [[nodiscard]] HeadVerdict operator()(DepthViewMm depth_mm, const Intrinsics& K, const GroundPlane& ground, MaskView mask,
                                       const HeadCandidate& c) const {
    const HeadVerdict va = a(depth_mm, K, ground, mask, c);
    if (!va.ok) return va;
    const HeadVerdict vb = b(depth_mm, K, ground, mask, c);
    return {vb.ok, std::min(va.score, vb.score)};
  }
};

/// The share of a blob's head rows whose outline, on the left or the right,
/// touches a surface nearer to the camera than the blob by more than
/// `margin_m` (looking `probe_px` pixels beyond the outline). The head rows
/// are the mask rows whose outline pixels lie within `slab_m` below
/// `top_m` (ground heights). A person's head is outlined against what lies
/// behind it; a strip of a cupboard that a nearer person cuts out of it is
/// outlined, on one side, by that person: share near 1. 0 for a blob without
/// head rows.
inline float occluded_outline_share(DepthViewMm depth_mm, const Intrinsics& K, const GroundPlane& ground, MaskView mask, float top_m,
                                    float slab_m = 0.3f, float margin_m = 0.2f, int probe_px = 8) {
  const Transformf g_T_c = ground.ground_T_camera();
  const int W = std::min(depth_mm.width(), mask.width()), H = std::min(depth_mm.height(), mask.height());
  const auto height_of = [&](int u, int v) {
    return (g_T_c * K.back_project<float>(float(u), float(v), 0.001f * depth_mm(u, v))).z();
  };
  // Is a pixel within probe_px beyond (u, v), stepping by du, nearer than (u, v) by margin_m?
  const auto nearer_beyond = [&](int u, int v, int du) {
    const float z = 0.001f * depth_mm(u, v);
    for (int k = 1; k <= probe_px; ++k) {
      const int x = u + du * k;
      if (x < 0 || x >= W) return false;
      if (mask(x, v)) continue;
      if (depth_mm(x, v) && 0.001f * depth_mm(x, v) < z - margin_m) return true;
    }
    return false;
  };
  int rows = 0, occluded = 0;
  for (int v = 0; v < H; ++v) {
    int u0 = -1, u1 = -1;
    for (int u = 0; u < W; ++u)
      if (mask(u, v) && depth_mm(u, v)) {
        if (u0 < 0) u0 = u;
        u1 = u;
      }
    if (u0 < 0) continue;
    const float h0 = height_of(u0, v), h1 = height_of(u1, v);
    if (std::max(h0, h1) < top_m - slab_m) continue;
    ++rows;
    occluded += nearer_beyond(u0, v, -1) || nearer_beyond(u1, v, +1);
  }
  return rows ? float(occluded) / float(rows) : 0.f;
}

/// The geometric test where it is sure, and the verdict of `side` where it
/// is not. Seen from the side, the shoulders are barely wider than the head
/// across the line of sight, so the geometric test cannot tell a person
/// walking across the view from a post or a cupboard's corner; a policy that
/// knows side views (LINEMOD templates rendered at every yaw) can. Head and
/// shoulder sizes are always required. The geometric test alone decides
/// only when the shoulders are at least `sure_widening` times as wide as the
/// head: people seen from the front or at an angle were 2.2-3.3 times as
/// wide in eval-detect, people in profile 1.0-1.35 and the furniture edges
/// that passed the plain test 1.17-1.23. Every candidate below that goes to
/// `side`. `sure_widening` = options.min_widening gives the plain test its
/// say over the whole range (the policy before this rule).
///
/// The shoulder slab's minimum width differs by path: `options.min_shoulder_w_m`
/// (a frontal width) for the geometric verdict, `side_min_shoulder_w_m` for
/// the candidates handed to `side`. Across the line of sight a profile's
/// shoulder slab is the chest's depth: 0.16-0.17 m for eval-pipeline's
/// thinnest user walking across the view, under the frontal 0.18 m, so
/// that user never reached the templates.
///
/// A candidate whose head rows are mostly outlined by a nearer surface
/// (occluded_outline_share at least `side_max_occluded_share`) is not handed
/// to `side`: a person walking in front of a tall cupboard cuts strips out
/// of it, 1.9 m high and 0.2-0.3 m wide, whose flat tops the side-view
/// templates took for heads in profile (eval-detect's walking case at 30
/// frames: 2 false detections). 1 turns the check off.
template <HeadVerifierFor Side>
struct GeometricOrSideView {
  HeadShoulderOptions options;
  Side side;
  float sure_widening = 1.5f;
  float side_min_shoulder_w_m = 0.12f;
  float side_max_occluded_share = 0.5f;
  [[nodiscard]] HeadVerdict operator()(DepthViewMm depth_mm, const Intrinsics& K, const GroundPlane& ground, MaskView mask,
                                       const HeadCandidate& c) const {
    HeadShoulderOptions o = options;
    o.min_shoulder_w_m = std::min(options.min_shoulder_w_m, side_min_shoulder_w_m);
    const auto hs = verify_head_shoulders(depth_mm, K, ground, mask, c.head_ground, o);
    if (!hs.sizes_ok) return {};
    const float frontal_min = options.min_width(options.min_shoulder_w_m, hs.shoulders_truncated);
    if (hs.ok && hs.shoulder_width_m >= frontal_min && hs.shoulder_width_m >= sure_widening * hs.head_width_m)
      return {true, hs.confidence()};
    if (side_max_occluded_share < 1.f &&
        occluded_outline_share(depth_mm, K, ground, mask, c.head_ground.z()) >= side_max_occluded_share)
      return {};
    return side(depth_mm, K, ground, mask, c);
  }
};

/// The head of a background-removal blob: its highest point above the floor
/// (empty when the blob has no depth).
inline std::optional<HeadCandidate> blob_head(DepthViewMm depth_mm, const Intrinsics& K, const GroundPlane& ground,
                                              MaskView mask) {
  const Transformf g_T_c = ground.ground_T_camera();
  std::optional<HeadCandidate> best;
  for (int v = 0; v < depth_mm.height(); ++v)
    for (int u = 0; u < depth_mm.width(); ++u)
      if (mask(u, v) && depth_mm(u, v)) {
        const Eigen::Vector3f pc = K.back_project<float>(float(u), float(v), 0.001f * depth_mm(u, v));
        const Eigen::Vector3f g = g_T_c * pc;
        if (!best || g.z() > best->head_ground.z()) {
          best = HeadCandidate{};
          best->head_camera = pc;
          best->head_ground = g;
          best->u = u;
          best->v = v;
        }
      }
  return best;
}

/// Head-and-shoulders test of a blob from a background removal: its highest
/// point is the head. Background removals find moved furniture and shadows as
/// readily as people; this keeps only blobs shaped like a person from above.
inline HeadShoulderScore verify_blob(DepthViewMm depth_mm, const Intrinsics& K, const GroundPlane& ground, MaskView mask,
                                     const HeadShoulderOptions& opt = {}) {
  const auto head = blob_head(depth_mm, K, ground, mask);
  if (!head) return {};
  return verify_head_shoulders(depth_mm, K, ground, mask, head->head_ground, opt);
}

/// Any verifier policy applied to a background-removal blob, its highest
/// point taken as the head.
template <HeadVerifierFor V>
[[nodiscard]] HeadVerdict verify_blob_with(const V& verifier, DepthViewMm depth_mm, const Intrinsics& K,
                                           const GroundPlane& ground, MaskView mask) {
  const auto head = blob_head(depth_mm, K, ground, mask);
  if (!head) return {};
  return verifier(depth_mm, K, ground, mask, *head);
}

}  // namespace hamon::detect
