// bench-octree: hamon's linear octree change detector against PCL's
// OctreePointCloudChangeDetector on the same clouds, in one run, at the same
// resolution (seed 3.3 / 7.3). Checks that the "added" point sets agree and
// prints median times per pair and their ratio.
#include <pcl/common/common.h>
#include <pcl/common/io.h>
#include <pcl/octree/octree_pointcloud_changedetector.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <hamon/core/random.hpp>
#include <hamon/io/pcl_cloud.hpp>
#include <hamon/octree.hpp>
#include <iostream>

using namespace hamon;
using PointCloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Thread CPU time: the machine is shared, and wall time would charge other
// processes' scheduling to whichever library happened to be running.
double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}
template <class F>
double time_ms(F&& f) {
  const double t0 = cpu_ms();
  f();
  return cpu_ms() - t0;
}

// A room of 5 x 4 x 2.5 m (floor, walls, ceiling-less) with box furniture,
// its surfaces sampled with `n` points; `moved` shifts the chair box.
PointCloud::Ptr room_cloud(int n, std::uint64_t seed, bool moved) {
  struct Box {
    Eigen::Vector3f lo, hi;
  };
  std::vector<Box> boxes = {{{0.2f, 0.2f, 0.0f}, {1.8f, 0.8f, 0.75f}},   // table
                            {{3.5f, 0.1f, 0.0f}, {4.6f, 0.7f, 2.0f}},   // cupboard
                            {{1.0f, 1.5f, 0.0f}, {1.45f, 1.95f, 0.9f}},  // chair
                            {{2.5f, 3.0f, 0.0f}, {4.5f, 3.9f, 0.45f}}};  // bed
  if (moved) boxes[2].lo += Eigen::Vector3f(0.7f, 0.4f, 0.0f), boxes[2].hi += Eigen::Vector3f(0.7f, 0.4f, 0.0f);
  Rng rng(seed);  // the same seed gives the same samples, so only the moved box differs
  auto cloud = std::make_shared<PointCloud>();
  cloud->reserve(std::size_t(n));
  for (int i = 0; i < n; ++i) {
    const double r = rng.uniform();
    Eigen::Vector3f p;
    if (r < 0.3) {
      p << float(rng.uniform(0, 5)), float(rng.uniform(0, 4)), 0.0f;  // floor
    } else if (r < 0.6) {
      const double w = rng.uniform(0, 18), h = rng.uniform(0, 2.5);  // the 4 walls, unrolled
      if (w < 5) p << float(w), 0.0f, float(h);
      else if (w < 9) p << 5.0f, float(w - 5), float(h);
      else if (w < 14) p << float(14 - w), 4.0f, float(h);
      else p << 0.0f, float(18 - w), float(h);
    } else {
      const Box& b = boxes[std::size_t(rng.uniform_int(0, 3))];
      Eigen::Vector3f u(float(rng.uniform()), float(rng.uniform()), float(rng.uniform()));
      const int axis = int(rng.uniform_int(0, 2));
      u[axis] = rng.uniform() < 0.5 ? 0.0f : 1.0f;
      p = b.lo + (b.hi - b.lo).cwiseProduct(u);
    }
    p += Eigen::Vector3f(float(rng.normal(0, 0.001)), float(rng.normal(0, 0.001)), float(rng.normal(0, 0.001)));
    cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  return cloud;
}

struct Pair {
  std::string name;
  PointCloud::Ptr a, b;
  double leaf_m;
};

struct PairResult {
  double hamon_ms, pcl_ms;
  std::size_t added, removed;
  bool agree;
};

PairResult run_pair(const Pair& p, int reps, unsigned min_pts) {
  // One box for both libraries: PCL's, read back after it rounds it to a cube of
  // 2^depth leaves, so that both compute identical leaf keys.
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D(*p.a, lo, hi);
  Eigen::Vector4f lo2, hi2;
  pcl::getMinMax3D(*p.b, lo2, hi2);
  lo = lo.cwiseMin(lo2);
  hi = hi.cwiseMax(hi2);
  octree::OctreeOptions box;
  {
    pcl::octree::OctreePointCloudChangeDetector<pcl::PointXYZ> probe(p.leaf_m);
    probe.defineBoundingBox(lo.x() - 0.01, lo.y() - 0.01, lo.z() - 0.01, hi.x() + 0.01, hi.y() + 0.01, hi.z() + 0.01);
    probe.getBoundingBox(box.min_m.x(), box.min_m.y(), box.min_m.z(), box.max_m.x(), box.max_m.y(), box.max_m.z());
  }
  box.leaf_size_m = p.leaf_m;
  const auto va = io::xyz_view(*p.a), vb = io::xyz_view(*p.b);
  octree::DiffOptions dopt;
  dopt.min_points_per_leaf = min_pts;

  std::vector<double> th, tp;
  octree::OctreeDiff hd;
  pcl::Indices pcl_added;
  for (int r = 0; r < reps; ++r) {
    th.push_back(time_ms([&] { hd = octree::diff(octree::Octree(box, va), octree::Octree(box, vb), dopt); }));
    tp.push_back(time_ms([&] {
      pcl::octree::OctreePointCloudChangeDetector<pcl::PointXYZ> det(p.leaf_m);
      det.defineBoundingBox(box.min_m.x(), box.min_m.y(), box.min_m.z(), box.max_m.x(), box.max_m.y(), box.max_m.z());
      det.setInputCloud(p.a);
      det.addPointsFromInputCloud();
      det.switchBuffers();
      det.setInputCloud(p.b);
      det.addPointsFromInputCloud();
      pcl_added.clear();
      det.getPointIndicesFromNewVoxels(pcl_added, min_pts);
    }));
  }
  std::vector<std::uint32_t> a(hd.added.begin(), hd.added.end());
  std::vector<std::uint32_t> b(pcl_added.begin(), pcl_added.end());
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  return {median(th), median(tp), a.size(), hd.removed.size(), a == b};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hamon octree change detection vs pcl::octree::OctreePointCloudChangeDetector"};
  std::string data = std::string(HAMON_DATA_DIR) + "/osd-tabletop";
  int reps = 9;
  unsigned min_pts = 1;
  double osd_leaf = 0.01, room_leaf = 0.02;
  app.add_option("--data", data, "folder of the OSD table-top PCD files")->capture_default_str();
  app.add_option("--reps", reps, "timed repetitions per pair (median reported)")->capture_default_str();
  app.add_option("--min-points", min_pts, "min points per leaf filter (both libraries)")->capture_default_str();
  app.add_option("--osd-leaf", osd_leaf, "leaf size on the table-top scenes (m)")->capture_default_str();
  app.add_option("--room-leaf", room_leaf, "leaf size on the synthetic rooms (m)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  std::vector<Pair> pairs;
  const std::vector<std::string> scenes = {"learn0", "learn17", "learn25", "learn33", "learn40"};
  std::vector<PointCloud::Ptr> osd;
  try {
    for (const auto& s : scenes) {
      auto c = io::read_pcd<pcl::PointXYZRGBL>(data + "/" + s + ".pcd");
      auto xyz = std::make_shared<PointCloud>();
      pcl::copyPointCloud(*c, *xyz);
      osd.push_back(xyz);
      // a perturbed copy: 2 mm noise on all points and the first object moved 8 cm
      Rng rng(std::hash<std::string>{}(s));
      auto pert = std::make_shared<PointCloud>(*xyz);
      for (std::size_t i = 0; i < pert->size(); ++i) {
        auto& q = (*pert)[i];
        if (!std::isfinite(q.x)) continue;
        q.x += float(rng.normal(0, 0.002));
        q.y += float(rng.normal(0, 0.002));
        q.z += float(rng.normal(0, 0.002));
        if ((*c)[i].label >= 20 && (*c)[i].label < 30) q.x += 0.08f;
      }
      pairs.push_back({s + " vs perturbed", xyz, pert, osd_leaf});
    }
    for (std::size_t i = 0; i + 1 < osd.size(); ++i)
      pairs.push_back({scenes[i] + " vs " + scenes[i + 1], osd[i], osd[i + 1], osd_leaf});
  } catch (const Error& e) {
    std::cerr << "table-top scenes skipped: " << e.what() << '\n';
  }
  for (int n : {50000, 100000, 200000, 300000})
    pairs.push_back({"room " + std::to_string(n / 1000) + "k, chair moved", room_cloud(n, 7, false), room_cloud(n, 7, true), room_leaf});

  std::printf("%-34s %9s %9s %8s %9s %9s %7s %s\n", "pair", "points", "leaf_cm", "hamon_ms", "pcl_ms", "speedup", "added", "agree");
  std::vector<double> ratios;
  bool all_agree = true;
  for (const auto& p : pairs) {
    const auto r = run_pair(p, reps, min_pts);
    ratios.push_back(r.pcl_ms / r.hamon_ms);
    all_agree &= r.agree;
    std::printf("%-34s %9zu %9.1f %8.2f %9.2f %9.2f %7zu %s (removed %zu)\n", p.name.c_str(), p.a->size(), p.leaf_m * 100,
                r.hamon_ms, r.pcl_ms, r.pcl_ms / r.hamon_ms, r.added, r.agree ? "yes" : "NO", r.removed);
  }
  std::printf("RESULT speedup_vs_pcl=%.2f min_speedup=%.2f added_sets_agree=%d pairs=%zu\n", median(ratios),
              *std::min_element(ratios.begin(), ratios.end()), int(all_agree), pairs.size());
  return all_agree ? 0 : 1;
}
