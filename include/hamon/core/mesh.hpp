#pragma once
/// \file
/// A triangle mesh (metres), the exchange type between body templates,
/// SDF construction and rendering.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <utility>

#include "hamon/core/assert.hpp"

namespace hamon {

/// Vertices as columns; triangles as columns of three vertex indices,
/// counter-clockwise seen from outside (outward normals).
template <class Scalar = float>
struct TriangleMesh {
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> vertices;
  Eigen::Matrix<std::int32_t, 3, Eigen::Dynamic> triangles;

  [[nodiscard]] Eigen::Index vertex_count() const noexcept { return vertices.cols(); }
  [[nodiscard]] Eigen::Index triangle_count() const noexcept { return triangles.cols(); }
  [[nodiscard]] bool empty() const noexcept { return triangles.cols() == 0; }

  /// Throws AssertionError (via HAMON_ASSERT) when an index is out of range.
  void check() const {
    for (Eigen::Index t = 0; t < triangles.cols(); ++t)
      for (int k = 0; k < 3; ++k)
        HAMON_ASSERT(triangles(k, t) >= 0 && triangles(k, t) < vertices.cols(),
                     "triangle " << t << " names vertex " << triangles(k, t) << " of " << vertices.cols());
  }
  /// Axis-aligned bounds (min, max); an empty mesh gives (+inf, -inf).
  [[nodiscard]] std::pair<Eigen::Matrix<Scalar, 3, 1>, Eigen::Matrix<Scalar, 3, 1>> bounds() const {
    if (vertices.cols() == 0)
      return {Eigen::Matrix<Scalar, 3, 1>::Constant(std::numeric_limits<Scalar>::infinity()),
              Eigen::Matrix<Scalar, 3, 1>::Constant(-std::numeric_limits<Scalar>::infinity())};
    return {vertices.rowwise().minCoeff(), vertices.rowwise().maxCoeff()};
  }
};

using TriangleMeshf = TriangleMesh<float>;

}  // namespace hamon
