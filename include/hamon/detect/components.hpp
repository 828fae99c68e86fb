#pragma once
/// \file
/// Connected components over image pixels with a caller-defined link
/// predicate (union-find, 4-connectivity), the building block of the
/// background removals and the graph segmentation of seed 3.2-3.4.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"

namespace hamon::detect {

/// Disjoint sets with path halving and union by size.
class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n), size_(n, 1) { std::iota(parent_.begin(), parent_.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  bool unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
    return true;
  }
  [[nodiscard]] std::uint32_t size_of(std::uint32_t x) { return size_[find(x)]; }

 private:
  std::vector<std::uint32_t> parent_, size_;
};

/// One component: its label, pixel count and bounding box (inclusive).
struct Component {
  std::int32_t label = 0;
  std::int32_t area = 0;
  int u_min = 0, v_min = 0, u_max = -1, v_max = -1;
};

/// A label image (0 = no component) and the components, largest first.
struct Components {
  Image<std::int32_t> labels;
  std::vector<Component> list;
};

namespace detail {
/// Adds pixel (u, v) to the component whose label `lab` holds, creating it
/// (and setting `lab`) when `lab` is 0.
inline void add_pixel(Components& out, std::int32_t& lab, int u, int v) {
  if (lab == 0) {
    out.list.push_back({std::int32_t(out.list.size() + 1), 0, u, v, u, v});
    lab = out.list.back().label;
  }
  auto& c = out.list[std::size_t(lab - 1)];
  ++c.area;
  c.u_min = std::min(c.u_min, u);
  c.u_max = std::max(c.u_max, u);
  c.v_min = std::min(c.v_min, v);
  c.v_max = std::max(c.v_max, v);
  out.labels(u, v) = lab;
}

/// Sorts components largest first and relabels them 1..K in that order.
inline void sort_largest_first(Components& out) {
  std::vector<std::int32_t> order(out.list.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return out.list[std::size_t(a)].area > out.list[std::size_t(b)].area; });
  std::vector<std::int32_t> remap(out.list.size() + 1, 0);
  std::vector<Component> sorted;
  for (std::size_t k = 0; k < order.size(); ++k) {
    remap[std::size_t(out.list[std::size_t(order[k])].label)] = std::int32_t(k + 1);
    sorted.push_back(out.list[std::size_t(order[k])]);
    sorted.back().label = std::int32_t(k + 1);
  }
  for (auto& l : out.labels.pixels()) l = remap[std::size_t(l)];
  out.list = std::move(sorted);
}
}  // namespace detail

/// Labels the pixels where `member(u, v)` holds; 4-neighbours join when
/// `linked(u0, v0, u1, v1)` holds. Components smaller than `min_area` are dropped.
template <class Member, class Linked>
Components label_components(int width, int height, Member&& member, Linked&& linked, int min_area = 1) {
  const std::size_t n = std::size_t(width) * std::size_t(height);
  UnionFind uf(n);
  std::vector<std::uint8_t> in(n, 0);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) in[std::size_t(v) * width + u] = member(u, v) ? 1 : 0;
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const std::size_t i = std::size_t(v) * width + u;
      if (!in[i]) continue;
      if (u + 1 < width && in[i + 1] && linked(u, v, u + 1, v)) uf.unite(std::uint32_t(i), std::uint32_t(i + 1));
      if (v + 1 < height && in[i + width] && linked(u, v, u, v + 1))
        uf.unite(std::uint32_t(i), std::uint32_t(i + width));
    }
  Components out;
  out.labels = Image<std::int32_t>(width, height, 0);
  std::vector<std::int32_t> root_label(n, 0);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const std::size_t i = std::size_t(v) * width + u;
      if (!in[i]) continue;
      const auto r = uf.find(std::uint32_t(i));
      if (int(uf.size_of(r)) < min_area) continue;
      detail::add_pixel(out, root_label[r], u, v);
    }
  detail::sort_largest_first(out);
  return out;
}

/// The mask of one component's pixels (255 inside).
inline Mask component_mask(const Components& c, std::int32_t label) {
  Mask m(c.labels.width(), c.labels.height(), 0);
  for (std::size_t i = 0; i < m.size(); ++i) m.pixels()[i] = c.labels.pixels()[i] == label ? 255 : 0;
  return m;
}

/// "Bridges" (seed 3.4): joins components whose closest pair of pixels
/// within `max_gap_px` along a row or a column (1 = 4-adjacent) is nearer
/// than `max_m` in 3D (`point(u, v)` gives a pixel's camera-frame point).
/// Self-occlusion splits a body at depth jumps (an arm before the torso, a
/// bent torso before the thighs); bridges put it back together. Returns the
/// merged components, relabelled largest first.
template <class PointAt>
Components bridge_components(const Components& in, PointAt&& point, float max_m, int max_gap_px = 1) {
  const int W = in.labels.width(), H = in.labels.height();
  UnionFind uf(in.list.size() + 1);
  const float max2 = max_m * max_m;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const int la = in.labels(u, v);
      if (la == 0) continue;
      for (int k = 1; k <= max_gap_px; ++k) {
        for (int dir = 0; dir < 2; ++dir) {
          const int uu = dir == 0 ? u + k : u, vv = dir == 0 ? v : v + k;
          if (uu >= W || vv >= H) continue;
          const int lb = in.labels(uu, vv);
          if (lb == 0 || lb == la) continue;
          if (uf.find(std::uint32_t(la)) == uf.find(std::uint32_t(lb))) continue;
          if ((point(u, v) - point(uu, vv)).squaredNorm() < max2) uf.unite(std::uint32_t(la), std::uint32_t(lb));
        }
      }
    }
  // Relabel by merged root, recompute the statistics, largest first.
  Components out;
  out.labels = Image<std::int32_t>(W, H, 0);
  std::vector<std::int32_t> root_label(in.list.size() + 1, 0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const int l = in.labels(u, v);
      if (l == 0) continue;
      detail::add_pixel(out, root_label[uf.find(std::uint32_t(l))], u, v);
    }
  detail::sort_largest_first(out);
  return out;
}

/// Depth-continuity link of two neighbouring depth readings (millimetres):
/// the jump must be below `a_m + b_per_m * z^2` (the Kinect's noise grows with z^2).
struct DepthContinuity {
  float a_m = 0.03f;
  float b_per_m = 0.01f;
  [[nodiscard]] bool operator()(std::uint16_t d0, std::uint16_t d1) const {
    if (!d0 || !d1) return false;
    const float z = 0.001f * float(std::min(d0, d1));
    return 0.001f * std::abs(float(d0) - float(d1)) < a_m + b_per_m * z * z;
  }
};

/// Foreground blobs of a depth image: components of `member` pixels linked
/// by `link(d0, d1)` on their depths, bridged (bridge_components) and then
/// filtered by `min_px`. Parts of fewer than 8 pixels are noise and go first.
template <class Member, class Link>
Components depth_blobs(DepthViewMm depth_mm, const Intrinsics& K, Member&& member, Link&& link, float bridge_m,
                       int bridge_gap_px, int min_px) {
  const int W = depth_mm.width(), H = depth_mm.height();
  auto parts = label_components(
      W, H, std::forward<Member>(member),
      [&](int ua, int va, int ub, int vb) { return link(depth_mm(ua, va), depth_mm(ub, vb)); }, 8);
  auto point = [&](int u, int v) { return K.back_project<float>(float(u), float(v), 0.001f * depth_mm(u, v)); };
  Components merged = bridge_m > 0 ? bridge_components(parts, point, bridge_m, bridge_gap_px) : std::move(parts);
  // Drop the small ones (the list is sorted, so a suffix).
  while (!merged.list.empty() && merged.list.back().area < min_px) {
    const auto l = merged.list.back().label;
    for (auto& x : merged.labels.pixels())
      if (x == l) x = 0;
    merged.list.pop_back();
  }
  return merged;
}

/// Joins components whose top-down footprints (cells of `cell_m`) come
/// within `reach_cells` cells of each other (`ground_xy(u, v)` gives a
/// pixel's horizontal ground-frame position in metres). A body bent towards
/// the camera comes apart at the depth jumps between the hanging head, the
/// shoulders and the legs behind, too far for a bridge, but its pieces stand
/// on one footprint. Returns the merged components, largest first.
template <class GroundXY>
Components merge_stacked(const Components& in, GroundXY&& ground_xy, float cell_m, int reach_cells = 0) {
  const std::size_t n = in.list.size();
  if (n < 2 || !(cell_m > 0)) return in;
  // Label -> index in `list`.
  std::int32_t max_label = 0;
  for (const auto& c : in.list) max_label = std::max(max_label, c.label);
  std::vector<std::int32_t> index(std::size_t(max_label) + 1, -1);
  for (std::size_t i = 0; i < n; ++i) index[std::size_t(in.list[i].label)] = std::int32_t(i);
  // Footprint cells of each component, as sorted keys.
  std::vector<std::vector<std::int64_t>> cells(n);
  for (int v = 0; v < in.labels.height(); ++v)
    for (int u = 0; u < in.labels.width(); ++u) {
      const std::int32_t l = in.labels(u, v);
      if (l <= 0 || l > max_label || index[std::size_t(l)] < 0) continue;
      const auto xy = ground_xy(u, v);
      const auto cx = std::int64_t(std::floor(xy.x() / cell_m)), cy = std::int64_t(std::floor(xy.y() / cell_m));
      cells[std::size_t(index[std::size_t(l)])].push_back((cx << 32) ^ (cy & 0xffffffff));  // as key() below
    }
  auto key = [](std::int64_t cx, std::int64_t cy) { return (cx << 32) ^ (cy & 0xffffffff); };
  for (auto& c : cells) {
    std::sort(c.begin(), c.end());
    c.erase(std::unique(c.begin(), c.end()), c.end());
  }
  // Dilated footprints (the reach), compared with the others' plain ones.
  std::vector<std::vector<std::int64_t>> grown(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (reach_cells <= 0) {
      grown[i] = cells[i];
      continue;
    }
    for (const auto k : cells[i]) {
      const std::int64_t cx = k >> 32, cy = std::int32_t(k & 0xffffffff);
      for (int dy = -reach_cells; dy <= reach_cells; ++dy)
        for (int dx = -reach_cells; dx <= reach_cells; ++dx) grown[i].push_back(key(cx + dx, cy + dy));
    }
    std::sort(grown[i].begin(), grown[i].end());
    grown[i].erase(std::unique(grown[i].begin(), grown[i].end()), grown[i].end());
  }
  UnionFind uf(n);
  bool any = false;
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      // Sorted-set intersection test.
      auto i = grown[a].begin(), j = cells[b].begin();
      while (i != grown[a].end() && j != cells[b].end()) {
        if (*i == *j) {
          any |= uf.unite(std::uint32_t(a), std::uint32_t(b));
          break;
        }
        if (*i < *j) ++i;
        else ++j;
      }
    }
  if (!any) return in;
  Components out;
  out.labels = Image<std::int32_t>(in.labels.width(), in.labels.height(), 0);
  std::vector<std::int32_t> new_label(n, 0);
  for (int v = 0; v < in.labels.height(); ++v)
    for (int u = 0; u < in.labels.width(); ++u) {
      const std::int32_t l = in.labels(u, v);
      if (l <= 0 || l > max_label || index[std::size_t(l)] < 0) continue;
      const std::uint32_t root = uf.find(std::uint32_t(index[std::size_t(l)]));
      std::int32_t& nl = new_label[root];
      detail::add_pixel(out, nl, u, v);
    }
  detail::sort_largest_first(out);
  return out;
}

}  // namespace hamon::detect
