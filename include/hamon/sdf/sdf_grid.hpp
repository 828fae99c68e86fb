#pragma once
/// \file
/// A dense signed distance grid of one rigid part in the part's own frame
/// (seed 5.3.1.2, "Model representation" and "SDF lookup": each part's SDF is
/// precomputed once and looked up by trilinear interpolation).
///
/// Samples sit at origin + voxel_size * (i, j, k), i in [0, nx), ... (metres);
/// values are metres, negative inside. x varies fastest in `values()`.
///
/// Rule outside the grid: a query p is clamped to the sample box B =
/// [origin, origin + voxel_size * (n - 1)] giving c, and the result is
/// value(c) + |p - c|. This is continuous across the box, never below the
/// true distance minus the in-box interpolation error (triangle inequality:
/// it is an upper bound of the true distance for points outside the mesh),
/// and its gradient (the in-box gradient with the clamped axes removed, plus
/// the unit vector (p - c) / |p - c|) always points away from the grid, so an
/// optimiser pulls far points back towards the part.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "hamon/core/assert.hpp"
#include "hamon/core/error.hpp"

namespace hamon::sdf {

template <class Scalar = float>
class SdfGrid {
  static_assert(std::is_floating_point_v<Scalar>, "SdfGrid needs a floating-point Scalar");

 public:
  using Vec3 = Eigen::Matrix<Scalar, 3, 1>;

  SdfGrid() = default;
  /// `dims` >= 2 on each axis, `voxel_size` > 0 (m), values.size() = nx*ny*nz.
  SdfGrid(const Eigen::Vector3i& dims, const Vec3& origin, Scalar voxel_size, std::vector<Scalar> values)
      : dims_(dims), origin_(origin), voxel_(voxel_size), inv_voxel_(Scalar(1) / voxel_size), values_(std::move(values)) {
    if ((dims.array() < 2).any())
      throw InputError("SdfGrid: dims must be >= 2 on every axis, got " + std::to_string(dims.x()) + "x" +
                       std::to_string(dims.y()) + "x" + std::to_string(dims.z()));
    if (!(voxel_size > 0) || !std::isfinite(double(voxel_size)))
      throw InputError("SdfGrid: voxel_size must be a finite value > 0 m");
    if (!origin.allFinite()) throw InputError("SdfGrid: origin must be finite");
    if (values_.size() != std::size_t(dims.x()) * std::size_t(dims.y()) * std::size_t(dims.z()))
      throw InputError("SdfGrid: " + std::to_string(values_.size()) + " values for " +
                       std::to_string(dims.prod()) + " samples");
    sx_ = 1;
    sy_ = dims.x();
    sz_ = std::ptrdiff_t(dims.x()) * dims.y();
    hi_ = (dims - Eigen::Vector3i::Ones()).template cast<Scalar>();
    build_block_bounds();
  }

  [[nodiscard]] bool empty() const noexcept { return values_.empty(); }
  [[nodiscard]] const Eigen::Vector3i& dims() const noexcept { return dims_; }
  [[nodiscard]] const Vec3& origin() const noexcept { return origin_; }
  [[nodiscard]] Scalar voxel_size() const noexcept { return voxel_; }
  /// Position of the last sample (the far corner of the sample box), m.
  [[nodiscard]] Vec3 max_corner() const { return origin_ + voxel_ * hi_; }
  [[nodiscard]] const std::vector<Scalar>& values() const noexcept { return values_; }
  [[nodiscard]] Scalar at(int i, int j, int k) const {
    HAMON_ASSERT(i >= 0 && j >= 0 && k >= 0 && i < dims_.x() && j < dims_.y() && k < dims_.z(),
                 "sample (" << i << ',' << j << ',' << k << ") outside the grid");
    return values_[std::size_t(i * sx_ + j * sy_ + k * sz_)];
  }
  [[nodiscard]] Vec3 sample_position(int i, int j, int k) const {
    return origin_ + voxel_ * Vec3(Scalar(i), Scalar(j), Scalar(k));
  }
  /// True when p lies inside the sample box (no outside rule applies).
  [[nodiscard]] bool contains(const Vec3& p) const {
    const Vec3 u = (p - origin_) * inv_voxel_;
    return (u.array() >= 0).all() && (u.array() <= hi_.array()).all();
  }

  /// Signed distance (m) at p (part frame, m) and its gradient, in one pass:
  /// trilinear interpolation of the 8 surrounding samples, the outside rule
  /// beyond the grid. Inline, branch-light, no allocation.
  Scalar value_and_gradient(const Vec3& p, Vec3& gradient) const {
    HAMON_ASSERT(!empty(), "lookup in an empty SdfGrid");
    const Scalar ux = (p.x() - origin_.x()) * inv_voxel_;
    const Scalar uy = (p.y() - origin_.y()) * inv_voxel_;
    const Scalar uz = (p.z() - origin_.z()) * inv_voxel_;
    // Argument order matters: std::max(0, NaN) is 0, so a NaN query still
    // reads inside the grid (no undefined int conversion) and then turns the
    // result NaN through the outside term below.
    const Scalar cx = std::min(hi_.x(), std::max(Scalar(0), ux));
    const Scalar cy = std::min(hi_.y(), std::max(Scalar(0), uy));
    const Scalar cz = std::min(hi_.z(), std::max(Scalar(0), uz));
    const int ix = std::min(int(cx), dims_.x() - 2);
    const int iy = std::min(int(cy), dims_.y() - 2);
    const int iz = std::min(int(cz), dims_.z() - 2);
    const Scalar fx = cx - Scalar(ix), fy = cy - Scalar(iy), fz = cz - Scalar(iz);
    const Scalar* c = values_.data() + (ix + iy * sy_ + iz * sz_);
    const Scalar c000 = c[0], c100 = c[1], c010 = c[sy_], c110 = c[sy_ + 1];
    const Scalar c001 = c[sz_], c101 = c[sz_ + 1], c011 = c[sz_ + sy_], c111 = c[sz_ + sy_ + 1];
    // Interpolate along x, then y, then z; the partial derivatives fall out of the same terms.
    const Scalar c00 = c000 + fx * (c100 - c000), c10 = c010 + fx * (c110 - c010);
    const Scalar c01 = c001 + fx * (c101 - c001), c11 = c011 + fx * (c111 - c011);
    const Scalar c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
    Scalar value = c0 + fz * (c1 - c0);
    const Scalar dx0 = (c100 - c000) + fy * ((c110 - c010) - (c100 - c000));
    const Scalar dx1 = (c101 - c001) + fy * ((c111 - c011) - (c101 - c001));
    Scalar gx = (dx0 + fz * (dx1 - dx0)) * inv_voxel_;
    Scalar gy = ((c10 - c00) + fz * ((c11 - c01) - (c10 - c00))) * inv_voxel_;
    Scalar gz = (c1 - c0) * inv_voxel_;
    const Scalar ox = ux - cx, oy = uy - cy, oz = uz - cz;
    const Scalar o2 = ox * ox + oy * oy + oz * oz;
    if (!(o2 <= 0)) [[unlikely]] {  // outside the box, or NaN
      const Scalar o = std::sqrt(o2);
      value += o * voxel_;
      const Scalar inv = Scalar(1) / o;
      gx = (ox != 0 ? Scalar(0) : gx) + ox * inv;
      gy = (oy != 0 ? Scalar(0) : gy) + oy * inv;
      gz = (oz != 0 ? Scalar(0) : gz) + oz * inv;
    }
    gradient = Vec3(gx, gy, gz);
    return value;
  }

  /// A cheap lower bound (m) of |value(p)|, from one read of a coarse table
  /// (one entry per block of kBlock^3 cells: the least |sample| of the block,
  /// or 0 when its samples change sign). A tracker assigning each point to
  /// its nearest part skips the full lookup of every part whose bound is
  /// already above the best distance found (seed 5.3.1.2, "Body part
  /// assignment"). Guaranteed: abs_lower_bound(p) <= |value(p)|.
  [[nodiscard]] Scalar abs_lower_bound(const Vec3& p) const {
    const Scalar ux = (p.x() - origin_.x()) * inv_voxel_;
    const Scalar uy = (p.y() - origin_.y()) * inv_voxel_;
    const Scalar uz = (p.z() - origin_.z()) * inv_voxel_;
    const Scalar cx = std::min(hi_.x(), std::max(Scalar(0), ux));
    const Scalar cy = std::min(hi_.y(), std::max(Scalar(0), uy));
    const Scalar cz = std::min(hi_.z(), std::max(Scalar(0), uz));
    const int bx = std::min(int(cx), dims_.x() - 2) / kBlock;
    const int by = std::min(int(cy), dims_.y() - 2) / kBlock;
    const int bz = std::min(int(cz), dims_.z() - 2) / kBlock;
    const Scalar b = block_bound_[std::size_t(bx + blocks_.x() * (by + blocks_.y() * bz))];
    const Scalar ox = ux - cx, oy = uy - cy, oz = uz - cz;
    const Scalar o = std::sqrt(ox * ox + oy * oy + oz * oz) * voxel_;
    // Outside the box the value is value(c) + o with value(c) of the block's sign.
    return b >= 0 ? b + o : std::max(Scalar(0), -b - o);
  }

  /// Cells per block edge of the abs_lower_bound table.
  static constexpr int kBlock = 8;

  /// Signed distance only (m).
  [[nodiscard]] Scalar value(const Vec3& p) const {
    Vec3 g;
    return value_and_gradient(p, g);
  }

  /// Batch lookup: for each column of `points` (3xN, part frame, m) writes
  /// values[i] and gradients.col(i). Output sizes must match.
  template <class P, class V, class G>
  void evaluate(const Eigen::MatrixBase<P>& points, Eigen::MatrixBase<V>& values, Eigen::MatrixBase<G>& gradients) const {
    HAMON_ASSERT(points.rows() == 3 && values.size() == points.cols() && gradients.cols() == points.cols(),
                 "evaluate: sizes " << points.rows() << 'x' << points.cols() << ", " << values.size() << ", "
                                    << gradients.cols());
    Vec3 g;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      values[i] = value_and_gradient(points.col(i).template cast<Scalar>(), g);
      gradients.col(i) = g;
    }
  }

 private:
  // Per block of cells: +min|v| when all its samples are > 0, -min|v| when
  // all are < 0, else 0. Trilinear values inside a cell lie between its
  // corner samples, hence the bound.
  void build_block_bounds() {
    for (int a = 0; a < 3; ++a) blocks_[a] = (dims_[a] - 2) / kBlock + 1;
    block_bound_.assign(std::size_t(blocks_.prod()), Scalar(0));
    for (int bz = 0; bz < blocks_.z(); ++bz)
      for (int by = 0; by < blocks_.y(); ++by)
        for (int bx = 0; bx < blocks_.x(); ++bx) {
          Scalar lo = std::numeric_limits<Scalar>::infinity(), hi = -lo;
          for (int k = bz * kBlock; k <= std::min((bz + 1) * kBlock, dims_.z() - 1); ++k)
            for (int j = by * kBlock; j <= std::min((by + 1) * kBlock, dims_.y() - 1); ++j)
              for (int i = bx * kBlock; i <= std::min((bx + 1) * kBlock, dims_.x() - 1); ++i) {
                const Scalar v = values_[std::size_t(i * sx_ + j * sy_ + k * sz_)];
                lo = std::min(lo, v);
                hi = std::max(hi, v);
              }
          block_bound_[std::size_t(bx + blocks_.x() * (by + blocks_.y() * bz))] =
              lo > 0 ? lo : (hi < 0 ? hi : Scalar(0));
        }
  }

  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  Vec3 origin_ = Vec3::Zero();
  Scalar voxel_ = 0, inv_voxel_ = 0;
  Vec3 hi_ = Vec3::Zero();
  std::ptrdiff_t sx_ = 1, sy_ = 0, sz_ = 0;
  std::vector<Scalar> values_;
  Eigen::Vector3i blocks_ = Eigen::Vector3i::Zero();
  std::vector<Scalar> block_bound_;
};

using SdfGridf = SdfGrid<float>;

}  // namespace hamon::sdf
