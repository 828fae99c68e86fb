#pragma once
/// \file
/// The single-image human detector of seed 3.4, first stage: points between
/// the floor and the highest human height accumulate on a 5 cm top-down
/// occupancy grid, low-occupancy cells (flat surfaces) go, a Gaussian filter
/// and connected components keep human-sized clusters, non-maximum
/// suppression picks peaks, and the highest point near each peak is a head
/// candidate. The second stage (verification) and the third (segmentation)
/// are in head_verifier.hpp and graph_segmentation.hpp.
#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/detect/components.hpp"
#include "hamon/detect/ground_plane.hpp"

namespace hamon::detect {

struct HeadDetectorOptions {
  float cell_m = 0.05f;            ///< occupancy grid cell (the seed's 5 cm)
  float min_height_m = 0.15f;      ///< points lower than this are floor
  float max_height_m = 2.2f;       ///< points higher than this are ceiling / not human
  float grid_range_m = 8.0f;       ///< grid covers this far from the camera
  float min_occupancy_m2 = 0.010f; ///< a cell needs this much surface (m^2); flat table tops have far less
  float gaussian_sigma_cells = 1.0f;
  float min_cluster_m2 = 0.03f, max_cluster_m2 = 1.5f;  ///< top-down area of a person (arms out, sitting)
  float max_cluster_extent_m = 2.5f; ///< longer clusters are walls or furniture rows (a person beside a cupboard stays below)
  float min_head_height_m = 1.0f;  ///< a head lower than this is not a standing or sitting person (chair backs are ~0.9 m)
  float nms_radius_m = 0.35f;      ///< occupancy peaks closer than this are one person
  float head_radius_m = 0.15f;     ///< the head is the highest point this near a peak
  float top_peak_radius_m = 0.10f; ///< a cell higher than all cells this near is a peak too
  int stride = 1;                  ///< pixel stride (2 at VGA gives QVGA cost)

  void validate() const {
    if (!(cell_m > 0)) throw ConfigError("HeadDetectorOptions::cell_m", "> 0");
    if (!(max_height_m > min_height_m)) throw ConfigError("HeadDetectorOptions::max_height_m", "> min_height_m");
    if (!(grid_range_m > 0)) throw ConfigError("HeadDetectorOptions::grid_range_m", "> 0");
    if (stride < 1) throw ConfigError("HeadDetectorOptions::stride", ">= 1");
    if (!(nms_radius_m > 0)) throw ConfigError("HeadDetectorOptions::nms_radius_m", "> 0");
    if (!(head_radius_m > 0)) throw ConfigError("HeadDetectorOptions::head_radius_m", "> 0");
  }
};

/// A head candidate: the highest point of a human-sized occupancy cluster.
struct HeadCandidate {
  Eigen::Vector3f head_camera = Eigen::Vector3f::Zero();  ///< camera frame, metres
  Eigen::Vector3f head_ground = Eigen::Vector3f::Zero();  ///< ground frame, metres (z = height)
  int u = 0, v = 0;            ///< pixel of the head point
  float occupancy = 0;         ///< filtered peak occupancy (m^2)
  float cluster_area_m2 = 0;   ///< top-down area of its cluster
};

/// The occupancy grid, kept for pictures and tests.
struct OccupancyGrid {
  int nx = 0, ny = 0;
  float cell_m = 0.05f, x0 = 0, y0 = 0;  ///< ground-frame position of cell (0, 0)'s corner
  Image<float> occupancy;                ///< raw, m^2 of surface per cell
  Image<float> filtered;                 ///< after thresholding and the Gaussian
};

struct HeadDetection {
  std::vector<HeadCandidate> candidates;  ///< highest occupancy first
  OccupancyGrid grid;
};

/// Stage one of 3.4. Weights: each point adds the area its pixel covers at its
/// depth (z^2 / (fx fy)); the seed weights by distance so that far objects are
/// not under-counted, and the footprint is the exact form of that weighting.
class HeadDetector {
 public:
  explicit HeadDetector(HeadDetectorOptions opt = {}) : opt_(opt) { opt_.validate(); }
  [[nodiscard]] const HeadDetectorOptions& options() const noexcept { return opt_; }

  [[nodiscard]] HeadDetection operator()(DepthViewMm depth_mm, const Intrinsics& K, const GroundPlane& ground,
                                         MaskView ignore = {}) const {
    HAMON_ASSERT(K.width == depth_mm.width() && K.height == depth_mm.height(), "intrinsics differ from the image size");
    const Transformf g_T_c = ground.ground_T_camera();
    const Eigen::Matrix3f R = g_T_c.rotation.toRotationMatrix();
    HeadDetection out;
    auto& G = out.grid;
    G.cell_m = opt_.cell_m;
    G.nx = int(std::ceil(opt_.grid_range_m / opt_.cell_m));        // forward (ground x >= 0)
    G.ny = int(std::ceil(2 * opt_.grid_range_m / opt_.cell_m));    // sideways
    G.x0 = 0;
    G.y0 = -opt_.grid_range_m;
    G.occupancy = Image<float>(G.nx, G.ny, 0.0f);
    // The highest point of each cell and its pixel.
    Image<float> top(G.nx, G.ny, -1.0f);
    Image<std::int32_t> top_pixel(G.nx, G.ny, -1);
    const float area_scale = float(opt_.stride * opt_.stride) / float(K.fx * K.fy);
    for (int v = 0; v < depth_mm.height(); v += opt_.stride)
      for (int u = 0; u < depth_mm.width(); u += opt_.stride) {
        const std::uint16_t d = depth_mm(u, v);
        if (!d || (!ignore.empty() && ignore(u, v))) continue;
        const float z = 0.001f * d;
        const Eigen::Vector3f pc = K.back_project<float>(float(u), float(v), z);
        const Eigen::Vector3f pg = R * pc + g_T_c.translation;
        if (pg.z() < opt_.min_height_m || pg.z() > opt_.max_height_m) continue;
        const int cx = int(std::floor((pg.x() - G.x0) / G.cell_m)), cy = int(std::floor((pg.y() - G.y0) / G.cell_m));
        if (cx < 0 || cy < 0 || cx >= G.nx || cy >= G.ny) continue;
        G.occupancy(cx, cy) += z * z * area_scale;
        if (pg.z() > top(cx, cy)) {
          top(cx, cy) = pg.z();
          top_pixel(cx, cy) = v * depth_mm.width() + u;
        }
      }
    // Threshold, then separable Gaussian.
    Image<float> thr(G.nx, G.ny, 0.0f);
    for (std::size_t i = 0; i < thr.size(); ++i)
      thr.pixels()[i] = G.occupancy.pixels()[i] >= opt_.min_occupancy_m2 ? G.occupancy.pixels()[i] : 0.0f;
    G.filtered = gaussian(thr, opt_.gaussian_sigma_cells);
    const float cell_area = G.cell_m * G.cell_m;
    const float keep = 0.25f * opt_.min_occupancy_m2;
    auto comps = label_components(
        G.nx, G.ny, [&](int x, int y) { return G.filtered(x, y) > keep; }, [](int, int, int, int) { return true; });
    const int r = std::max(1, int(std::lround(opt_.nms_radius_m / G.cell_m)));
    for (const auto& c : comps.list) {
      const float area = float(c.area) * cell_area;
      if (area < opt_.min_cluster_m2 || area > opt_.max_cluster_m2) continue;
      const float extent = G.cell_m * float(std::max(c.u_max - c.u_min, c.v_max - c.v_min) + 1);
      if (extent > opt_.max_cluster_extent_m) continue;
      // Peaks: local maxima of the filtered occupancy (the seed's non-maximum
      // suppression) and local maxima of the top height, which find a person
      // whose occupancy peak is swamped by a taller object beside them.
      const int rh = std::max(1, int(std::lround(opt_.head_radius_m / G.cell_m)));
      const int rt = std::max(1, int(std::lround(opt_.top_peak_radius_m / G.cell_m)));
      for (int y = c.v_min; y <= c.v_max; ++y)
        for (int x = c.u_min; x <= c.u_max; ++x) {
          if (comps.labels(x, y) != c.label) continue;
          const bool occ_peak = is_local_max(G.filtered, comps.labels, c.label, x, y, r);
          const bool top_peak = top(x, y) >= opt_.min_head_height_m && is_local_max(top, comps.labels, c.label, x, y, rt);
          if (!occ_peak && !top_peak) continue;
          // A height peak is its own head; an occupancy peak's head is the
          // highest point near it.
          float best = top_peak ? top(x, y) : -1.0f;
          int best_pix = top_peak ? top_pixel(x, y) : -1;
          for (int dy = -rh; dy <= rh && !top_peak; ++dy)
            for (int dx = -rh; dx <= rh; ++dx) {
              const int xx = x + dx, yy = y + dy;
              if (xx < 0 || yy < 0 || xx >= G.nx || yy >= G.ny || comps.labels(xx, yy) != c.label) continue;
              if (top(xx, yy) > best) {
                best = top(xx, yy);
                best_pix = top_pixel(xx, yy);
              }
            }
          // A "head" at the height cut-off is the cut top of something taller.
          if (best_pix < 0 || best < opt_.min_head_height_m || best > opt_.max_height_m - 0.05f) continue;
          HeadCandidate hc;
          hc.u = best_pix % depth_mm.width();
          hc.v = best_pix / depth_mm.width();
          hc.head_camera = K.back_project<float>(float(hc.u), float(hc.v), 0.001f * depth_mm(hc.u, hc.v));
          hc.head_ground = R * hc.head_camera + g_T_c.translation;
          hc.occupancy = G.filtered(x, y);
          hc.cluster_area_m2 = area;
          out.candidates.push_back(hc);
        }
    }
    // One candidate per head point (two peaks may share their highest point).
    std::sort(out.candidates.begin(), out.candidates.end(),
              [](const auto& a, const auto& b) { return a.occupancy > b.occupancy; });
    std::vector<HeadCandidate> unique;
    for (const auto& c : out.candidates) {
      bool dup = false;
      for (const auto& u : unique) dup |= (u.head_ground - c.head_ground).norm() < opt_.head_radius_m;
      if (!dup) unique.push_back(c);
    }
    out.candidates = std::move(unique);
    return out;
  }

 private:
  // Is (x, y) the maximum of `val` within radius r among cells of component
  // `label`? Ties go to the lower index so that a plateau gives one peak.
  static bool is_local_max(const Image<float>& val, const Image<std::int32_t>& labels, std::int32_t label, int x, int y,
                           int r) {
    const float v0 = val(x, y);
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        if (dx * dx + dy * dy > r * r || (dx == 0 && dy == 0)) continue;
        const int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= val.width() || yy >= val.height() || labels(xx, yy) != label) continue;
        const float o = val(xx, yy);
        if (o > v0 || (o == v0 && (yy * val.width() + xx) < (y * val.width() + x))) return false;
      }
    return true;
  }

  static Image<float> gaussian(const Image<float>& in, float sigma) {
    if (!(sigma > 0)) return in;
    const int r = int(std::ceil(3 * sigma));
    std::vector<float> k(std::size_t(2 * r + 1));
    float s = 0;
    for (int i = -r; i <= r; ++i) s += k[std::size_t(i + r)] = std::exp(-0.5f * float(i * i) / (sigma * sigma));
    for (auto& w : k) w /= s;
    Image<float> tmp(in.width(), in.height(), 0.0f), out(in.width(), in.height(), 0.0f);
    for (int y = 0; y < in.height(); ++y)
      for (int x = 0; x < in.width(); ++x) {
        float acc = 0;
        for (int i = -r; i <= r; ++i) {
          const int xx = x + i;
          if (xx >= 0 && xx < in.width()) acc += k[std::size_t(i + r)] * in(xx, y);
        }
        tmp(x, y) = acc;
      }
    for (int y = 0; y < in.height(); ++y)
      for (int x = 0; x < in.width(); ++x) {
        float acc = 0;
        for (int i = -r; i <= r; ++i) {
          const int yy = y + i;
          if (yy >= 0 && yy < in.height()) acc += k[std::size_t(i + r)] * tmp(x, yy);
        }
        out(x, y) = acc;
      }
    return out;
  }

  HeadDetectorOptions opt_;
};

}  // namespace hamon::detect
