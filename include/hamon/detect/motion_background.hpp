#pragma once
/// \file
/// Motion-based background removal (seed 3.2, the NiTE-like BGR): depth
/// changes between successive frames are candidate foreground, clustered,
/// small clusters dropped as noise, the whole step aborted when most of the
/// image changes (the camera moves), and region growing from the changed
/// pixels fills the foreground mask. Unlike NiTE's, a person found once stays
/// found while still: last frame's foreground seeds this frame's growing
/// wherever it is still nearer than the learned background.
#include <cmath>
#include <optional>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/detect/components.hpp"
#include "hamon/detect/ground_plane.hpp"
#include "hamon/detect/human_blob.hpp"
#include "hamon/detect/person.hpp"

namespace hamon::detect {

struct MotionBackgroundOptions {
  float change_m = 0.04f;           ///< a depth change counts above change_m + change_per_m2 * z^2
  float change_per_m2 = 0.012f;
  int min_change_px = 40;           ///< changed clusters smaller than this are noise (QVGA)
  float max_change_fraction = 0.5f; ///< above this share of the image the camera is taken as moving
  DepthContinuity grow{0.03f, 0.008f};  ///< region growing link
  float floor_margin_m = 0.06f;     ///< growing never enters the floor
  float grow_radius_m = 0.5f;       ///< growing stays within this horizontal distance of the seed it started from
  int min_blob_px = 150;            ///< grown blobs smaller than this are dropped
  float background_learn = 0.1f;    ///< how fast a static pixel's background follows the depth
  float bridge_m = 0.15f;           ///< blobs this near (within bridge_gap_px) are one blob
  int bridge_gap_px = 3;
  bool require_human_shape = true;  ///< keep only blobs passing HumanCriteria
  /// Pixels in front of their learned background (confident, by more than
  /// the change threshold) are changes too, not only pixels that came nearer
  /// since the last frame. A person walking straight at the camera comes
  /// about 3 cm nearer per frame, below the frame-to-frame threshold, but
  /// the background lags behind them (it learns 10 % per frame). Off by
  /// default, the seed's test: on, motion removal alone finds far more
  /// walkers (eval-detect's walk case 85 % of frames against 47.5 %, the
  /// same false positives), but in the integrated loop its masks then win
  /// frames that a later method segments better, and eval-pipeline's joint
  /// error rises from 0.049 to 0.058 m (docs/detect.md). A loop with a map
  /// publishes the map's mask for the people motion finds
  /// (pipeline::DetectionLoopOptions::map_mask_min_iou).
  bool background_changes = false;
  HumanCriteria human;

  void validate() const {
    if (!(change_m > 0)) throw ConfigError("MotionBackgroundOptions::change_m", "> 0");
    if (!(max_change_fraction > 0 && max_change_fraction <= 1))
      throw ConfigError("MotionBackgroundOptions::max_change_fraction", "in (0, 1]");
    if (!(grow_radius_m > 0)) throw ConfigError("MotionBackgroundOptions::grow_radius_m", "> 0");
    if (!(background_learn >= 0 && background_learn <= 1))
      throw ConfigError("MotionBackgroundOptions::background_learn", "in [0, 1]");
  }
};

/// A stream processor: call `update` once per frame, in order.
class MotionBackgroundRemoval {
 public:
  explicit MotionBackgroundRemoval(MotionBackgroundOptions opt = {}) : opt_(opt) { opt_.validate(); }

  /// Forgets everything (e.g. after the robot moved).
  void reset() {
    prev_ = {};
    background_ = {};
    foreground_ = {};
    bg_age_.clear();
  }

  DetectResult update(DepthViewMm depth_mm, const Intrinsics& K, const GroundPlane& ground) {
    const int W = depth_mm.width(), H = depth_mm.height();
    HAMON_ASSERT(K.width == W && K.height == H, "intrinsics differ from the image size");
    DetectResult res;
    if (count_valid_depth(depth_mm) < depth_mm.size() / 50) {
      res.status = DetectStatus::no_depth;
      return res;
    }
    if (prev_.width() != W || prev_.height() != H) {
      prev_ = DepthImageMm(depth_mm);
      background_ = Image<float>(W, H, 0.0f);
      for (std::size_t i = 0; i < prev_.size(); ++i) background_.pixels()[i] = 0.001f * prev_.pixels()[i];
      foreground_ = Mask(W, H, 0);
      res.status = DetectStatus::warming_up;
      return res;
    }
    auto threshold = [&](float z) { return opt_.change_m + opt_.change_per_m2 * z * z; };
    // 1. Pixels that came nearer since the last frame (where a person now is).
    Mask changed(W, H, 0);
    std::size_t n_changed = 0, n_valid = 0;
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const std::uint16_t d = depth_mm(u, v), p = prev_(u, v);
        if (!d) continue;
        ++n_valid;
        const float z = 0.001f * d, thr = threshold(z);
        const bool nearer = p ? (0.001f * p - z > thr) : false;
        const bool farther = p ? (z - 0.001f * p > thr) : false;
        if (nearer || farther) ++n_changed;
        const float bg = background_(u, v);
        const bool before_background = opt_.background_changes && bg != 0.0f && bg - z > thr && bg_confident(u, v);
        if (nearer || before_background) changed(u, v) = 255;
      }
    if (float(n_changed) > opt_.max_change_fraction * float(n_valid)) {
      reset();
      prev_ = DepthImageMm(depth_mm);
      background_ = Image<float>(W, H, 0.0f);
      for (std::size_t i = 0; i < prev_.size(); ++i) background_.pixels()[i] = 0.001f * prev_.pixels()[i];
      foreground_ = Mask(W, H, 0);
      res.status = DetectStatus::camera_moving;
      return res;
    }
    // 2. Small changed clusters are noise.
    auto ch = label_components(
        W, H, [&](int u, int v) { return changed(u, v) != 0; },
        [&](int ua, int va, int ub, int vb) { return opt_.grow(depth_mm(ua, va), depth_mm(ub, vb)); }, opt_.min_change_px);
    // 3. Seeds: surviving changes, and last frame's foreground still in front of the background.
    const Transformf g_T_c = ground.ground_T_camera();
    const Eigen::Matrix3f R = g_T_c.rotation.toRotationMatrix();
    auto ground_of = [&](int u, int v) -> Eigen::Vector3f {
      return R * K.back_project<float>(float(u), float(v), 0.001f * depth_mm(u, v)) + g_T_c.translation;
    };
    auto above_floor = [&](int u, int v) { return ground_of(u, v).z() > opt_.floor_margin_m; };
    std::vector<std::uint8_t> seed(std::size_t(W) * H, 0);
    for (std::size_t i = 0; i < seed.size(); ++i) {
      const int u = int(i % std::size_t(W)), v = int(i / std::size_t(W));
      const std::uint16_t d = depth_mm.data()[std::size_t(v) * depth_mm.stride() + u];
      if (!d) continue;
      const float z = 0.001f * d, bg = background_.pixels()[i];
      const bool in_front = bg == 0.0f || bg - z > threshold(z);
      if (ch.labels.pixels()[i] != 0 && above_floor(u, v)) seed[i] = 1;
      else if (foreground_.pixels()[i] && in_front && above_floor(u, v)) seed[i] = 1;
    }
    // 4. Region growing over depth-continuous, above-floor pixels, each
    // region within grow_radius_m (on the floor plane) of its seed, so that a
    // walker brushing past a bed or a table does not take the furniture along.
    Mask fg(W, H, 0);
    std::vector<std::int32_t> stack;
    std::vector<Eigen::Vector2f> origin(seed.size(), Eigen::Vector2f::Zero());
    for (std::size_t i = 0; i < seed.size(); ++i)
      if (seed[i]) {
        fg.pixels()[i] = 255;
        origin[i] = ground_of(int(i % std::size_t(W)), int(i / std::size_t(W))).head<2>();
        stack.push_back(std::int32_t(i));
      }
    const float r2 = opt_.grow_radius_m * opt_.grow_radius_m;
    while (!stack.empty()) {
      const auto i = stack.back();
      stack.pop_back();
      const int u = i % W, v = i / W;
      const int nu[4] = {u + 1, u - 1, u, u}, nv[4] = {v, v, v + 1, v - 1};
      for (int k = 0; k < 4; ++k) {
        if (nu[k] < 0 || nv[k] < 0 || nu[k] >= W || nv[k] >= H || fg(nu[k], nv[k])) continue;
        if (!opt_.grow(depth_mm(u, v), depth_mm(nu[k], nv[k]))) continue;
        const Eigen::Vector3f gj = ground_of(nu[k], nv[k]);
        if (gj.z() <= opt_.floor_margin_m || (gj.head<2>() - origin[std::size_t(i)]).squaredNorm() > r2) continue;
        // Never grow into pixels that sit on the learned background, nor
        // into revealed background: a surface farther than what this pixel
        // last learned is what a moving person uncovered (behind a person
        // who was there when the background was first taken), and growing
        // into it leaves a "ghost" of the person on the wall behind.
        const float z = 0.001f * depth_mm(nu[k], nv[k]), bg = background_(nu[k], nv[k]);
        if (bg != 0.0f && z - bg > threshold(z)) continue;
        if (bg != 0.0f && std::abs(bg - z) < 0.5f * threshold(z) && !seed[std::size_t(nv[k]) * W + nu[k]] &&
            bg_confident(nu[k], nv[k]))
          continue;
        fg(nu[k], nv[k]) = 255;
        origin[std::size_t(nv[k]) * W + nu[k]] = origin[std::size_t(i)];
        stack.push_back(nv[k] * W + nu[k]);
      }
    }
    // 5. Blobs, human check.
    const auto blobs = depth_blobs(depth_mm, K, [&](int u, int v) { return fg(u, v) != 0; }, opt_.grow, opt_.bridge_m,
                                   opt_.bridge_gap_px, opt_.min_blob_px);
    Mask kept(W, H, 0);
    for (const auto& b : blobs.list) {
      Mask m = component_mask(blobs, b.label);
      PersonDetection p;
      p.geometry = measure_blob(depth_mm, K, m.view(), ground);
      p.kind = classify_blob(p.geometry, opt_.human);
      if (opt_.require_human_shape && p.kind == BlobKind::not_human) continue;
      for (std::size_t i = 0; i < m.size(); ++i) kept.pixels()[i] |= m.pixels()[i];
      p.mask = std::move(m);
      p.head_camera = p.geometry.top_point;
      p.method = DetectionMethod::motion;
      p.score = 1.0f;
      res.people.push_back(std::move(p));
    }
    // 6. Background learning outside the foreground; remember this frame.
    if (bg_age_.size() != kept.size()) bg_age_.assign(kept.size(), 0);
    for (std::size_t i = 0; i < kept.size(); ++i) {
      const int u = int(i % std::size_t(W)), v = int(i / std::size_t(W));
      const std::uint16_t d = depth_mm(u, v);
      if (!d) continue;
      float& bg = background_.pixels()[i];
      const float z = 0.001f * d;
      if (kept.pixels()[i]) continue;
      // Farther readings are revealed background: take them at once, and
      // trust them (growing stops at confident background at once).
      const bool revealed = bg != 0.0f && z - bg > threshold(z);
      bg = (bg == 0.0f || z > bg) ? z : bg + opt_.background_learn * (z - bg);
      bg_age_[i] = std::uint8_t(std::min(255, revealed ? std::max(3, bg_age_[i] + 1) : bg_age_[i] + 1));
    }
    foreground_ = std::move(kept);
    prev_ = DepthImageMm(depth_mm);
    return res;
  }

 private:
  bool bg_confident(int u, int v) const {
    const std::size_t i = std::size_t(v) * std::size_t(prev_.width()) + std::size_t(u);
    return i < bg_age_.size() && bg_age_[i] >= 3;
  }

  MotionBackgroundOptions opt_;
  DepthImageMm prev_;
  Image<float> background_;
  std::vector<std::uint8_t> bg_age_;
  Mask foreground_;
};

}  // namespace hamon::detect
