#pragma once
/// \file
/// Closed-form eigen decomposition of symmetric 2x2 matrices (scatter
/// matrices of points on the floor or on a table). It is exact and branch-free,
/// and it keeps Eigen's SelfAdjointEigenSolver<Matrix2> out of the headers:
/// that solver goes through Householder tridiagonalisation, seconds of
/// compile time in every translation unit that instantiates it.
#include <Eigen/Core>
#include <cmath>

namespace hamon {

/// Eigen pairs of a symmetric 2x2 matrix, in SelfAdjointEigenSolver's order:
/// values(0) <= values(1), and vectors.col(i) is the unit eigenvector of
/// values(i) (its sign is arbitrary, as there).
template <class Scalar>
struct SymmetricEigen2 {
  Eigen::Matrix<Scalar, 2, 1> values;
  Eigen::Matrix<Scalar, 2, 2> vectors;
};

/// Decomposes m (only the mean of its off-diagonal entries is used). The
/// major axis is at half the angle of (m00 - m11, 2 m01); an isotropic matrix
/// gives the coordinate axes. Non-finite input gives non-finite output.
template <class Derived>
[[nodiscard]] SymmetricEigen2<typename Derived::Scalar> symmetric_eigen2(const Eigen::MatrixBase<Derived>& m) {
  static_assert(Derived::RowsAtCompileTime == 2 && Derived::ColsAtCompileTime == 2, "symmetric_eigen2 takes a 2x2 matrix");
  using S = typename Derived::Scalar;
  const S a = m(0, 0), c = m(1, 1), b = (m(0, 1) + m(1, 0)) / S(2);
  const S h = (a - c) / S(2), r = std::hypot(h, b), mean = (a + c) / S(2);
  const S phi = std::atan2(b, h) / S(2);
  const S co = std::cos(phi), si = std::sin(phi);
  SymmetricEigen2<S> e;
  e.values << mean - r, mean + r;
  e.vectors << -si, co,
               co, si;
  return e;
}

}  // namespace hamon
