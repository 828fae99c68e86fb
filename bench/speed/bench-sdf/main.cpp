// bench-sdf: SDF construction time, trilinear value+gradient lookups per
// second, and the exact 2D distance transform against OpenCV's on QVGA
// silhouettes (seed 5.3.1.2 / 5.3.1.3). Times are thread CPU times (the
// machine is shared), medians over repeats.
//
// Ends with: RESULT sdf_mlookups_per_s=... sdf_build_s=... dt2d_speedup_vs_opencv=...
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <time.h>
#include <vector>

#include "hamon/core/random.hpp"
#include "hamon/sdf.hpp"

using namespace hamon;
using Vec3 = Eigen::Vector3f;

namespace {

double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <class F>
double median_time(int repeats, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < repeats; ++r) {
    const double t0 = cpu_now();
    f();
    t.push_back(cpu_now() - t0);
  }
  return median(t);
}

/// The 10 parts of a human stand-in (torso, head, arms, forearms, thighs, shins).
std::vector<TriangleMeshf> human_parts() {
  std::vector<TriangleMeshf> parts;
  parts.push_back(sdf::make_ellipsoid_mesh(Vec3(0.17f, 0.11f, 0.30f), 64, 32));  // torso
  parts.push_back(sdf::make_ellipsoid_mesh(Vec3(0.08f, 0.10f, 0.12f), 32, 16));  // head
  for (int side = 0; side < 2; ++side) {
    parts.push_back(sdf::make_capsule_mesh(0.045f, 0.12f, 32, 8, 8));  // upper arm
    parts.push_back(sdf::make_capsule_mesh(0.040f, 0.12f, 32, 8, 8));  // forearm
    parts.push_back(sdf::make_capsule_mesh(0.070f, 0.18f, 32, 8, 8));  // thigh
    parts.push_back(sdf::make_capsule_mesh(0.050f, 0.18f, 32, 8, 8));  // shin
  }
  return parts;
}

/// Random points within +-band of the mesh surface (area-weighted triangles, offset along the normal).
Eigen::Matrix3Xf near_surface_points(const TriangleMeshf& mesh, int n, float band, Rng& rng) {
  const auto tris = sdf::detail::prepare_triangles<float>(mesh, 1e-6);
  std::vector<double> cum;
  double area = 0;
  for (const auto& t : tris) cum.push_back(area += 0.5 * double((t.b - t.a).cross(t.c - t.a).norm()));
  Eigen::Matrix3Xf pts(3, n);
  for (int i = 0; i < n; ++i) {
    const auto& t = tris[std::size_t(std::lower_bound(cum.begin(), cum.end(), rng.uniform(0, area)) - cum.begin())];
    float u = float(rng.uniform()), w = float(rng.uniform());
    if (u + w > 1) u = 1 - u, w = 1 - w;
    pts.col(i) = t.a + u * (t.b - t.a) + w * (t.c - t.a) + float(rng.uniform(-band, band)) * t.normal;
  }
  return pts;
}

Mask qvga_silhouette(Rng& rng) {
  Mask m(320, 240, 0);
  const double cx = rng.uniform(120, 200), cy = rng.uniform(100, 140);
  for (int v = 0; v < m.height(); ++v)
    for (int u = 0; u < m.width(); ++u) {
      const double x = u - cx, y = v - cy;
      const bool body = x * x / (32.0 * 32.0) + y * y / (70.0 * 70.0) <= 1;
      const bool head = std::hypot(x, y + 85) <= 16;
      const bool arms = std::abs(y + 30) < 6 && std::abs(x) < 85;
      const bool legs = y > 40 && y < 115 && std::abs(std::abs(x) - 14) < 10;
      m(u, v) = (body || head || arms || legs) ? 255 : 0;
    }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench-sdf: SDF build time, lookups per second, 2D distance transform vs OpenCV"};
  int lookups = 1'000'000, repeats = 7, dt_repeats = 101;
  std::uint64_t seed = 1;
  std::string picture_dir;
  app.add_option("--pictures", picture_dir, "write sdf_slice.png and dt2d_signed.png into this folder");
  app.add_option("--lookups", lookups, "random near-surface points per lookup run")->check(CLI::PositiveNumber);
  app.add_option("--repeats", repeats, "repeats of builds and lookup runs (median)")->check(CLI::PositiveNumber);
  app.add_option("--dt-repeats", dt_repeats, "repeats of the 2D transforms (median)")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of the random points and silhouettes");
  CLI11_PARSE(app, argc, argv);
  Rng rng(seed);

  // ---- build times ----
  const auto capsule = sdf::make_capsule_mesh(0.05f, 0.15f, 32, 8, 8);
  const auto dense = sdf::make_ellipsoid_mesh(Vec3(0.17f, 0.11f, 0.30f), 72, 70);
  const auto parts = human_parts();
  sdf::SdfGridf capsule_sdf, dense_sdf;
  const double t_capsule = median_time(repeats, [&] { capsule_sdf = sdf::mesh_to_sdf(capsule); });
  const double t_dense = median_time(repeats, [&] { dense_sdf = sdf::mesh_to_sdf(dense); });
  std::vector<sdf::SdfGridf> human;
  const double t_human = median_time(std::max(1, repeats / 2), [&] {
    human.clear();
    for (const auto& p : parts) human.push_back(sdf::mesh_to_sdf(p));
  });
  long human_tris = 0, human_voxels = 0;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    human_tris += long(parts[i].triangle_count());
    human_voxels += long(human[i].values().size());
  }
  std::printf("build (5 mm voxels, 10 cm padding, CPU time, median of %d):\n", repeats);
  std::printf("  capsule r 5 cm, length 30 cm: %5ld triangles, %8zu voxels: %8.1f ms\n", long(capsule.triangle_count()),
              capsule_sdf.values().size(), t_capsule * 1e3);
  std::printf("  ellipsoid 34x22x60 cm       : %5ld triangles, %8zu voxels: %8.1f ms\n", long(dense.triangle_count()),
              dense_sdf.values().size(), t_dense * 1e3);
  std::printf("  10-part human stand-in      : %5ld triangles, %8ld voxels: %8.1f ms\n\n", human_tris, human_voxels,
              t_human * 1e3);

  // ---- lookups ----
  const Eigen::Matrix3Xf pts = near_surface_points(capsule, lookups, 0.03f, rng);
  volatile float sink = 0;
  const double t_single = median_time(repeats, [&] {
    float acc = 0;
    Vec3 g;
    for (Eigen::Index i = 0; i < pts.cols(); ++i) {
      acc += capsule_sdf.value_and_gradient(pts.col(i), g);
      acc += g.x();
    }
    sink = sink + acc;
  });
  // The same points in a spatially coherent order (as a depth image's
  // back-projected points arrive): sorted by their grid cell.
  Eigen::Matrix3Xf sorted = pts;
  {
    std::vector<std::pair<long, Eigen::Index>> key(std::size_t(pts.cols()));
    const float h = capsule_sdf.voxel_size();
    for (Eigen::Index i = 0; i < pts.cols(); ++i) {
      const Eigen::Vector3i c = ((pts.col(i) - capsule_sdf.origin()) / h).array().floor().cast<int>();
      key[std::size_t(i)] = {(long(c.z()) * 4096 + c.y()) * 4096 + c.x(), i};
    }
    std::sort(key.begin(), key.end());
    for (Eigen::Index i = 0; i < pts.cols(); ++i) sorted.col(i) = pts.col(key[std::size_t(i)].second);
  }
  const double t_sorted = median_time(repeats, [&] {
    float acc = 0;
    Vec3 g;
    for (Eigen::Index i = 0; i < sorted.cols(); ++i) {
      acc += capsule_sdf.value_and_gradient(sorted.col(i), g);
      acc += g.x();
    }
    sink = sink + acc;
  });
  Eigen::VectorXf values(pts.cols());
  Eigen::Matrix3Xf grads(3, pts.cols());
  const double t_batch = median_time(repeats, [&] { capsule_sdf.evaluate(pts, values, grads); });
  // Tracker-like access: every point (in the torso's frame) into all 10 part grids.
  const Eigen::Matrix3Xf body_pts = near_surface_points(parts[0], lookups / 10, 0.05f, rng);
  const double t_multi = median_time(repeats, [&] {
    float acc = 0;
    Vec3 g;
    for (Eigen::Index i = 0; i < body_pts.cols(); ++i)
      for (const auto& s : human) {
        acc += s.value_and_gradient(body_pts.col(i), g);
        acc += g.y();
      }
    sink = sink + acc;
  });
  const double mlps = double(pts.cols()) / t_single * 1e-6;
  std::printf("lookups (value + gradient, points within 3 cm of the surface, median of %d):\n", repeats);
  std::printf("  one grid, point loop        : %7.1f M/s (%.1f ns each)\n", mlps, t_single / double(pts.cols()) * 1e9);
  std::printf("  one grid, evaluate() batch  : %7.1f M/s\n", double(pts.cols()) / t_batch * 1e-6);
  std::printf("  one grid, coherent order    : %7.1f M/s (%.1f ns each)\n", double(pts.cols()) / t_sorted * 1e-6,
              t_sorted / double(pts.cols()) * 1e9);
  std::printf("  10 grids per point          : %7.1f M/s (24 MB of grids: cache-bound)\n\n", double(body_pts.cols()) * 10 / t_multi * 1e-6);
  // ---- 2D distance transforms on QVGA silhouettes ----
  std::vector<Mask> masks;
  for (int i = 0; i < 5; ++i) masks.push_back(qvga_silhouette(rng));
  std::vector<double> ours_t, cv_t, ours_signed_t, cv_signed_t;
  double max_diff = 0;
  for (const auto& m : masks) {
    cv::Mat fg(m.height(), m.width(), CV_8UC1, const_cast<std::uint8_t*>(m.data())), bg, d_cv, d_in, d_out;
    cv::bitwise_not(fg, bg);
    Image<float> d;
    ours_t.push_back(median_time(dt_repeats, [&] { d = sdf::distance_transform(m); }));
    cv_t.push_back(median_time(dt_repeats, [&] { cv::distanceTransform(bg, d_cv, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F); }));
    ours_signed_t.push_back(median_time(dt_repeats, [&] { d = sdf::signed_distance_transform(m); }));
    cv_signed_t.push_back(median_time(dt_repeats, [&] {
      cv::distanceTransform(bg, d_out, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
      cv::distanceTransform(fg, d_in, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
      d_out -= d_in;  // the same two transforms and a combination
    }));
    const auto ours = sdf::distance_transform(m);
    for (int v = 0; v < m.height(); ++v)
      for (int u = 0; u < m.width(); ++u) max_diff = std::max(max_diff, double(std::abs(ours(u, v) - d_cv.at<float>(v, u))));
  }
  const double dt_ours = median(ours_t), dt_cv = median(cv_t);
  std::printf("2D Euclidean distance transform, 320x240 silhouettes (median of %d x 5 masks):\n", dt_repeats);
  std::printf("  hamon distance_transform        : %7.3f ms\n", dt_ours * 1e3);
  std::printf("  cv::distanceTransform PRECISE   : %7.3f ms   (max |difference| %.2g px)\n", dt_cv * 1e3, max_diff);
  std::printf("  hamon signed_distance_transform : %7.3f ms\n", median(ours_signed_t) * 1e3);
  std::printf("  OpenCV, two transforms          : %7.3f ms\n\n", median(cv_signed_t) * 1e3);

  if (!picture_dir.empty()) {
    // A slice through the ellipsoid's SDF (x-z plane, y = 0) and the signed 2D field of a silhouette,
    // colour-mapped, with the zero level in white.
    auto colour = [](const cv::Mat& f, float range) {
      cv::Mat u8, bgr;
      f.convertTo(u8, CV_8U, 127.5 / range, 127.5);
      cv::applyColorMap(u8, bgr, cv::COLORMAP_JET);
      for (int v = 1; v < f.rows; ++v)
        for (int u = 1; u < f.cols; ++u)
          if ((f.at<float>(v, u) < 0) != (f.at<float>(v, u - 1) < 0) || (f.at<float>(v, u) < 0) != (f.at<float>(v - 1, u) < 0))
            bgr.at<cv::Vec3b>(v, u) = {255, 255, 255};
      return bgr;
    };
    const int w = 400, h = 600;
    cv::Mat slice(h, w, CV_32F);
    const Vec3 lo = dense_sdf.origin(), hi = dense_sdf.max_corner();
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const Vec3 p(lo.x() + (hi.x() - lo.x()) * float(u) / float(w - 1), 0.f,
                     hi.z() - (hi.z() - lo.z()) * float(v) / float(h - 1));
        slice.at<float>(v, u) = dense_sdf.value(p);
      }
    cv::imwrite(picture_dir + "/sdf_slice.png", colour(slice, 0.15f));
    const auto sd = sdf::signed_distance_transform(masks.front());
    const cv::Mat sdm(sd.height(), sd.width(), CV_32F, const_cast<float*>(sd.data()));
    cv::imwrite(picture_dir + "/dt2d_signed.png", colour(sdm, 60.f));
    std::printf("pictures written to %s\n", picture_dir.c_str());
  }

  std::printf("RESULT sdf_mlookups_per_s=%.2f sdf_mlookups_coherent_per_s=%.2f sdf_build_s=%.4f sdf_build_10k_s=%.4f sdf_build_human10_s=%.4f "
              "dt2d_ms=%.4f dt2d_speedup_vs_opencv=%.3f dt2d_signed_speedup_vs_opencv=%.3f\n",
              mlps, double(pts.cols()) / t_sorted * 1e-6, t_capsule, t_dense, t_human, dt_ours * 1e3, dt_cv / dt_ours,
              median(cv_signed_t) / median(ours_signed_t));
  return 0;
}
