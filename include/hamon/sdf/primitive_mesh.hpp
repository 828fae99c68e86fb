#pragma once
/// \file
/// Closed triangle meshes of simple solids (metres), outward-oriented: test
/// and benchmark geometry for SDF construction and stand-ins for body parts
/// (seed 5.3.1.2, "Model representation": one SDF per rigid part).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include "hamon/core/assert.hpp"
#include "hamon/core/mesh.hpp"

namespace hamon::sdf {

namespace detail {

/// Flips triangles of a star-shaped mesh (about its vertex centroid) to face outward.
template <class Scalar>
void orient_outward_star(TriangleMesh<Scalar>& m) {
  const Eigen::Matrix<Scalar, 3, 1> c = m.vertices.rowwise().mean();
  for (Eigen::Index t = 0; t < m.triangles.cols(); ++t) {
    const auto a = m.vertices.col(m.triangles(0, t)), b = m.vertices.col(m.triangles(1, t)),
               d = m.vertices.col(m.triangles(2, t));
    const Eigen::Matrix<Scalar, 3, 1> n = (b - a).cross(d - a);
    if (n.dot((a + b + d) / Scalar(3) - c) < 0) std::swap(m.triangles(1, t), m.triangles(2, t));
  }
}

template <class Scalar>
TriangleMesh<Scalar> from_lists(const std::vector<Eigen::Matrix<Scalar, 3, 1>>& v,
                                const std::vector<Eigen::Vector3i>& t) {
  TriangleMesh<Scalar> m;
  m.vertices.resize(3, Eigen::Index(v.size()));
  m.triangles.resize(3, Eigen::Index(t.size()));
  for (std::size_t i = 0; i < v.size(); ++i) m.vertices.col(Eigen::Index(i)) = v[i];
  for (std::size_t i = 0; i < t.size(); ++i) m.triangles.col(Eigen::Index(i)) = t[i].cast<std::int32_t>();
  return m;
}

}  // namespace detail

/// An icosphere of `radius` (m) centred at the origin: 20 * 4^subdivisions triangles.
template <class Scalar = float>
TriangleMesh<Scalar> make_sphere_mesh(Scalar radius, int subdivisions = 3) {
  HAMON_ASSERT(radius > 0 && subdivisions >= 0 && subdivisions <= 7, "sphere radius " << radius << ", subdivisions " << subdivisions);
  using V = Eigen::Matrix<Scalar, 3, 1>;
  const Scalar p = (Scalar(1) + std::sqrt(Scalar(5))) / Scalar(2);
  std::vector<V> v = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0}, {0, -1, p}, {0, 1, p},
                      {0, -1, -p}, {0, 1, -p}, {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
  for (auto& x : v) x.normalize();
  std::vector<Eigen::Vector3i> t = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      if (auto it = mid.find(key); it != mid.end()) return it->second;
      v.push_back((v[std::size_t(a)] + v[std::size_t(b)]).normalized());
      return mid[key] = int(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    next.reserve(t.size() * 4);
    for (const auto& f : t) {
      const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      next.push_back({f[0], a, c});
      next.push_back({f[1], b, a});
      next.push_back({f[2], c, b});
      next.push_back({a, b, c});
    }
    t.swap(next);
  }
  for (auto& x : v) x *= radius;
  auto m = detail::from_lists(v, t);
  detail::orient_outward_star(m);
  return m;
}

/// An axis-aligned box centred at the origin with half extents `half` (m):
/// each face split into `divisions` x `divisions` quads (2 triangles each).
template <class Scalar = float>
TriangleMesh<Scalar> make_box_mesh(const Eigen::Matrix<Scalar, 3, 1>& half, int divisions = 1) {
  HAMON_ASSERT((half.array() > 0).all() && divisions >= 1, "box half extents must be > 0, divisions >= 1");
  using V = Eigen::Matrix<Scalar, 3, 1>;
  std::vector<V> v;
  std::vector<Eigen::Vector3i> t;
  std::map<std::tuple<int, int, int>, int> index;  // shared vertices along face seams: a closed mesh
  const int n = divisions;
  auto vertex = [&](int i, int j, int k) {  // integer lattice coordinates in [0, n]
    const auto key = std::make_tuple(i, j, k);
    if (auto it = index.find(key); it != index.end()) return it->second;
    v.push_back(V(half.x() * (Scalar(2 * i) / Scalar(n) - 1), half.y() * (Scalar(2 * j) / Scalar(n) - 1),
                  half.z() * (Scalar(2 * k) / Scalar(n) - 1)));
    return index[key] = int(v.size()) - 1;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side <= 1; ++side)
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
          auto lattice = [&](int da, int db) {
            int c[3];
            c[axis] = side * n;
            c[(axis + 1) % 3] = a + da;
            c[(axis + 2) % 3] = b + db;
            return vertex(c[0], c[1], c[2]);
          };
          const int q0 = lattice(0, 0), q1 = lattice(1, 0), q2 = lattice(1, 1), q3 = lattice(0, 1);
          t.push_back({q0, q1, q2});
          t.push_back({q0, q2, q3});
        }
  auto m = detail::from_lists(v, t);
  detail::orient_outward_star(m);
  return m;
}

/// A capsule along z centred at the origin: a cylinder of `radius` between
/// z = -half_length and +half_length (m), closed by hemispheres.
/// Triangles: 2 * segments * (2 * hemisphere_rings + cylinder_rows - 1).
template <class Scalar = float>
TriangleMesh<Scalar> make_capsule_mesh(Scalar radius, Scalar half_length, int segments = 32,
                                       int hemisphere_rings = 8, int cylinder_rows = 8) {
  HAMON_ASSERT(radius > 0 && half_length >= 0 && segments >= 3 && hemisphere_rings >= 1 && cylinder_rows >= 1,
               "capsule radius " << radius << ", half_length " << half_length);
  using V = Eigen::Matrix<Scalar, 3, 1>;
  std::vector<V> v;
  std::vector<Eigen::Vector3i> t;
  // Rings from bottom pole to top pole: (z, ring radius).
  std::vector<std::pair<Scalar, Scalar>> rings;
  const Scalar half_pi = Scalar(M_PI / 2);
  for (int i = 1; i <= hemisphere_rings; ++i) {  // bottom hemisphere, excluding the pole
    const Scalar a = -half_pi + half_pi * Scalar(i) / Scalar(hemisphere_rings);
    rings.push_back({-half_length + radius * std::sin(a), radius * std::cos(a)});
  }
  for (int i = 1; i <= cylinder_rows; ++i)
    rings.push_back({-half_length + Scalar(2) * half_length * Scalar(i) / Scalar(cylinder_rows), radius});
  for (int i = 1; i < hemisphere_rings; ++i) {
    const Scalar a = half_pi * Scalar(i) / Scalar(hemisphere_rings);
    rings.push_back({half_length + radius * std::sin(a), radius * std::cos(a)});
  }
  v.push_back(V(0, 0, -half_length - radius));
  for (const auto& [z, r] : rings)
    for (int s = 0; s < segments; ++s) {
      const Scalar phi = Scalar(2 * M_PI) * Scalar(s) / Scalar(segments);
      v.push_back(V(r * std::cos(phi), r * std::sin(phi), z));
    }
  v.push_back(V(0, 0, half_length + radius));
  const int nr = int(rings.size()), top = int(v.size()) - 1;
  auto at = [&](int ring, int s) { return 1 + ring * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) t.push_back({0, at(0, s + 1), at(0, s)});
  for (int r = 0; r + 1 < nr; ++r)
    for (int s = 0; s < segments; ++s) {
      t.push_back({at(r, s), at(r, s + 1), at(r + 1, s + 1)});
      t.push_back({at(r, s), at(r + 1, s + 1), at(r + 1, s)});
    }
  for (int s = 0; s < segments; ++s) t.push_back({top, at(nr - 1, s), at(nr - 1, s + 1)});
  auto m = detail::from_lists(v, t);
  detail::orient_outward_star(m);
  return m;
}

/// A latitude-longitude ellipsoid with semi-axes `radii` (m), centred at the
/// origin: 2 * segments * (rings - 1) triangles.
template <class Scalar = float>
TriangleMesh<Scalar> make_ellipsoid_mesh(const Eigen::Matrix<Scalar, 3, 1>& radii, int segments = 48,
                                         int rings = 24) {
  HAMON_ASSERT((radii.array() > 0).all() && segments >= 3 && rings >= 2, "ellipsoid radii must be > 0");
  using V = Eigen::Matrix<Scalar, 3, 1>;
  std::vector<V> v;
  std::vector<Eigen::Vector3i> t;
  v.push_back(V(0, 0, -radii.z()));
  for (int r = 1; r < rings; ++r) {
    const Scalar th = Scalar(M_PI) * Scalar(r) / Scalar(rings) - Scalar(M_PI / 2);
    for (int s = 0; s < segments; ++s) {
      const Scalar phi = Scalar(2 * M_PI) * Scalar(s) / Scalar(segments);
      v.push_back(V(radii.x() * std::cos(th) * std::cos(phi), radii.y() * std::cos(th) * std::sin(phi),
                    radii.z() * std::sin(th)));
    }
  }
  v.push_back(V(0, 0, radii.z()));
  const int nr = rings - 1, top = int(v.size()) - 1;
  auto at = [&](int ring, int s) { return 1 + ring * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) t.push_back({0, at(0, s + 1), at(0, s)});
  for (int r = 0; r + 1 < nr; ++r)
    for (int s = 0; s < segments; ++s) {
      t.push_back({at(r, s), at(r, s + 1), at(r + 1, s + 1)});
      t.push_back({at(r, s), at(r + 1, s + 1), at(r + 1, s)});
    }
  for (int s = 0; s < segments; ++s) t.push_back({top, at(nr - 1, s), at(nr - 1, s + 1)});
  auto m = detail::from_lists(v, t);
  detail::orient_outward_star(m);
  return m;
}

}  // namespace hamon::sdf
