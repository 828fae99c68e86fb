#pragma once
/// \file
/// Large horizontal surfaces in a depth image (table tops, seats, shelves) by seeded region growing against a plane that is refitted as the
/// region grows: a region keeps one plane, so a curved body touching a flat
/// face does not chain into it, and no per-pixel normal is needed (Kinect
/// noise makes those useless beyond 2 m). People have no flat patch of a
/// fifth of a square metre, so removing such planes before segmentation keeps
/// furniture a person touches out of their mask. Only horizontal planes are
/// taken (seats, table tops, shelves): beyond 3 m a standing body's front is a
/// vertical plane within the sensor's noise.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"

namespace hamon::detect {

struct PlaneOptions {
  int seed_step_px = 8;           ///< seeds on this grid
  int seed_radius_px = 4;         ///< the seed plane is fitted over this window
  float sigma_m = 0.004f;         ///< depth noise: sigma_m + sigma_per_m2 * z^2
  float sigma_per_m2 = 0.0015f;
  float accept_sigmas = 2.5f;     ///< a pixel joins within this many sigmas of the plane
  float min_area_m2 = 0.12f;      ///< smaller flat patches stay
  float horizontal_cos = 0.94f;   ///< |normal . up| above this is a horizontal plane
  /// A plane's points scatter about it like the noise: the rms of their
  /// distances in sigmas is about 0.85-1.2 after the accept_sigmas cut. A
  /// band that a horizontal plane cuts from a wall (and from the person
  /// before it) fills the accept band evenly, accept_sigmas / sqrt(3) = 1.44.
  float max_rms_sigmas = 1.25f;

  void validate() const {
    if (seed_step_px < 1) throw ConfigError("PlaneOptions::seed_step_px", ">= 1");
    if (seed_radius_px < 1) throw ConfigError("PlaneOptions::seed_radius_px", ">= 1");
    if (!(min_area_m2 > 0)) throw ConfigError("PlaneOptions::min_area_m2", "> 0");
    if (!(sigma_m > 0)) throw ConfigError("PlaneOptions::sigma_m", "> 0");
    if (!(max_rms_sigmas > 0)) throw ConfigError("PlaneOptions::max_rms_sigmas", "> 0");
  }
};

namespace detail {
struct PlaneFit {
  Eigen::Vector3f n = Eigen::Vector3f::Zero();
  float d = 0, rms = 0;
  bool ok = false;
};
template <class It>
PlaneFit fit_plane(It begin, It end) {
  PlaneFit f;
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  int n = 0;
  for (auto it = begin; it != end; ++it) mean += *it, ++n;
  if (n < 3) return f;
  mean /= float(n);
  Eigen::Matrix3f C = Eigen::Matrix3f::Zero();
  for (auto it = begin; it != end; ++it) C += (*it - mean) * (*it - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> es(C / float(n));
  f.n = es.eigenvectors().col(0);
  f.d = -f.n.dot(mean);
  f.rms = std::sqrt(std::max(0.0f, es.eigenvalues()(0)));
  // A line of points is no plane.
  f.ok = es.eigenvalues()(1) > 4.0f * es.eigenvalues()(0) && es.eigenvalues()(1) > 1e-6f;
  return f;
}
}  // namespace detail

/// A mask (255) of the pixels on large planes; `up` is the floor normal in the camera frame.
inline Mask large_planes(DepthViewMm depth_mm, const Intrinsics& K, const Eigen::Vector3f& up,
                         const PlaneOptions& opt = {}) {
  opt.validate();
  const int W = depth_mm.width(), H = depth_mm.height();
  std::vector<Eigen::Vector3f> P(std::size_t(W) * H, Eigen::Vector3f::Zero());
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      if (depth_mm(u, v)) P[std::size_t(v) * W + u] = K.back_project<float>(float(u), float(v), 0.001f * depth_mm(u, v));
  auto sigma = [&](float z) { return opt.sigma_m + opt.sigma_per_m2 * z * z; };
  Mask out(W, H, 0);
  std::vector<std::uint8_t> used(std::size_t(W) * H, 0);   // in an accepted plane, or tried as a failed region
  std::vector<std::uint32_t> stamp(std::size_t(W) * H, 0);  // region id that visited a pixel
  // Pixels of a rejected region (a wall, a door) seed no new region: the
  // seed would grow the same region again, once per seed in it (quadratic
  // in the wall's size: seconds per frame for an empty room).
  std::vector<std::uint8_t> tried(std::size_t(W) * H, 0);
  std::vector<Eigen::Vector3f> pts;
  std::vector<std::int32_t> region, stack;
  const float pix_area = 1.0f / float(K.fx * K.fy);
  const int r = opt.seed_radius_px;
  std::uint32_t id = 0;
  for (int sv = r; sv < H - r; sv += opt.seed_step_px)
    for (int su = r; su < W - r; su += opt.seed_step_px) {
      const auto si = std::size_t(sv) * W + su;
      if (used[si] || tried[si] || !depth_mm(su, sv)) continue;
      pts.clear();
      for (int dv = -r; dv <= r; dv += 2)
        for (int du = -r; du <= r; du += 2)
          if (depth_mm(su + du, sv + dv)) pts.push_back(P[std::size_t(sv + dv) * W + su + du]);
      if (int(pts.size()) < (r + 1) * (r + 1) / 2) continue;
      auto fit = detail::fit_plane(pts.begin(), pts.end());
      if (!fit.ok || fit.rms > sigma(P[si].z())) continue;
      ++id;
      region.clear();
      stack.assign(1, std::int32_t(si));
      stamp[si] = id;
      std::size_t next_refit = 64;
      while (!stack.empty()) {
        const auto i = std::size_t(stack.back());
        stack.pop_back();
        region.push_back(std::int32_t(i));
        if (region.size() >= next_refit) {
          pts.clear();
          for (auto k : region) pts.push_back(P[std::size_t(k)]);
          const auto refit = detail::fit_plane(pts.begin(), pts.end());
          if (refit.ok) fit = refit;
          next_refit *= 2;
        }
        const int u = int(i % std::size_t(W)), v = int(i / std::size_t(W));
        const int nu[4] = {u + 1, u - 1, u, u}, nv[4] = {v, v, v + 1, v - 1};
        for (int k = 0; k < 4; ++k) {
          if (nu[k] < 0 || nv[k] < 0 || nu[k] >= W || nv[k] >= H) continue;
          const auto j = std::size_t(nv[k]) * W + nu[k];
          if (stamp[j] == id || used[j] || !depth_mm(nu[k], nv[k])) continue;
          if (std::abs(fit.n.dot(P[j]) + fit.d) > opt.accept_sigmas * sigma(P[j].z())) continue;
          stamp[j] = id;
          stack.push_back(std::int32_t(j));
        }
      }
      float area = 0;
      for (auto k : region) {
        const Eigen::Vector3f& p = P[std::size_t(k)];
        area += p.z() * p.z() * pix_area / std::max(0.2f, std::abs(fit.n.dot(p.normalized())));
      }
      bool plane = area >= opt.min_area_m2;
      // Only horizontal planes: at Kinect noise a standing body's front is a
      // vertical plane within noise, so vertical planes cannot be told from people.
      plane = plane && std::abs(fit.n.dot(up)) >= opt.horizontal_cos;
      // A surface, not a band cut from one (max_rms_sigmas), judged about
      // the plane refitted to the whole region.
      if (plane) {
        pts.clear();
        for (auto k : region) pts.push_back(P[std::size_t(k)]);
        const auto whole = detail::fit_plane(pts.begin(), pts.end());
        double e2 = 0;
        for (const auto& p : pts) {
          const double e = double(whole.n.dot(p) + whole.d) / double(sigma(p.z()));
          e2 += e * e;
        }
        plane = whole.ok && std::sqrt(e2 / double(pts.size())) <= double(opt.max_rms_sigmas);
      }
      for (auto k : region) {
        if (plane) {
          used[std::size_t(k)] = 1;
          out.pixels()[std::size_t(k)] = 255;
        } else {
          tried[std::size_t(k)] = 1;
        }
      }
    }
  return out;
}

}  // namespace hamon::detect
