#pragma once
/// \file
/// Hue-saturation histograms of seed 4.3 (colour features of the clothes).
/// The conversion is OpenCV's 8-bit RGB->HSV arithmetic (fixed-point, hue
/// in units of 2 degrees), so a histogram equals `cv::cvtColor` +
/// `cv::calcHist` on the same pixels bin for bin, but hue and saturation
/// are computed in one pass over the masked pixels only, without an HSV
/// image. Value (brightness) is left out, as the seed does, because it
/// follows the lighting.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"

namespace hamon::identify {

/// Bins and ranges of a hue-saturation histogram.
struct HsvHistogramSpec {
  int hue_bins = 30;           ///< bins over [hue_lo_deg, hue_hi_deg)
  int sat_bins = 32;           ///< bins over [sat_lo, sat_hi)
  float hue_lo_deg = 0.0f;     ///< degrees, >= 0
  float hue_hi_deg = 360.0f;   ///< degrees, <= 360
  float sat_lo = 0.0f;         ///< saturation in 8-bit units [0, 256)
  float sat_hi = 256.0f;
  void validate() const {
    if (hue_bins < 1 || hue_bins > 360) throw ConfigError("hue_bins", "a bin count in [1, 360]");
    if (sat_bins < 1 || sat_bins > 256) throw ConfigError("sat_bins", "a bin count in [1, 256]");
    if (!(hue_lo_deg >= 0 && hue_hi_deg <= 360 && hue_lo_deg < hue_hi_deg))
      throw ConfigError("hue_lo_deg/hue_hi_deg", "0 <= lo < hi <= 360 degrees");
    if (!(sat_lo >= 0 && sat_hi <= 256 && sat_lo < sat_hi)) throw ConfigError("sat_lo/sat_hi", "0 <= lo < hi <= 256");
  }
};

/// One pixel's hue (OpenCV units: 0..179, i.e. degrees / 2) and saturation (0..255).
struct HueSat {
  std::uint8_t hue_half_deg = 0, sat = 0;
};

namespace detail {
// OpenCV's fixed-point division tables (hsv_shift = 12).
struct HsvTables {
  std::array<int, 256> sdiv{}, hdiv{};
  HsvTables() {
    for (int i = 1; i < 256; ++i) {
      sdiv[std::size_t(i)] = int(std::lround((255 << 12) / double(i)));
      hdiv[std::size_t(i)] = int(std::lround((180 << 12) / (6.0 * i)));
    }
  }
};
inline const HsvTables& hsv_tables() {
  static const HsvTables t;
  return t;
}
}  // namespace detail

/// OpenCV-exact 8-bit RGB -> (hue, saturation).
[[nodiscard]] inline HueSat rgb_to_hue_sat(Rgb8 p) noexcept {
  const auto& t = detail::hsv_tables();
  const int r = p.r, g = p.g, b = p.b;
  const int v = std::max(r, std::max(g, b)), vmin = std::min(r, std::min(g, b));
  const int diff = v - vmin;
  const int s = (diff * t.sdiv[std::size_t(v)] + (1 << 11)) >> 12;
  int h;
  if (v == r) h = g - b;
  else if (v == g) h = b - r + 2 * diff;
  else h = r - g + 4 * diff;
  h = (h * t.hdiv[std::size_t(diff)] + (1 << 11)) >> 12;
  if (h < 0) h += 180;
  return {std::uint8_t(h), std::uint8_t(s)};
}

/// A hue-saturation histogram: counts[hue_bin * sat_bins + sat_bin].
class HsvHistogram {
 public:
  HsvHistogram() = default;
  explicit HsvHistogram(const HsvHistogramSpec& spec) : spec_(spec) {
    spec_.validate();
    counts_.assign(std::size_t(spec_.hue_bins) * std::size_t(spec_.sat_bins), 0.0f);
  }
  [[nodiscard]] const HsvHistogramSpec& spec() const noexcept { return spec_; }
  [[nodiscard]] float operator()(int hue_bin, int sat_bin) const {
    return counts_[std::size_t(hue_bin) * std::size_t(spec_.sat_bins) + std::size_t(sat_bin)];
  }
  [[nodiscard]] const std::vector<float>& counts() const noexcept { return counts_; }
  [[nodiscard]] std::vector<float>& counts() noexcept { return counts_; }
  [[nodiscard]] float total() const noexcept {
    float s = 0;
    for (float c : counts_) s += c;
    return s;
  }
  /// Centre of a hue bin, degrees.
  [[nodiscard]] float hue_deg(float hue_bin) const noexcept {
    return spec_.hue_lo_deg + (hue_bin + 0.5f) * (spec_.hue_hi_deg - spec_.hue_lo_deg) / float(spec_.hue_bins);
  }
  /// Centre of a saturation bin, as a fraction in [0, 1].
  [[nodiscard]] float saturation(float sat_bin) const noexcept {
    return (spec_.sat_lo + (sat_bin + 0.5f) * (spec_.sat_hi - spec_.sat_lo) / float(spec_.sat_bins)) / 255.0f;
  }

 private:
  HsvHistogramSpec spec_;
  std::vector<float> counts_;
};

/// A pixel rectangle (clipped to the image by the histogram function).
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
};

/// Builds bin lookup tables exactly as cv::calcHist does for uniform 8-bit
/// histograms (floor(v * a + b) with a = bins / (hi - lo), b = -lo * a, in
/// double; values outside [lo, hi) are skipped).
namespace detail {
inline std::array<int, 256> bin_lut(double lo, double hi, int bins) {
  std::array<int, 256> lut{};
  const double a = bins / (hi - lo), b = -a * lo;
  for (int j = 0; j < 256; ++j) {
    if (j >= lo && j < hi)
      lut[std::size_t(j)] = std::clamp(int(std::floor(j * a + b)), 0, bins - 1);
    else
      lut[std::size_t(j)] = -1;
  }
  return lut;
}
}  // namespace detail

/// The H-S histogram of the pixels of `rgb` inside `roi` (whole image if
/// empty) where `mask` is non-zero (all pixels if `mask` is empty). Hue
/// ranges in degrees map to OpenCV's [deg/2] units; the result equals
/// cv::calcHist over cv::cvtColor(..., COLOR_RGB2HSV) with channels {0, 1},
/// ranges {hue_lo_deg/2, hue_hi_deg/2} and {sat_lo, sat_hi}.
[[nodiscard]] inline HsvHistogram hsv_histogram(ImageView<const Rgb8> rgb, MaskView mask, const HsvHistogramSpec& spec,
                                                PixelRect roi = {}) {
  HsvHistogram hist(spec);
  if (!mask.empty() && (mask.width() != rgb.width() || mask.height() != rgb.height()))
    throw InputError("hsv_histogram: mask of " + std::to_string(mask.width()) + "x" + std::to_string(mask.height()) +
                     " for an image of " + std::to_string(rgb.width()) + "x" + std::to_string(rgb.height()));
  if (roi.width <= 0 || roi.height <= 0) roi = {0, 0, rgb.width(), rgb.height()};
  const int x0 = std::max(0, roi.x), y0 = std::max(0, roi.y);
  const int x1 = std::min(rgb.width(), roi.x + roi.width), y1 = std::min(rgb.height(), roi.y + roi.height);
  const auto hl = detail::bin_lut(double(spec.hue_lo_deg * 0.5f), double(spec.hue_hi_deg * 0.5f), spec.hue_bins);
  const auto sl = detail::bin_lut(double(spec.sat_lo), double(spec.sat_hi), spec.sat_bins);
  // Bin index = hrow[h] + scol[s]; an out-of-range value maps to the
  // trash slot nb (both tables hold nb there, and the sum is clamped), so
  // the loop has no data-dependent branch.
  const int nb = spec.hue_bins * spec.sat_bins;
  std::array<int, 256> hrow{}, scol{};
  for (int j = 0; j < 256; ++j) {
    hrow[std::size_t(j)] = hl[std::size_t(j)] < 0 ? nb : hl[std::size_t(j)] * spec.sat_bins;
    scol[std::size_t(j)] = sl[std::size_t(j)] < 0 ? nb : sl[std::size_t(j)];
  }
  // Four interleaved sub-histograms: runs of one colour (a plain shirt)
  // would otherwise serialise on one counter's store-to-load latency.
  const std::size_t stride = std::size_t(nb) + 1;
  // Counters are 64-bit and the tables local copies, so that the compiler
  // knows a counter store cannot change a table (int and uint32 may alias).
  std::vector<std::uint64_t> sub(4 * stride, 0);
  const std::array<int, 256> sdiv = detail::hsv_tables().sdiv, hdiv = detail::hsv_tables().hdiv;
  auto bin_of = [&](Rgb8 p) {
    const int r = p.r, g = p.g, b = p.b;
    const int mx = std::max(r, std::max(g, b)), mn = std::min(r, std::min(g, b));
    const int diff = mx - mn;
    const int s = (diff * sdiv[std::size_t(mx)] + (1 << 11)) >> 12;
    int h = mx == r ? g - b : (mx == g ? b - r + 2 * diff : r - g + 4 * diff);
    h = (h * hdiv[std::size_t(diff)] + (1 << 11)) >> 12;
    h += h < 0 ? 180 : 0;
    return std::min(hrow[std::size_t(h)] + scol[std::size_t(s)], nb);
  };
  for (int v = y0; v < y1; ++v) {
    const Rgb8* row = rgb.row(v);
    if (mask.empty()) {
      int u = x0;
      for (; u + 4 <= x1; u += 4) {
        ++sub[std::size_t(bin_of(row[u]))];
        ++sub[stride + std::size_t(bin_of(row[u + 1]))];
        ++sub[2 * stride + std::size_t(bin_of(row[u + 2]))];
        ++sub[3 * stride + std::size_t(bin_of(row[u + 3]))];
      }
      for (; u < x1; ++u) ++sub[std::size_t(bin_of(row[u]))];
    } else {
      const std::uint8_t* m = mask.row(v);
      for (int u = x0; u < x1; ++u)
        if (m[u]) ++sub[std::size_t(u & 3) * stride + std::size_t(bin_of(row[u]))];
    }
  }
  std::vector<std::uint64_t> counts(std::size_t(nb), 0);
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < nb; ++i) counts[std::size_t(i)] += sub[std::size_t(k) * stride + std::size_t(i)];
  for (std::size_t i = 0; i < counts.size(); ++i) hist.counts()[i] = float(counts[i]);
  return hist;
}

/// A dominant colour: hue (degrees), saturation (fraction) and the share of
/// the histogram's pixels in its neighbourhood.
struct HueSatMode {
  float hue_deg = 0, saturation = 0, weight = 0;
};

/// The `k` strongest modes of `hist`: each is the highest remaining bin,
/// refined to the weighted mean of its 3x3 neighbourhood (hue circular
/// when the range spans 360 degrees); bins within `suppress_hue_bins` /
/// `suppress_sat_bins` of a chosen mode are then suppressed so that the
/// next mode is a different colour (a two-coloured shirt). Fewer than `k`
/// are returned when the histogram runs out of pixels.
[[nodiscard]] inline std::vector<HueSatMode> dominant_modes(const HsvHistogram& hist, int k, int suppress_hue_bins = 2,
                                                            int suppress_sat_bins = 3) {
  const auto& sp = hist.spec();
  const int H = sp.hue_bins, S = sp.sat_bins;
  const bool circular = sp.hue_lo_deg == 0.0f && sp.hue_hi_deg == 360.0f;
  std::vector<float> c = hist.counts();
  const float total = hist.total();
  std::vector<HueSatMode> out;
  if (!(total > 0)) return out;
  for (int m = 0; m < k; ++m) {
    const auto it = std::max_element(c.begin(), c.end());
    if (*it <= 0) break;
    const int i = int(it - c.begin()), hb = i / S, sb = i % S;
    double w = 0, sx = 0, sy = 0, ss = 0;
    for (int dh = -1; dh <= 1; ++dh)
      for (int ds = -1; ds <= 1; ++ds) {
        int h = hb + dh;
        const int s = sb + ds;
        if (s < 0 || s >= S) continue;
        if (circular) h = (h + H) % H;
        else if (h < 0 || h >= H) continue;
        const float v = c[std::size_t(h * S + s)];
        const double ang = hist.hue_deg(float(h)) * M_PI / 180.0;
        w += v;
        sx += v * std::cos(ang);
        sy += v * std::sin(ang);
        ss += v * hist.saturation(float(s));
      }
    HueSatMode mode;
    double hue = std::atan2(sy, sx) * 180.0 / M_PI;
    if (hue < 0) hue += 360.0;
    mode.hue_deg = float(hue);
    mode.saturation = float(ss / w);
    mode.weight = float(w / total);
    out.push_back(mode);
    for (int dh = -suppress_hue_bins; dh <= suppress_hue_bins; ++dh)
      for (int ds = -suppress_sat_bins; ds <= suppress_sat_bins; ++ds) {
        int h = hb + dh;
        const int s = sb + ds;
        if (s < 0 || s >= S) continue;
        if (circular) h = ((h % H) + H) % H;
        else if (h < 0 || h >= H) continue;
        c[std::size_t(h * S + s)] = 0;
      }
  }
  return out;
}

}  // namespace hamon::identify
