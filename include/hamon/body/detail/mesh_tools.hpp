#pragma once
// Small mesh utilities for body templates: keeping a subset of triangles and
// closing the holes left by the cut (fan caps around each boundary loop).
#include <Eigen/Core>
#include <map>
#include <unordered_map>
#include <vector>

#include "hamon/core/mesh.hpp"

namespace hamon::body::detail {

/// The triangles of `m` with keep[t] true, re-indexed to the vertices they use.
inline TriangleMeshf submesh(const TriangleMeshf& m, const std::vector<bool>& keep) {
  std::vector<std::int32_t> remap(std::size_t(m.vertex_count()), -1);
  std::vector<Eigen::Vector3i> tris;
  std::int32_t nv = 0;
  for (Eigen::Index t = 0; t < m.triangle_count(); ++t) {
    if (!keep[std::size_t(t)]) continue;
    Eigen::Vector3i tri;
    for (int k = 0; k < 3; ++k) {
      auto& r = remap[std::size_t(m.triangles(k, t))];
      if (r < 0) r = nv++;
      tri(k) = r;
    }
    tris.push_back(tri);
  }
  TriangleMeshf out;
  out.vertices.resize(3, nv);
  for (std::size_t v = 0; v < remap.size(); ++v)
    if (remap[v] >= 0) out.vertices.col(remap[v]) = m.vertices.col(Eigen::Index(v));
  out.triangles.resize(3, Eigen::Index(tris.size()));
  for (std::size_t t = 0; t < tris.size(); ++t) out.triangles.col(Eigen::Index(t)) = tris[t];
  return out;
}

/// Number of directed edges without their reverse (0 for a closed, consistently oriented mesh).
inline std::size_t boundary_edge_count(const TriangleMeshf& m) {
  std::map<std::pair<int, int>, int> e;
  for (Eigen::Index t = 0; t < m.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) ++e[{m.triangles(k, t), m.triangles((k + 1) % 3, t)}];
  std::size_t n = 0;
  for (const auto& [ab, c] : e)
    if (!e.count({ab.second, ab.first})) n += std::size_t(c);
  return n;
}

/// Closes every boundary loop with a fan around its centroid, oriented like
/// the surrounding triangles. Loops that cannot be followed (non-manifold
/// boundary vertices) are left open.
inline TriangleMeshf cap_holes(const TriangleMeshf& m) {
  std::map<std::pair<int, int>, int> e;
  for (Eigen::Index t = 0; t < m.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) ++e[{m.triangles(k, t), m.triangles((k + 1) % 3, t)}];
  // boundary edge a->b (no b->a): the cap must contain b->a
  std::unordered_multimap<int, int> next;
  for (const auto& [ab, c] : e)
    if (!e.count({ab.second, ab.first})) next.emplace(ab.second, ab.first);
  std::vector<Eigen::Vector3f> verts;
  std::vector<Eigen::Vector3i> tris;
  std::unordered_map<int, bool> used;
  for (const auto& [start, unused] : next) {
    (void)unused;
    if (used[start] || next.count(start) != 1) continue;
    std::vector<int> loop{start};
    used[start] = true;
    int cur = next.find(start)->second;
    bool ok = true;
    while (cur != start) {
      if (used[cur] || next.count(cur) != 1 || loop.size() > 100000) {
        ok = false;
        break;
      }
      used[cur] = true;
      loop.push_back(cur);
      cur = next.find(cur)->second;
    }
    if (!ok || loop.size() < 3) continue;
    Eigen::Vector3f c = Eigen::Vector3f::Zero();
    for (int v : loop) c += m.vertices.col(v);
    c /= float(loop.size());
    const int ci = int(m.vertex_count() + Eigen::Index(verts.size()));
    verts.push_back(c);
    for (std::size_t i = 0; i < loop.size(); ++i) tris.emplace_back(loop[i], loop[(i + 1) % loop.size()], ci);
  }
  TriangleMeshf out;
  out.vertices.resize(3, m.vertex_count() + Eigen::Index(verts.size()));
  out.vertices.leftCols(m.vertex_count()) = m.vertices;
  for (std::size_t i = 0; i < verts.size(); ++i) out.vertices.col(m.vertex_count() + Eigen::Index(i)) = verts[i];
  out.triangles.resize(3, m.triangle_count() + Eigen::Index(tris.size()));
  out.triangles.leftCols(m.triangle_count()) = m.triangles;
  for (std::size_t i = 0; i < tris.size(); ++i) out.triangles.col(m.triangle_count() + Eigen::Index(i)) = tris[i];
  return out;
}

}  // namespace hamon::body::detail
