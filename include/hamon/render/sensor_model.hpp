#pragma once
/// \file
/// A structured-light depth sensor model (Kinect v1 / Asus Xtion, the
/// seed's sensors, sections 3 and 5) applied to rendered depth:
///   - depth from disparity: d = f b / z at the sensor's native focal length,
///     Gaussian disparity noise, quantised to 1/8 pixel as the Kinect v1 does,
///     so the depth step and the noise grow with z^2 (about 3 mm at 1 m and
///     2.6 cm at 3 m for f = 580 px, b = 7.5 cm);
///   - the projector shadow: points the IR projector (baseline b to the
///     side) cannot see read 0, a band beside every foreground edge;
///   - no reading at grazing incidence (ramped), a random loss at depth
///     edges, a small random loss everywhere, and nothing outside the range.
/// Every random draw comes from an explicit seed: the same seed gives the
/// same image. The model follows Khoshelham & Oude Elberink (2012) for the
/// disparity noise and resolution, and the usual projector-shadow geometry.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/core/random.hpp"

namespace hamon::render {

namespace detail {

/// A small fast generator (SplitMix64) for per-pixel draws, seeded from a
/// hamon::Rng so that results depend only on the caller's seed.
class FastRandom {
 public:
  explicit FastRandom(std::uint64_t seed) : state_(seed) {}
  std::uint64_t bits64() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::uint32_t bits32() { return std::uint32_t(bits64() >> 32); }
  float uniform() { return float(bits64() >> 40) * (1.0f / 16777216.0f); }
  /// 32-bit threshold for an event of probability p (0 disables).
  static std::uint32_t threshold(double p) { return p <= 0 ? 0u : p >= 1 ? 0xFFFFFFFFu : std::uint32_t(p * 4294967296.0); }

 private:
  std::uint64_t state_;
};

/// Standard normal draws by table inversion of the CDF (4096 quantiles,
/// linear interpolation): no log or trig per draw; tails beyond 3.5 sigma
/// are clipped, which is irrelevant for sensor noise.
class NormalTable {
 public:
  NormalTable() {
    for (int i = 0; i <= kN; ++i) {
      const double p = std::clamp(double(i) / kN, 0.5 / kN, 1.0 - 0.5 / kN);
      // Bisection on the CDF 0.5 erfc(-x / sqrt 2).
      double lo = -8, hi = 8;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      q_[std::size_t(i)] = float(0.5 * (lo + hi));
    }
  }
  float draw(FastRandom& r) const {
    const std::uint32_t b = r.bits32();
    const std::uint32_t i = b >> 20;                          // 12 bits: quantile cell
    const float f = float(b & 0xFFFFF) * (1.0f / 1048576.0f);  // 20 bits: position in the cell
    return q_[i] + f * (q_[i + 1] - q_[i]);
  }

 private:
  static constexpr int kN = 4096;
  std::array<float, kN + 1> q_{};
};

inline const NormalTable& normal_table() {
  static const NormalTable t;
  return t;
}

}  // namespace detail

/// Options of the sensor model (metres, pixels at the native resolution, degrees).
struct SensorOptions {
  double native_focal_px = 580.0;    ///< IR camera focal length where disparity is measured (640x480)
  double baseline_m = 0.075;         ///< projector to IR camera
  int subpixel_steps = 8;            ///< disparity quantisation: 1/8 pixel (Kinect v1)
  double disparity_noise_px = 0.07;  ///< Gaussian sigma of disparity, fronto-parallel (gives ~1.5 mm at 1 m)
  double min_range_m = 0.5;          ///< nearer: no reading
  double max_range_m = 5.0;          ///< farther: no reading
  double grazing_start_deg = 70.0;   ///< incidence angle where readings start to drop out
  double grazing_stop_deg = 82.0;    ///< beyond: no reading
  bool projector_shadow = true;      ///< simulate the band the projector cannot see
  bool projector_right = true;       ///< projector at +x of the IR camera: shadows fall left of objects
  double edge_jump_fraction = 0.04;  ///< a jump to a 4-neighbour above this fraction of z is a depth edge
  double edge_dropout = 0.5;         ///< probability of losing an edge pixel
  double random_dropout = 0.002;     ///< probability of losing any pixel
  double color_noise = 2.0;          ///< sigma of colour noise, 8-bit levels (apply_color)

  void validate() const {
    auto pos = [](double v, const char* f) {
      if (!(v > 0) || !std::isfinite(v)) throw ConfigError(f, "a positive finite value");
    };
    pos(native_focal_px, "SensorOptions::native_focal_px");
    pos(baseline_m, "SensorOptions::baseline_m");
    if (subpixel_steps < 1 || subpixel_steps > 1024) throw ConfigError("SensorOptions::subpixel_steps", "an integer in [1, 1024]");
    if (!(disparity_noise_px >= 0)) throw ConfigError("SensorOptions::disparity_noise_px", "a sigma >= 0 pixels");
    if (!(min_range_m >= 0) || !(max_range_m > min_range_m)) throw ConfigError("SensorOptions::min_range_m/max_range_m", "0 <= min < max metres");
    if (!(grazing_start_deg >= 0 && grazing_start_deg <= grazing_stop_deg && grazing_stop_deg <= 90))
      throw ConfigError("SensorOptions::grazing_start_deg/grazing_stop_deg", "0 <= start <= stop <= 90 degrees");
    if (!(edge_jump_fraction > 0)) throw ConfigError("SensorOptions::edge_jump_fraction", "a positive fraction");
    for (double p : {edge_dropout, random_dropout})
      if (!(p >= 0 && p <= 1)) throw ConfigError("SensorOptions::edge_dropout/random_dropout", "a probability in [0, 1]");
    if (!(color_noise >= 0)) throw ConfigError("SensorOptions::color_noise", "a sigma >= 0 levels");
  }
};

/// The sensor model (validated options; `apply` is const).
class SensorModel {
 public:
  explicit SensorModel(SensorOptions opt = {}) : opt_(opt) { opt_.validate(); }
  [[nodiscard]] const SensorOptions& options() const noexcept { return opt_; }

  /// Depth step (metres) of the quantised disparity at depth z.
  [[nodiscard]] double depth_resolution_m(double z) const {
    return z * z / (opt_.native_focal_px * opt_.baseline_m * opt_.subpixel_steps);
  }

  /// Turns ideal depth `depth_m` (metres, 0 = none) with camera-frame unit
  /// normals (may be empty: then grazing is not simulated) seen through `K`
  /// into what the sensor reports (millimetres, 0 = no reading).
  [[nodiscard]] DepthImageMm apply(DepthViewM depth_m, ImageView<const Eigen::Vector3f> normals, const Intrinsics& K,
                                   std::uint64_t seed) const {
    const int W = depth_m.width(), H = depth_m.height();
    HAMON_ASSERT(K.width == W && K.height == H, "intrinsics " << K.width << 'x' << K.height << " differ from depth " << W << 'x' << H);
    HAMON_ASSERT(normals.empty() || (normals.width() == W && normals.height() == H), "normals differ in size from depth");
    DepthImageMm out(W, H);
    Image<std::uint8_t> lost(W, H, 0);
    if (opt_.projector_shadow) shadow(depth_m, K, lost);
    detail::FastRandom rng{Rng(seed)()};
    const double fb_native = opt_.native_focal_px * opt_.baseline_m;
    const double steps = opt_.subpixel_steps;
    const float cos_start = float(std::cos(opt_.grazing_start_deg * M_PI / 180.0));
    const float cos_stop = float(std::cos(opt_.grazing_stop_deg * M_PI / 180.0));
    const float ramp = cos_start > cos_stop ? 1.0f / (cos_start - cos_stop) : 0.0f;
    const std::uint32_t edge_thr = detail::FastRandom::threshold(opt_.edge_dropout);
    const std::uint32_t drop_thr = detail::FastRandom::threshold(opt_.random_dropout);
    // Unit view rays factor into per-column and per-row terms.
    std::vector<float> rx(static_cast<std::size_t>(W)), ry(static_cast<std::size_t>(H));
    for (int u = 0; u < W; ++u) rx[std::size_t(u)] = float((u - K.cx) / K.fx);
    for (int v = 0; v < H; ++v) ry[std::size_t(v)] = float((v - K.cy) / K.fy);
    const auto& gauss = detail::normal_table();
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const float z = depth_m(u, v);
        if (!(z > 0) || lost(u, v)) continue;
        if (z < opt_.min_range_m || z > opt_.max_range_m) continue;
        float cos_inc = 1.0f;
        if (!normals.empty()) {
          const Eigen::Vector3f ray(rx[std::size_t(u)], ry[std::size_t(v)], 1.0f);
          cos_inc = std::abs(normals(u, v).dot(ray)) / ray.norm();
          if (cos_inc <= cos_stop) continue;
          if (cos_inc < cos_start && rng.uniform() < (cos_start - cos_inc) * ramp) continue;
        }
        if (edge_thr && is_edge(depth_m, u, v, z) && rng.bits32() < edge_thr) continue;
        if (drop_thr && rng.bits32() < drop_thr) continue;
        // The spot stretches at oblique incidence: disparity noise grows as 1 / cos.
        const double sigma = opt_.disparity_noise_px / std::max(cos_inc, 0.3f);
        const double d = fb_native / z + sigma * gauss.draw(rng);
        const double dq = double(std::int64_t(d * steps + 0.5)) / steps;  // d > 0: truncation rounds
        if (!(dq > 0)) continue;
        const double mm = 1000.0 * fb_native / dq + 0.5;
        if (mm >= 1.0 && mm <= 65535.0) out(u, v) = std::uint16_t(mm);
      }
    return out;
  }

  /// Adds Gaussian noise (SensorOptions::color_noise levels) to a colour image in place.
  void apply_color(ImageView<Rgb8> color, std::uint64_t seed) const {
    if (opt_.color_noise <= 0) return;
    detail::FastRandom rng{Rng(seed)()};
    const float s = float(opt_.color_noise);
    auto add = [](std::uint8_t c, float n) { return std::uint8_t(std::clamp(float(c) + n + 0.5f, 0.0f, 255.0f)); };
    for (int v = 0; v < color.height(); ++v)
      for (int u = 0; u < color.width(); ++u) {
        // Four approximately normal values (sums of four uniform 16-bit draws,
        // variance 4/12 scaled to 1) from one 64-bit draw: fast and deterministic.
        const std::uint64_t r = rng.bits64();
        float n[3];
        for (int k = 0; k < 3; ++k) {
          const std::uint64_t x = r >> (16 * k);
          const float sum = float((x & 0xF) + ((x >> 4) & 0xF) + ((x >> 8) & 0xF) + ((x >> 12) & 0xF));
          n[k] = (sum - 30.0f) / 9.2195f * s;  // 4 uniform(0..15): mean 30, sd sqrt(4 * 255 / 12)
        }
        Rgb8& p = color(u, v);
        p = {add(p.r, n[0]), add(p.g, n[1]), add(p.b, n[2])};
      }
  }

 private:
  bool is_edge(DepthViewM d, int u, int v, float z) const {
    const float jump = float(opt_.edge_jump_fraction) * z;
    auto far_from = [&](int x, int y) {
      if (!d.contains(x, y)) return false;
      const float w = d(x, y);
      return !(w > 0) || std::abs(w - z) > jump;
    };
    return far_from(u - 1, v) || far_from(u + 1, v) || far_from(u, v - 1) || far_from(u, v + 1);
  }

  // Marks pixels the projector cannot see. In rectified geometry the
  // projector sees a point of row v at column u_p = u -/+ f b / z; scanning
  // the row away from the projector side, a point whose u_p lies beyond the
  // extreme u_p seen so far is hidden behind a nearer surface.
  void shadow(DepthViewM d, const Intrinsics& K, Image<std::uint8_t>& lost) const {
    const double fb = K.fx * opt_.baseline_m;
    const int W = d.width();
    for (int v = 0; v < d.height(); ++v) {
      if (opt_.projector_right) {
        double m = std::numeric_limits<double>::infinity();
        for (int u = W - 1; u >= 0; --u) {
          const float z = d(u, v);
          if (!(z > 0)) continue;
          const double up = u - fb / z;
          if (up > m + 0.5) lost(u, v) = 1;  // half a pixel of tolerance for sampling
          else m = std::min(m, up);
        }
      } else {
        double m = -std::numeric_limits<double>::infinity();
        for (int u = 0; u < W; ++u) {
          const float z = d(u, v);
          if (!(z > 0)) continue;
          const double up = u + fb / z;
          if (up < m - 0.5) lost(u, v) = 1;
          else m = std::max(m, up);
        }
      }
    }
  }

  SensorOptions opt_;
};

}  // namespace hamon::render
