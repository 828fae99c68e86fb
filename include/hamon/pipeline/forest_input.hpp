#pragma once
/// \file
/// The image size the body-part forest expects. Its depth features' offsets
/// are in pixel·metres at the width it was trained at (hamon-train-parts:
/// QVGA, 320 pixels): on a VGA frame every probe would land at half the
/// distance it was trained for. `forest_input()` subsamples a frame that is
/// an integer multiple of the model's width to that width (every k-th
/// pixel, the intrinsics divided by k, so 3D joint positions come out in the
/// same camera frame). `forest_view()` then gives what the forest reads,
/// whether or not the frame was subsampled.
#include <optional>
#include <string>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"

namespace hamon::pipeline {

/// Depth, mask and intrinsics at the forest's width.
struct ForestInput {
  DepthImageMm depth;
  Mask mask;
  Intrinsics intrinsics;
  int factor = 1;  ///< the subsampling factor k
};

/// The frame at `model_width`, or nothing when it is used as it is: its
/// width is not an integer multiple k >= 2 of `model_width` (or
/// `model_width` is 0). An empty `mask` stays empty. Throws InputError when
/// the mask or the intrinsics differ from the depth image in size.
[[nodiscard]] inline std::optional<ForestInput> forest_input(DepthViewMm depth, MaskView mask, const Intrinsics& K,
                                                             int model_width) {
  if (K.width != depth.width() || K.height != depth.height())
    throw InputError("forest_input: intrinsics " + std::to_string(K.width) + "x" + std::to_string(K.height) +
                     " differ from depth " + std::to_string(depth.width()) + "x" + std::to_string(depth.height()));
  if (!mask.empty() && (mask.width() != depth.width() || mask.height() != depth.height()))
    throw InputError("forest_input: mask " + std::to_string(mask.width()) + "x" + std::to_string(mask.height()) +
                     " differs from depth " + std::to_string(depth.width()) + "x" + std::to_string(depth.height()));
  if (model_width <= 0 || depth.width() < 2 * model_width || depth.width() % model_width != 0) return std::nullopt;
  const int k = depth.width() / model_width, h = depth.height() / k;
  if (h < 1) return std::nullopt;
  ForestInput in;
  in.factor = k;
  in.depth = DepthImageMm(model_width, h);
  if (!mask.empty()) in.mask = Mask(model_width, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < model_width; ++u) {
      in.depth(u, v) = depth(k * u, k * v);
      if (!mask.empty()) in.mask(u, v) = mask(k * u, k * v);
    }
  // Pixel (u, v) is the frame's pixel (k u, k v): u_frame = fx X / Z + cx.
  in.intrinsics = {K.fx / k, K.fy / k, K.cx / k, K.cy / k, model_width, h};
  return in;
}

/// What the forest reads: depth, mask and intrinsics, as views.
struct ForestView {
  DepthViewMm depth;
  MaskView mask;
  Intrinsics intrinsics;
};

/// `small`'s images when forest_input() subsampled the frame, else the
/// frame's own. The views refer to `small` or to the frame, so both must
/// outlive them (a temporary `small` is refused at compile time).
[[nodiscard]] inline ForestView forest_view(const std::optional<ForestInput>& small, DepthViewMm depth, MaskView mask,
                                            const Intrinsics& K) {
  if (small) return {small->depth.view(), small->mask.view(), small->intrinsics};
  return {depth, mask, K};
}
ForestView forest_view(std::optional<ForestInput>&&, DepthViewMm, MaskView, const Intrinsics&) = delete;

}  // namespace hamon::pipeline
