#pragma once
// Surface nets: a closed triangle mesh of the zero level set of an implicit
// function sampled on a regular grid (one vertex per sign-changing cell, one
// quad per sign-changing grid edge). Every grid edge crossing gives exactly
// one quad shared by its four cells, so the mesh is closed when the function
// is positive on the grid boundary.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "hamon/core/mesh.hpp"

namespace hamon::body::detail {

/// f(p) < 0 inside. lo/hi bound the shape (f > 0 outside them), h is the cell size (metres).
template <class F>
TriangleMeshf surface_nets(const F& f, Eigen::Vector3f lo, Eigen::Vector3f hi, float h) {
  lo.array() -= 2 * h;
  hi.array() += 2 * h;
  const Eigen::Vector3i n = ((hi - lo) / h).array().ceil().cast<int>();  // cells per axis
  const int nx = n.x() + 1, ny = n.y() + 1, nz = n.z() + 1;             // grid points per axis
  auto gid = [&](int i, int j, int k) { return (std::size_t(k) * std::size_t(ny) + std::size_t(j)) * std::size_t(nx) + std::size_t(i); };
  auto gpos = [&](int i, int j, int k) { return Eigen::Vector3f(lo + h * Eigen::Vector3f(float(i), float(j), float(k))); };
  std::vector<float> val(std::size_t(nx) * std::size_t(ny) * std::size_t(nz));
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        float v = f(gpos(i, j, k));
        if (v == 0) v = 1e-7f;  // no exact zeros: every edge is either crossed or not
        val[gid(i, j, k)] = v;
      }
  // cell (i,j,k) spans grid points i..i+1 etc.; cells indexed like grid points
  std::vector<std::int32_t> cell_vertex(val.size(), -1);
  std::vector<Eigen::Vector3f> verts;
  static constexpr int corner[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  static constexpr int edge[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3}, {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        float c[8];
        int inside = 0;
        for (int q = 0; q < 8; ++q) {
          c[q] = val[gid(i + corner[q][0], j + corner[q][1], k + corner[q][2])];
          inside += c[q] < 0;
        }
        if (inside == 0 || inside == 8) continue;
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        int cnt = 0;
        for (const auto& e : edge) {
          const float a = c[e[0]], b = c[e[1]];
          if ((a < 0) == (b < 0)) continue;
          const float t = a / (a - b);
          const Eigen::Vector3f pa{static_cast<float>(corner[e[0]][0]), static_cast<float>(corner[e[0]][1]), static_cast<float>(corner[e[0]][2])};
          const Eigen::Vector3f pb{static_cast<float>(corner[e[1]][0]), static_cast<float>(corner[e[1]][1]), static_cast<float>(corner[e[1]][2])};
          sum += pa + t * (pb - pa);
          ++cnt;
        }
        Eigen::Vector3f p = gpos(i, j, k) + h * sum / float(cnt);
        // one Newton step onto the surface (numeric gradient), kept inside the cell
        const float e = 0.25f * h;
        const float v0 = f(p);
        const Eigen::Vector3f g((f(p + Eigen::Vector3f(e, 0, 0)) - f(p - Eigen::Vector3f(e, 0, 0))) / (2 * e),
                                (f(p + Eigen::Vector3f(0, e, 0)) - f(p - Eigen::Vector3f(0, e, 0))) / (2 * e),
                                (f(p + Eigen::Vector3f(0, 0, e)) - f(p - Eigen::Vector3f(0, 0, e))) / (2 * e));
        if (g.squaredNorm() > 1e-6f) {
          const Eigen::Vector3f q = p - v0 * g / g.squaredNorm();
          const Eigen::Vector3f cmin = gpos(i, j, k), cmax = gpos(i + 1, j + 1, k + 1);
          if ((q.array() >= cmin.array()).all() && (q.array() <= cmax.array()).all()) p = q;
        }
        cell_vertex[gid(i, j, k)] = std::int32_t(verts.size());
        verts.push_back(p);
      }
  std::vector<Eigen::Vector3i> tris;
  auto emit = [&](std::int32_t a, std::int32_t b, std::int32_t c, std::int32_t d) {
    // split along the shorter diagonal
    if ((verts[std::size_t(a)] - verts[std::size_t(c)]).squaredNorm() <=
        (verts[std::size_t(b)] - verts[std::size_t(d)]).squaredNorm()) {
      tris.emplace_back(a, b, c);
      tris.emplace_back(a, c, d);
    } else {
      tris.emplace_back(a, b, d);
      tris.emplace_back(b, c, d);
    }
  };
  for (int k = 1; k + 1 < nz; ++k)
    for (int j = 1; j + 1 < ny; ++j)
      for (int i = 1; i + 1 < nx; ++i) {
        const float v0 = val[gid(i, j, k)];
        const int p[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) {
          int q[3] = {i, j, k};
          ++q[a];
          const float v1 = val[gid(q[0], q[1], q[2])];
          if ((v0 < 0) == (v1 < 0)) continue;
          // the four cells around the edge, counter-clockwise about +axis a
          const int b = (a + 1) % 3, c = (a + 2) % 3;
          static constexpr int ring[4][2] = {{-1, -1}, {0, -1}, {0, 0}, {-1, 0}};
          std::int32_t cv[4];
          for (int r = 0; r < 4; ++r) {
            int s[3] = {p[0], p[1], p[2]};
            s[b] += ring[r][0];
            s[c] += ring[r][1];
            cv[r] = cell_vertex[gid(s[0], s[1], s[2])];
          }
          // inside at the start: the outward normal is +a, as the ring's
          if (v0 < 0) emit(cv[0], cv[1], cv[2], cv[3]);
          else emit(cv[3], cv[2], cv[1], cv[0]);
        }
      }
  TriangleMeshf m;
  m.vertices.resize(3, Eigen::Index(verts.size()));
  for (std::size_t v = 0; v < verts.size(); ++v) m.vertices.col(Eigen::Index(v)) = verts[v];
  m.triangles.resize(3, Eigen::Index(tris.size()));
  for (std::size_t t = 0; t < tris.size(); ++t) m.triangles.col(Eigen::Index(t)) = tris[t];
  return m;
}

}  // namespace hamon::body::detail
