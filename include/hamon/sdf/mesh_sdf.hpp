#pragma once
/// \file
/// Mesh to signed distance grid (seed 5.3.1.2, "Model representation": the
/// per-part SDFs the tracker looks up). The mesh is given in the part's frame
/// (metres); the grid covers its bounds plus `padding`.
///
/// Method, chosen so that a 10-part human builds in well under a second:
///  1. Narrow band: every triangle visits the samples of its bounding box
///     grown by `band_voxels` voxels and records the exact point-to-triangle
///     distance (Ericson's closest-point regions) when it is the smallest so
///     far. Any sample whose true distance is within the band is visited by
///     its closest triangle, so band values are exact.
///  2. Sign in the band from the angle-weighted pseudo-normal of the closest
///     feature (face, edge or vertex; Baerentzen & Aanaes 2005), after
///     welding coincident vertices so that unwelded seams still share normals.
///  3. Far field: closest surface points are propagated by 8 fast sweeps over
///     the 7 upwind neighbours (as in Bridson's makelevelset3, but carrying
///     points), each sample taking the nearest of its neighbours' closest
///     points. Errors stay far below a voxel (measured in tests/sdf).
///  4. Far-field sign by a flood fill from the grid border through non-band
///     samples: a sample reachable from outside is outside. This is what
///     makes the sign robust to slightly non-watertight meshes: a hole or
///     crack narrower than about twice the band width cannot let the fill
///     leak in, and the pseudo-normal sign is only trusted near the surface.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/mesh.hpp"
#include "hamon/sdf/sdf_grid.hpp"

namespace hamon::sdf {

/// Options of mesh_to_sdf (lengths in metres).
struct MeshSdfOptions {
  double voxel_size = 0.005;  ///< sample spacing, > 0
  double padding = 0.10;      ///< margin around the mesh bounds, >= (band_voxels + 1) * voxel_size
  int band_voxels = 3;        ///< half-width of the exact band, in voxels, >= 1
  double weld_distance = 1e-6;  ///< vertices closer than this share pseudo-normals, >= 0
  std::int64_t max_voxels = 64'000'000;  ///< refuse grids larger than this (memory guard), >= 8

  void validate() const {
    if (!(voxel_size > 0) || !std::isfinite(voxel_size))
      throw ConfigError("MeshSdfOptions.voxel_size", "a finite value > 0 m, got " + std::to_string(voxel_size));
    if (band_voxels < 1) throw ConfigError("MeshSdfOptions.band_voxels", ">= 1, got " + std::to_string(band_voxels));
    if (!(padding >= (band_voxels + 1) * voxel_size) || !std::isfinite(padding))
      throw ConfigError("MeshSdfOptions.padding", ">= (band_voxels + 1) * voxel_size = " +
                                                      std::to_string((band_voxels + 1) * voxel_size) + " m, got " +
                                                      std::to_string(padding));
    if (!(weld_distance >= 0)) throw ConfigError("MeshSdfOptions.weld_distance", ">= 0 m");
    if (max_voxels < 8) throw ConfigError("MeshSdfOptions.max_voxels", ">= 8");
  }
};

namespace detail {

/// Closest-point feature of a triangle (a, b, c): the face, a vertex or an edge.
enum class TriangleRegion : std::uint8_t { face, vertex_a, vertex_b, vertex_c, edge_ab, edge_bc, edge_ca };

/// Closest point of triangle (a, b, c) to p and its feature (Ericson,
/// Real-Time Collision Detection, 5.1.5). Exact, no square roots.
template <class V>
inline V closest_point_on_triangle(const V& p, const V& a, const V& b, const V& c, TriangleRegion& region) {
  using S = typename V::Scalar;
  const V ab = b - a, ac = c - a, ap = p - a;
  const S d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return region = TriangleRegion::vertex_a, a;
  const V bp = p - b;
  const S d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return region = TriangleRegion::vertex_b, b;
  const S vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return region = TriangleRegion::edge_ab, V(a + (d1 / (d1 - d3)) * ab);
  const V cp = p - c;
  const S d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return region = TriangleRegion::vertex_c, c;
  const S vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return region = TriangleRegion::edge_ca, V(a + (d2 / (d2 - d6)) * ac);
  const S va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return region = TriangleRegion::edge_bc, V(b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b));
  const S denom = S(1) / (va + vb + vc);
  region = TriangleRegion::face;
  return a + ab * (vb * denom) + ac * (vc * denom);
}

template <class S>
struct PreparedTriangle {
  using V = Eigen::Matrix<S, 3, 1>;
  V a = V::Zero(), b = V::Zero(), c = V::Zero(), normal = V::Zero();
  std::array<V, 3> vertex_normal = {V::Zero(), V::Zero(), V::Zero()};  // pseudo-normals of a, b, c
  std::array<V, 3> edge_normal = {V::Zero(), V::Zero(), V::Zero()};    // pseudo-normals of ab, bc, ca
  [[nodiscard]] const V& pseudo_normal(TriangleRegion r) const {
    switch (r) {
      case TriangleRegion::face: return normal;
      case TriangleRegion::vertex_a: return vertex_normal[0];
      case TriangleRegion::vertex_b: return vertex_normal[1];
      case TriangleRegion::vertex_c: return vertex_normal[2];
      case TriangleRegion::edge_ab: return edge_normal[0];
      case TriangleRegion::edge_bc: return edge_normal[1];
      case TriangleRegion::edge_ca: return edge_normal[2];
    }
    return normal;
  }
};

/// Welds vertices, computes face, edge and angle-weighted vertex pseudo-normals.
/// Degenerate (zero-area) triangles are dropped: they have no normal and
/// their edges belong to neighbours.
template <class S, class MS>
std::vector<PreparedTriangle<S>> prepare_triangles(const TriangleMesh<MS>& mesh, double weld) {
  using V = Eigen::Matrix<S, 3, 1>;
  const Eigen::Index nv = mesh.vertex_count();
  std::vector<int> canon(static_cast<std::size_t>(nv));
  {
    std::map<std::array<std::int64_t, 3>, int> seen;
    const double q = weld > 0 ? 1.0 / weld : 0.0;
    for (Eigen::Index i = 0; i < nv; ++i) {
      if (q == 0) {
        canon[std::size_t(i)] = int(i);
        continue;
      }
      const std::array<std::int64_t, 3> key = {std::llround(double(mesh.vertices(0, i)) * q),
                                               std::llround(double(mesh.vertices(1, i)) * q),
                                               std::llround(double(mesh.vertices(2, i)) * q)};
      canon[std::size_t(i)] = seen.emplace(key, int(i)).first->second;
    }
  }
  std::vector<PreparedTriangle<S>> tris;
  tris.reserve(std::size_t(mesh.triangle_count()));
  std::vector<std::array<int, 3>> ids;
  std::vector<V> vnormal(std::size_t(nv), V::Zero());
  std::unordered_map<std::uint64_t, V> enormal;
  auto edge_key = [](int u, int w) {
    if (u > w) std::swap(u, w);
    return (std::uint64_t(std::uint32_t(u)) << 32) | std::uint32_t(w);
  };
  for (Eigen::Index t = 0; t < mesh.triangle_count(); ++t) {
    const std::array<int, 3> id = {canon[std::size_t(mesh.triangles(0, t))], canon[std::size_t(mesh.triangles(1, t))],
                                   canon[std::size_t(mesh.triangles(2, t))]};
    PreparedTriangle<S> pt{};
    pt.a = mesh.vertices.col(id[0]).template cast<S>();
    pt.b = mesh.vertices.col(id[1]).template cast<S>();
    pt.c = mesh.vertices.col(id[2]).template cast<S>();
    const Eigen::Vector3d n = (pt.b - pt.a).template cast<double>().cross((pt.c - pt.a).template cast<double>());
    const double len = n.norm();
    if (!(len > 1e-20) || id[0] == id[1] || id[1] == id[2] || id[0] == id[2]) continue;
    pt.normal = (n / len).cast<S>();
    const V p[3] = {pt.a, pt.b, pt.c};
    for (int k = 0; k < 3; ++k) {
      const V e1 = (p[(k + 1) % 3] - p[k]).normalized(), e2 = (p[(k + 2) % 3] - p[k]).normalized();
      const S angle = std::acos(std::clamp(e1.dot(e2), S(-1), S(1)));
      vnormal[std::size_t(id[std::size_t(k)])] += angle * pt.normal;
      // try_emplace with an explicit zero: a default-constructed Eigen vector is uninitialised.
      enormal.try_emplace(edge_key(id[std::size_t(k)], id[std::size_t((k + 1) % 3)]), V::Zero()).first->second += pt.normal;
    }
    tris.push_back(pt);
    ids.push_back(id);
  }
  for (std::size_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      tris[t].vertex_normal[std::size_t(k)] = vnormal[std::size_t(ids[t][std::size_t(k)])];
      tris[t].edge_normal[std::size_t(k)] = enormal.at(edge_key(ids[t][std::size_t(k)], ids[t][std::size_t((k + 1) % 3)]));
    }
  return tris;
}

}  // namespace detail

/// Builds the signed distance grid of `mesh` (part frame, metres; outward
/// triangle orientation gives negative inside). Throws InputError for an
/// empty mesh, bad indices, non-finite vertices or a grid above max_voxels;
/// ConfigError for bad options.
template <class Scalar = float, class MeshScalar>
SdfGrid<Scalar> mesh_to_sdf(const TriangleMesh<MeshScalar>& mesh, const MeshSdfOptions& options = {}) {
  using V = Eigen::Matrix<Scalar, 3, 1>;
  options.validate();
  if (mesh.empty()) throw InputError("mesh_to_sdf: the mesh has no triangles");
  if (!mesh.vertices.allFinite()) throw InputError("mesh_to_sdf: the mesh has non-finite vertices");
  for (Eigen::Index t = 0; t < mesh.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k)
      if (mesh.triangles(k, t) < 0 || mesh.triangles(k, t) >= mesh.vertex_count())
        throw InputError("mesh_to_sdf: triangle " + std::to_string(t) + " names vertex " +
                         std::to_string(mesh.triangles(k, t)) + " of " + std::to_string(mesh.vertex_count()));

  const auto tris = detail::prepare_triangles<Scalar>(mesh, options.weld_distance);
  if (tris.empty()) throw InputError("mesh_to_sdf: every triangle is degenerate");

  const double h = options.voxel_size;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& t : tris)
    for (const V* p : {&t.a, &t.b, &t.c}) {
      lo = lo.cwiseMin(p->template cast<double>());
      hi = hi.cwiseMax(p->template cast<double>());
    }
  const Eigen::Vector3d extent = (hi - lo).array() + 2 * options.padding;
  Eigen::Vector3i dims;
  for (int a = 0; a < 3; ++a) dims[a] = int(std::ceil(extent[a] / h)) + 1;
  const std::int64_t count = std::int64_t(dims.x()) * dims.y() * dims.z();
  if (count > options.max_voxels)
    throw InputError("mesh_to_sdf: the mesh bounds need " + std::to_string(count) + " voxels, more than max_voxels = " +
                     std::to_string(options.max_voxels));
  // Centre the sample box on the mesh bounds.
  const Eigen::Vector3d origin_d = 0.5 * (lo + hi) - 0.5 * h * (dims - Eigen::Vector3i::Ones()).cast<double>();
  const V origin = origin_d.cast<Scalar>();
  const Scalar hs = Scalar(h);
  const int nx = dims.x(), ny = dims.y(), nz = dims.z();
  const std::ptrdiff_t sy = nx, sz = std::ptrdiff_t(nx) * ny;
  const std::size_t n = std::size_t(count);

  constexpr Scalar inf = std::numeric_limits<Scalar>::infinity();
  std::vector<Scalar> dist2(n, inf);
  std::vector<std::int32_t> closest(n, -1);  // triangle index after step 1

  // 1. Exact distances in the band around every triangle.
  const Scalar band = Scalar(options.band_voxels) * hs;
  for (std::size_t ti = 0; ti < tris.size(); ++ti) {
    const auto& t = tris[ti];
    const V tlo = t.a.cwiseMin(t.b).cwiseMin(t.c).array() - band;
    const V thi = t.a.cwiseMax(t.b).cwiseMax(t.c).array() + band;
    Eigen::Vector3i i0, i1;
    for (int a = 0; a < 3; ++a) {
      i0[a] = std::max(0, int(std::ceil((tlo[a] - origin[a]) / hs)));
      i1[a] = std::min(dims[a] - 1, int(std::floor((thi[a] - origin[a]) / hs)));
    }
    detail::TriangleRegion region;
    for (int k = i0.z(); k <= i1.z(); ++k)
      for (int j = i0.y(); j <= i1.y(); ++j) {
        const std::ptrdiff_t row = j * sy + k * sz;
        V p(origin.x() + hs * Scalar(i0.x()), origin.y() + hs * Scalar(j), origin.z() + hs * Scalar(k));
        for (int i = i0.x(); i <= i1.x(); ++i, p.x() += hs) {
          Scalar& best = dist2[std::size_t(row + i)];
          const Scalar plane = (p - t.a).dot(t.normal);
          if (plane * plane >= best) continue;  // the plane is already farther than the best triangle
          const V c = detail::closest_point_on_triangle(p, t.a, t.b, t.c, region);
          const Scalar d2 = (p - c).squaredNorm();
          if (d2 < best) {
            best = d2;
            closest[std::size_t(row + i)] = std::int32_t(ti);
          }
        }
      }
  }

  // 2. Closest points and pseudo-normal signs where a triangle was recorded.
  std::vector<V> cp(n);
  std::vector<std::int8_t> sign(n, 0);  // +1 / -1 in the band, 0 elsewhere
  const Scalar band2 = band * band;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::size_t v = std::size_t(i + j * sy + k * sz);
        if (closest[v] < 0) continue;
        const auto& t = tris[std::size_t(closest[v])];
        const V p = origin + hs * V(Scalar(i), Scalar(j), Scalar(k));
        detail::TriangleRegion region;
        cp[v] = detail::closest_point_on_triangle(p, t.a, t.b, t.c, region);
        if (dist2[v] <= band2) sign[v] = (p - cp[v]).dot(t.pseudo_normal(region)) >= 0 ? 1 : -1;
      }

  // 3. Far field: propagate closest points by 8 sweeps.
  for (int dz : {1, -1})
    for (int dy : {1, -1})
      for (int dx : {1, -1}) {
        const int k0 = dz > 0 ? 0 : nz - 1, j0 = dy > 0 ? 0 : ny - 1, i0 = dx > 0 ? 0 : nx - 1;
        for (int k = k0; k >= 0 && k < nz; k += dz) {
          const bool zk = (k - dz) >= 0 && (k - dz) < nz;
          for (int j = j0; j >= 0 && j < ny; j += dy) {
            const bool yj = (j - dy) >= 0 && (j - dy) < ny;
            for (int i = i0; i >= 0 && i < nx; i += dx) {
              const std::ptrdiff_t v = i + j * sy + k * sz;
              if (sign[std::size_t(v)] != 0) continue;  // band values are exact
              const bool xi = (i - dx) >= 0 && (i - dx) < nx;
              const V p = origin + hs * V(Scalar(i), Scalar(j), Scalar(k));
              Scalar best = dist2[std::size_t(v)];
              std::ptrdiff_t from = -1;
              auto check = [&](bool ok, std::ptrdiff_t u) {
                if (!ok || closest[std::size_t(u)] < 0) return;
                const Scalar d2 = (p - cp[std::size_t(u)]).squaredNorm();
                if (d2 < best) {
                  best = d2;
                  from = u;
                }
              };
              const std::ptrdiff_t ox = dx, oy = dy * sy, oz = dz * sz;
              check(xi, v - ox);
              check(yj, v - oy);
              check(zk, v - oz);
              check(xi && yj, v - ox - oy);
              check(xi && zk, v - ox - oz);
              check(yj && zk, v - oy - oz);
              check(xi && yj && zk, v - ox - oy - oz);
              if (from >= 0) {
                dist2[std::size_t(v)] = best;
                cp[std::size_t(v)] = cp[std::size_t(from)];
                closest[std::size_t(v)] = closest[std::size_t(from)];
              }
            }
          }
        }
      }

  // 4. Far-field sign: flood fill from the border through non-band samples.
  std::vector<std::int32_t> queue;
  queue.reserve(n / 4);
  auto seed = [&](std::ptrdiff_t v) {
    if (sign[std::size_t(v)] == 0) {
      sign[std::size_t(v)] = 2;  // reached from outside
      queue.push_back(std::int32_t(v));
    }
  };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if (i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1) seed(i + j * sy + k * sz);
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const std::ptrdiff_t v = queue[q];
    const int k = int(v / sz), j = int((v % sz) / sy), i = int(v % sy);
    if (i > 0) seed(v - 1);
    if (i + 1 < nx) seed(v + 1);
    if (j > 0) seed(v - sy);
    if (j + 1 < ny) seed(v + sy);
    if (k > 0) seed(v - sz);
    if (k + 1 < nz) seed(v + sz);
  }

  std::vector<Scalar> values(n);
  for (std::size_t v = 0; v < n; ++v) {
    const Scalar d = std::sqrt(dist2[v]);  // finite: the sweeps reach every sample from the band
    values[v] = (sign[v] == 1 || sign[v] == 2) ? d : -d;
  }
  return SdfGrid<Scalar>(dims, origin, hs, std::move(values));
}

}  // namespace hamon::sdf
