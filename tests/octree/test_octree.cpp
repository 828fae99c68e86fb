#include <doctest/doctest.h>

#include <hamon/core/cloud.hpp>
#include <hamon/core/random.hpp>
#include <hamon/octree.hpp>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <tuple>

#include "test_support.hpp"

using namespace hamon;
using namespace hamon::octree;

namespace {
// A box (surface samples) plus a plane, the kind of cloud a room scan gives.
Cloudf box_and_plane(Rng& rng, int n, Eigen::Vector3f box_min, Eigen::Vector3f box_size) {
  Cloudf c(3, n);
  for (int i = 0; i < n; ++i) {
    if (i % 2 == 0) {  // floor plane z = 0 over 2x2 m
      c.col(i) << float(rng.uniform(0, 2)), float(rng.uniform(0, 2)), 0.0f;
    } else {  // a face of the box
      Eigen::Vector3f u(float(rng.uniform()), float(rng.uniform()), float(rng.uniform()));
      const int axis = int(rng.uniform_int(0, 2));
      u[axis] = rng.uniform() < 0.5 ? 0.0f : 1.0f;
      c.col(i) = box_min + box_size.cwiseProduct(u);
    }
  }
  return c;
}
using Key = std::tuple<long, long, long>;
std::map<Key, std::vector<std::uint32_t>> brute_leaves(const Cloudf& c, const OctreeOptions& o) {
  std::map<Key, std::vector<std::uint32_t>> m;
  for (Eigen::Index i = 0; i < c.cols(); ++i) {
    const Eigen::Vector3d p = c.col(i).cast<double>();
    if (!p.allFinite()) continue;
    const Eigen::Vector3d f = (p - o.min_m) / o.leaf_size_m;
    const Eigen::Array3i n = o.leaves_per_axis();
    if ((f.array() < 0).any() || (f.array() >= n.cast<double>()).any()) continue;
    m[{long(f.x()), long(f.y()), long(f.z())}].push_back(std::uint32_t(i));
  }
  return m;
}
}  // namespace

TEST_CASE("Morton codes round-trip and order children of a node contiguously") {
  Rng rng(3);
  for (int t = 0; t < 1000; ++t) {
    const VoxelKey k{std::uint32_t(rng.uniform_int(0, (1 << 21) - 1)), std::uint32_t(rng.uniform_int(0, (1 << 21) - 1)),
                     std::uint32_t(rng.uniform_int(0, (1 << 21) - 1))};
    CHECK(morton_decode(morton_encode(k)) == k);
    // the parent's code is the child's code without its last 3 bits
    CHECK((morton_encode(k) >> 3) == morton_encode({k.x / 2, k.y / 2, k.z / 2}));
  }
}

TEST_CASE("Octree leaves equal a brute-force voxel map, NaN and outside points dropped") {
  Rng rng(11);
  Cloudf c = box_and_plane(rng, 5000, {0.5f, 0.5f, 0.0f}, {0.4f, 0.3f, 0.8f});
  c.col(7).setConstant(std::numeric_limits<float>::quiet_NaN());
  c.col(8) << 5.0f, 0.0f, 0.0f;  // outside the box
  OctreeOptions o;
  o.min_m = Eigen::Vector3d(-0.01, -0.01, -0.01);
  o.max_m = Eigen::Vector3d(2.01, 2.01, 1.0);
  o.leaf_size_m = 0.05;
  const Octree tree(o, c);
  const auto ref = brute_leaves(c, o);
  REQUIRE(tree.leaf_count() == ref.size());
  CHECK(tree.dropped_count() == 2);
  CHECK(tree.point_count() == 4998);
  CHECK(tree.depth() == 6);  // 41 leaves per axis -> 64 = 2^6
  for (const auto& [key, pts] : ref) {
    const VoxelKey k{std::uint32_t(std::get<0>(key)), std::uint32_t(std::get<1>(key)), std::uint32_t(std::get<2>(key))};
    const auto leaf = tree.find_leaf(morton_encode(k));
    REQUIRE(leaf.has_value());
    const auto got = tree.leaf_points(*leaf);
    CHECK(std::vector<std::uint32_t>(got.begin(), got.end()) == pts);  // ascending, same set
    const Eigen::Vector3d centre = tree.voxel_center(k);
    CHECK(tree.find_leaf_at(centre) == leaf);
  }
  CHECK(tree.node_count(tree.depth()) == tree.leaf_count());
  CHECK(tree.node_count(0) == 1);
  std::size_t total = 0, nodes = 0;
  tree.for_each_node(3, [&](std::uint64_t, std::size_t b, std::size_t e, std::size_t n) {
    CHECK(e > b);
    total += n;
    ++nodes;
  });
  CHECK(total == tree.point_count());
  CHECK(nodes == tree.node_count(3));
  CHECK(nodes < tree.leaf_count());
}

TEST_CASE("Radix sort agrees with std::stable_sort on large inputs") {
  Rng rng(5);
  std::vector<std::uint64_t> codes(20000);
  std::vector<std::uint32_t> idx(codes.size());
  for (std::size_t i = 0; i < codes.size(); ++i) codes[i] = std::uint64_t(rng.uniform_int(0, 5000)) * 977u, idx[i] = std::uint32_t(i);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> ref;
  for (std::size_t i = 0; i < codes.size(); ++i) ref.emplace_back(codes[i], idx[i]);
  std::stable_sort(ref.begin(), ref.end(), [](auto& a, auto& b) { return a.first < b.first; });
  octree::detail::radix_sort_pairs(codes, idx, 33);
  for (std::size_t i = 0; i < codes.size(); ++i) {
    CHECK(codes[i] == ref[i].first);
    CHECK(idx[i] == ref[i].second);
  }
}

TEST_CASE("Diff reports appeared and vanished leaves with the min-points filter") {
  Rng rng(21);
  const Cloudf scene = box_and_plane(rng, 8000, {0.5f, 0.5f, 0.0f}, {0.4f, 0.3f, 0.8f});
  // `after`: the box moved by 0.6 m in x; the floor stays.
  Cloudf after = scene;
  for (Eigen::Index i = 1; i < after.cols(); i += 2) after(0, i) += 0.6f;
  Cloudf both(3, 2 * scene.cols());
  both << scene, after;
  const auto box = OctreeOptions::bounding(both, 0.04, 0.01);
  const Octree ta(box, scene), tb(box, after);
  const auto d = diff(ta, tb);
  // brute force
  const auto la = brute_leaves(scene, box), lb = brute_leaves(after, box);
  std::set<std::uint32_t> added, removed;
  for (const auto& [k, pts] : lb)
    if (!la.count(k)) added.insert(pts.begin(), pts.end());
  for (const auto& [k, pts] : la)
    if (!lb.count(k)) removed.insert(pts.begin(), pts.end());
  CHECK(std::set<std::uint32_t>(d.added.begin(), d.added.end()) == added);
  CHECK(std::set<std::uint32_t>(d.removed.begin(), d.removed.end()) == removed);
  CHECK(d.added.size() == added.size());  // no duplicates
  // most added points belong to the moved box (odd indices), and some exist
  std::size_t odd = 0;
  for (auto i : d.added) odd += i % 2;
  CHECK(d.added.size() > 1000);
  CHECK(double(odd) / double(d.added.size()) > 0.9);
  CHECK(d.removed.size() > 1000);

  // The filter keeps only leaves holding at least k points.
  DiffOptions f;
  f.min_points_per_leaf = 4;
  const auto d4 = diff(ta, tb, f);
  std::size_t expect = 0, leaves = 0;
  for (const auto& [k, pts] : lb)
    if (!la.count(k) && pts.size() >= 4) expect += pts.size(), ++leaves;
  CHECK(d4.added.size() == expect);
  CHECK(d4.added_leaves == leaves);
  CHECK(d4.added.size() < d.added.size());

  // Identical clouds: no change at all.
  const auto same = diff(ta, Octree(box, scene));
  CHECK(same.added.empty());
  CHECK(same.removed.empty());
}

TEST_CASE("Empty clouds and bad options") {
  OctreeOptions o;
  const Octree empty(o, Cloudf(3, 0));
  CHECK(empty.leaf_count() == 0);
  Cloudf one(3, 1);
  one << 0.1f, 0.2f, 0.3f;
  const auto d = diff(empty, Octree(o, one));
  CHECK(d.added == std::vector<std::uint32_t>{0});
  CHECK(d.removed.empty());
  o.leaf_size_m = 0;
  CHECK_THROWS_AS(Octree(o, one), ConfigError);
  o.leaf_size_m = 1e-9;
  CHECK_THROWS_AS(Octree(o, one), ConfigError);
  OctreeOptions other;
  other.leaf_size_m = 0.02;
  CHECK_THROWS_AS(diff(Octree(OctreeOptions{}, one), Octree(other, one)), AssertionError);
  DiffOptions bad;
  bad.min_points_per_leaf = 0;
  CHECK_THROWS_AS(diff(empty, empty, bad), ConfigError);
}

TEST_CASE("Long runs of points in one leaf (organised clouds) keep every index once and in order") {
  Cloudf c(3, 2000);
  for (Eigen::Index i = 0; i < c.cols(); ++i)  // runs of 700 (longer than a packed run), then singles
    c.col(i) << (i < 1400 ? float(i / 700) * 0.1f + 0.01f : 0.001f * float(i % 97)), 0.05f, 0.05f;
  c.col(300).setConstant(std::numeric_limits<float>::quiet_NaN());  // breaks a run
  OctreeOptions o;
  o.min_m.setZero();
  o.max_m.setConstant(1.0);
  o.leaf_size_m = 0.01;
  const Octree t(o, c);
  const auto ref = brute_leaves(c, o);
  REQUIRE(t.leaf_count() == ref.size());
  std::size_t total = 0;
  for (const auto& [key, pts] : ref) {
    const auto leaf = t.find_leaf(morton_encode({std::uint32_t(std::get<0>(key)), std::uint32_t(std::get<1>(key)), std::uint32_t(std::get<2>(key))}));
    REQUIRE(leaf.has_value());
    const auto got = t.leaf_points(*leaf);
    CHECK(std::vector<std::uint32_t>(got.begin(), got.end()) == pts);
    total += pts.size();
  }
  CHECK(total == 1999);
}

TEST_CASE("voxel_centroids: one centroid per occupied voxel") {
  Cloudf pts(3, 6);
  pts.col(0) << 0.001f, 0.001f, 0.001f;
  pts.col(1) << 0.003f, 0.003f, 0.003f;  // the same 1 cm voxel as point 0
  pts.col(2) << 0.5f, 0.5f, 0.5f;
  pts.col(3) << 0.504f, 0.5f, 0.5f;  // with point 2
  pts.col(4) << std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f;  // left out
  pts.col(5) << -0.3f, 0.2f, 0.1f;
  const Cloudf c = voxel_centroids(pts, 0.01);
  REQUIRE(c.cols() == 3);
  std::multiset<std::tuple<int, int, int>> got;
  for (Eigen::Index i = 0; i < c.cols(); ++i)
    got.insert({int(std::lround(c(0, i) * 1e4f)), int(std::lround(c(1, i) * 1e4f)), int(std::lround(c(2, i) * 1e4f))});
  CHECK(got == std::multiset<std::tuple<int, int, int>>{{20, 20, 20}, {5020, 5000, 5000}, {-3000, 2000, 1000}});
  // A dense random patch: no two centroids share a voxel, and every point's voxel has one.
  Rng rng(3);
  Cloudd dense(3, 5000);
  for (Eigen::Index i = 0; i < dense.cols(); ++i) dense.col(i) << rng.uniform(0.0, 0.2), rng.uniform(0.0, 0.2), 0.05;
  const Cloudd d = voxel_centroids(dense, 0.02);
  CHECK(d.cols() <= 121);  // at most 11 x 11 voxels of the bounding box
  CHECK(d.cols() >= 100);
  CHECK(voxel_centroids(Cloudf(3, 0), 0.01).cols() == 0);
  CHECK_THROWS_AS(voxel_centroids(pts, 0.0), ConfigError);
  CHECK_THROWS_AS(voxel_centroids(pts, std::numeric_limits<double>::infinity()), ConfigError);
}
