#pragma once
/// \file
/// Shotton's depth-comparison feature (seed 5.2.1, eq. 1; Shotton et al. 2011):
///   f(I, x) = d_I(x + u / d_I(x)) - d_I(x + v / d_I(x)),
/// offsets u, v in pixel·metres (a pixel offset at 1 m depth), divided by the
/// depth at x in metres so that a fixed world offset gives the same feature
/// near or far. The response is in millimetres. Background, missing depth and
/// probes outside the image read as a large constant depth (`background_mm`),
/// so a probe off the body gives a large positive difference.
///
/// The family evaluates on a *prepared* depth image (`prepare_depth`): raw
/// millimetres where 0 (no reading) and, when a mask is given, every pixel
/// outside it are replaced by `background_mm` once per frame, so the per-node
/// test needs no branch for missing data.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "hamon/core/assert.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/random.hpp"
#include "hamon/forest/forest.hpp"

namespace hamon::forest {

/// A pixel of a prepared depth image as the feature's query.
struct DepthPixel {
  const std::uint16_t* depth = nullptr;  ///< prepared depth (mm), row-major
  int width = 0, height = 0;
  std::ptrdiff_t stride = 0;  ///< elements per row
  int u = 0, v = 0;           ///< the pixel
  float scale = 0.f;          ///< 1000 / d(x) in mm: pixel·metre offsets to pixels
  std::uint16_t background_mm = 0;
};

namespace detail {
/// floor, clamped to +-30000, without a libm call (the hot loop of every pixel).
inline int fast_floor(float x) {
  // std::min/max compile to minss/maxss; std::fmin/fmax (NaN-aware) cost twice the whole probe
  x = std::min(std::max(x, -30000.f), 30000.f);
  return int(x + 32768.f) - 32768;
}
}  // namespace detail

/// The depth-comparison feature family.
class DepthFeature {
 public:
  static constexpr std::string_view kName = "hamon.depth_compare.v1";
  struct Options {
    float max_offset_pxm = 150.f;         ///< candidate offsets drawn in [-max, max] pixel·metres
    std::uint16_t background_mm = 10000;  ///< depth of background, missing and outside pixels
    std::uint16_t reserved = 0;           ///< unused; fills what was padding, so model files hold no uninitialised bytes
    float unary_probability = 0.25f;      ///< share of candidates with v = 0 (compare against the pixel itself)
  };
  // Options are written to model files as raw bytes: no padding (and the layout of the files before `reserved`).
  static_assert(sizeof(Options) == 12, "DepthFeature::Options must have no padding");
  struct Params {
    std::int16_t du1 = 0, dv1 = 0, du2 = 0, dv2 = 0;  ///< offsets u and v, pixel·metres
  };
  using Query = DepthPixel;

  DepthFeature() = default;
  explicit DepthFeature(Options o) : opt_(o) {
    if (!(opt_.max_offset_pxm >= 1 && opt_.max_offset_pxm <= 32767)) throw ConfigError("max_offset_pxm", "1..32767 pixel·metres");
    if (opt_.background_mm == 0) throw ConfigError("background_mm", "a positive depth in mm");
    if (!(opt_.unary_probability >= 0 && opt_.unary_probability <= 1)) throw ConfigError("unary_probability", "in [0, 1]");
  }
  [[nodiscard]] Options options() const { return opt_; }

  [[nodiscard]] Params sample(Rng& rng) const {
    auto off = [&] { return std::int16_t(std::lround(rng.uniform(-opt_.max_offset_pxm, opt_.max_offset_pxm))); };
    Params p;
    p.du1 = off();
    p.dv1 = off();
    if (rng.uniform() >= opt_.unary_probability) {
      p.du2 = off();
      p.dv2 = off();
    }
    return p;
  }

  [[nodiscard]] static std::uint16_t probe(const DepthPixel& q, int du, int dv) {
    const int u = q.u + detail::fast_floor(float(du) * q.scale);
    const int v = q.v + detail::fast_floor(float(dv) * q.scale);
    if (unsigned(u) >= unsigned(q.width) || unsigned(v) >= unsigned(q.height)) return q.background_mm;
    return q.depth[std::ptrdiff_t(v) * q.stride + u];
  }
  [[nodiscard]] float response(const Params& p, const DepthPixel& q) const {
    return float(int(probe(q, p.du1, p.dv1)) - int(probe(q, p.du2, p.dv2)));
  }

  /// The query for pixel (u, v) of a prepared depth image.
  [[nodiscard]] DepthPixel query(DepthViewMm prepared, int u, int v) const {
    const std::uint16_t d = prepared(u, v);
    HAMON_ASSERT(d != 0, "depth 0 at (" << u << ',' << v << "): pass a prepared image (prepare_depth)");
    return {prepared.data(), prepared.width(), prepared.height(), prepared.stride(), u, v, 1000.f / float(d), opt_.background_mm};
  }

  /// Replaces missing depth (0), depth beyond `background_mm` and pixels
  /// outside `mask` (when not empty) by `background_mm`.
  [[nodiscard]] DepthImageMm prepare_depth(DepthViewMm depth_mm, MaskView mask = {}) const {
    HAMON_ASSERT(mask.empty() || (mask.width() == depth_mm.width() && mask.height() == depth_mm.height()),
                 "mask " << mask.width() << 'x' << mask.height() << " differs from depth " << depth_mm.width() << 'x' << depth_mm.height());
    DepthImageMm out(depth_mm.width(), depth_mm.height());
    for (int v = 0; v < depth_mm.height(); ++v)
      for (int u = 0; u < depth_mm.width(); ++u) {
        const std::uint16_t d = depth_mm(u, v);
        const bool fg = d != 0 && d < opt_.background_mm && (mask.empty() || mask(u, v));
        out(u, v) = fg ? d : opt_.background_mm;
      }
    return out;
  }
  [[nodiscard]] bool is_foreground(std::uint16_t prepared_mm) const { return prepared_mm < opt_.background_mm; }

 private:
  Options opt_{};
};

/// Training pixels drawn from prepared depth images.
struct DepthPixelSamples {
  struct Pixel {
    std::uint32_t image;
    std::uint16_t u, v;
  };
  DepthFeature feature;
  std::vector<DepthImageMm> images;  ///< prepared (see DepthFeature::prepare_depth)
  std::vector<Pixel> pixels;
  [[nodiscard]] std::size_t size() const { return pixels.size(); }
  [[nodiscard]] DepthPixel query(std::size_t i) const {
    const auto& p = pixels[i];
    return feature.query(images[p.image].view(), p.u, p.v);
  }
};

/// Tree t's leaves at the pixels `fg` (offsets v * width + u) of a prepared
/// depth image: out[i] is fg[i]'s leaf (Forest::leaves_batch, one tree's
/// nodes in cache while every pixel passes).
inline void leaves_at_pixels(const Forest<DepthFeature>& forest, std::size_t t, DepthViewMm prepared,
                             std::span<const std::uint32_t> fg, const float** out) {
  const auto& f = forest.feature();
  const auto w = std::uint32_t(prepared.width());
  forest.leaves_batch(t, fg.size(), [&](std::size_t i) { return f.query(prepared, int(fg[i] % w), int(fg[i] / w)); }, out);
}

/// Per-pixel labels of a prepared depth image by a classification forest:
/// argmax of the trees' averaged leaf distributions on foreground pixels,
/// `background_label` elsewhere. `probabilities`, when given, receives
/// leaf_dim floats per pixel (row-major, zero on background).
inline LabelImage label_depth_image(const Forest<DepthFeature>& forest, DepthViewMm prepared, std::uint8_t background_label,
                                    std::vector<float>* probabilities = nullptr) {
  const int ld = forest.leaf_dim();
  HAMON_ASSERT(ld <= 256, "label_depth_image needs at most 256 classes, the forest has " << ld);
  HAMON_ASSERT(forest.num_trees() > 0, "empty forest");
  LabelImage out(prepared.width(), prepared.height(), background_label);
  if (probabilities) probabilities->assign(prepared.size() * std::size_t(ld), 0.f);
  const auto& f = forest.feature();
  std::vector<std::uint32_t> fg;  // foreground pixel offsets (v * width + u)
  for (int v = 0; v < prepared.height(); ++v)
    for (int u = 0; u < prepared.width(); ++u)
      if (f.is_foreground(prepared(u, v))) fg.push_back(std::uint32_t(v * prepared.width() + u));
  // Tree by tree, so that one tree's nodes stay in cache while all pixels pass.
  const std::size_t nt = forest.num_trees();
  std::vector<const float*> leaves(fg.size() * nt);
  std::vector<const float*> tree_leaves(fg.size());
  for (std::size_t t = 0; t < nt; ++t) {
    leaves_at_pixels(forest, t, prepared, fg, tree_leaves.data());
    for (std::size_t i = 0; i < fg.size(); ++i) leaves[i * nt + t] = tree_leaves[i];
  }
  std::vector<float> acc(static_cast<std::size_t>(ld));
  const float inv = 1.f / float(nt);
  for (std::size_t i = 0; i < fg.size(); ++i) {
    std::fill(acc.begin(), acc.end(), 0.f);
    for (std::size_t t = 0; t < nt; ++t) {
      const float* l = leaves[i * nt + t];
      for (int k = 0; k < ld; ++k) acc[k] += l[k];
    }
    out.pixels()[fg[i]] = std::uint8_t(std::max_element(acc.begin(), acc.end()) - acc.begin());
    if (probabilities)
      for (int k = 0; k < ld; ++k) (*probabilities)[std::size_t(fg[i]) * ld + k] = acc[k] * inv;
  }
  return out;
}

}  // namespace hamon::forest
