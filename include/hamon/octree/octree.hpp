#pragma once
/// \file
/// A linear (pointer-free) octree over a point set with a fixed bounding box
/// and leaf size (seed 3.3 and 7.3, after Kammerl et al.'s octree change
/// detection). Points are bucketed by the Morton code of their leaf and
/// radix-sorted, so the leaves are one sorted array: building is a few linear
/// passes, a leaf is found by binary search, and every inner node at any level
/// is a contiguous run of leaves (its code prefix).
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "hamon/core/assert.hpp"
#include "hamon/core/error.hpp"
#include "hamon/octree/morton.hpp"

namespace hamon::octree {

/// Options of an Octree: its fixed axis-aligned bounding box and leaf size.
struct OctreeOptions {
  Eigen::Vector3d min_m = Eigen::Vector3d::Constant(-1.0);  ///< box minimum corner (metres)
  Eigen::Vector3d max_m = Eigen::Vector3d::Constant(1.0);   ///< box maximum corner (metres)
  double leaf_size_m = 0.01;                                ///< leaf voxel edge (metres)

  /// Leaves along each axis (the box is cut into ceil(extent / leaf) cells).
  [[nodiscard]] Eigen::Array3i leaves_per_axis() const {
    const Eigen::Array3d n = ((max_m - min_m).array() / leaf_size_m).ceil();
    return n.max(1.0).cast<int>();
  }
  /// Octree depth: the number of levels below the root down to the leaves.
  [[nodiscard]] int depth() const {
    const int n = leaves_per_axis().maxCoeff();
    int d = 0;
    while ((1 << d) < n) ++d;
    return std::max(d, 1);
  }
  void validate() const {
    if (!(leaf_size_m > 0) || !std::isfinite(leaf_size_m))
      throw ConfigError("OctreeOptions::leaf_size_m", "a finite size > 0 (metres)");
    if (!min_m.allFinite() || !max_m.allFinite() || !((max_m - min_m).array() > 0).all())
      throw ConfigError("OctreeOptions::min_m/max_m", "finite corners with max > min on every axis");
    if (((max_m - min_m).array() / leaf_size_m).maxCoeff() > double(1 << kMaxMortonBits))
      throw ConfigError("OctreeOptions::leaf_size_m", "at most 2^21 leaves per axis (a larger leaf or smaller box)");
  }
  /// A box holding every finite point of `points` (3xN), grown by `margin_m`.
  template <class Derived>
  static OctreeOptions bounding(const Eigen::DenseBase<Derived>& points, double leaf_size_m, double margin_m = 0.0) {
    OctreeOptions o;
    o.leaf_size_m = leaf_size_m;
    o.min_m.setConstant(std::numeric_limits<double>::max());
    o.max_m.setConstant(std::numeric_limits<double>::lowest());
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      const Eigen::Vector3d p = points.derived().col(i).template cast<double>();
      if (!p.allFinite()) continue;
      o.min_m = o.min_m.cwiseMin(p);
      o.max_m = o.max_m.cwiseMax(p);
    }
    if (!(o.max_m.array() >= o.min_m.array()).all()) {  // no finite point: any valid box
      o.min_m.setZero();
      o.max_m.setConstant(leaf_size_m);
    }
    o.min_m.array() -= margin_m;
    o.max_m.array() += margin_m + leaf_size_m * 1e-3;  // the maximum itself must be inside
    return o;
  }
};

namespace detail {
/// LSD radix sort of (code, index) pairs on the low `bits` bits of the code,
/// stable, so the indices of one leaf stay in ascending order.
inline void radix_sort_pairs(std::vector<std::uint64_t>& codes, std::vector<std::uint32_t>& idx, int bits) {
  // Digits of at most 8 bits: with 256 buckets the scatter of each pass writes
  // to few enough streams to stay in cache even for randomly ordered points.
  const int passes = std::max(1, (bits + 7) / 8);
  const int kDigit = (bits + passes - 1) / passes;
  const std::size_t kBuckets = std::size_t(1) << kDigit;
  const std::size_t n = codes.size();
  if (n < 2) return;
  if (n < 256) {  // the counting passes cost more than a comparison sort here
    std::vector<std::uint32_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = std::uint32_t(i);
    std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return codes[a] < codes[b]; });
    std::vector<std::uint64_t> c2(n);
    std::vector<std::uint32_t> i2(n);
    for (std::size_t i = 0; i < n; ++i) c2[i] = codes[order[i]], i2[i] = idx[order[i]];
    codes.swap(c2);
    idx.swap(i2);
    return;
  }
  // One read of the input fills every pass's histogram.
  std::vector<std::uint32_t> hist(std::size_t(passes) * kBuckets, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t c = codes[i];
    for (int p = 0; p < passes; ++p) ++hist[std::size_t(p) * kBuckets + ((c >> (p * kDigit)) & (kBuckets - 1))];
  }
  std::vector<std::uint64_t> c2(n);
  std::vector<std::uint32_t> i2(n);
  for (int p = 0; p < passes; ++p) {
    std::uint32_t* h = hist.data() + std::size_t(p) * kBuckets;
    if (std::any_of(h, h + kBuckets, [&](std::uint32_t v) { return v == n; })) continue;  // one bucket: no-op pass
    std::uint32_t sum = 0;
    for (std::size_t b = 0; b < kBuckets; ++b) {
      const std::uint32_t v = h[b];
      h[b] = sum;
      sum += v;
    }
    const int shift = p * kDigit;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t dst = h[(codes[i] >> shift) & (kBuckets - 1)]++;
      c2[dst] = codes[i];
      i2[dst] = idx[i];
    }
    codes.swap(c2);
    idx.swap(i2);
  }
}

/// LSD radix sort of 64-bit words on bits [lo, lo + bits) (stable).
inline void radix_sort_words(std::vector<std::uint64_t>& words, int lo, int bits) {
  const std::size_t n = words.size();
  if (n < 2) return;
  if (n < 256) {
    const std::uint64_t mask = bits >= 64 ? ~0ULL : ((1ULL << bits) - 1) << lo;
    std::stable_sort(words.begin(), words.end(), [&](auto a, auto b) { return (a & mask) < (b & mask); });
    return;
  }
  const int passes = std::max(1, (bits + 7) / 8);
  const int digit = (bits + passes - 1) / passes;
  const std::size_t buckets = std::size_t(1) << digit;
  std::vector<std::uint32_t> hist(std::size_t(passes) * buckets, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t c = words[i] >> lo;
    for (int p = 0; p < passes; ++p) ++hist[std::size_t(p) * buckets + ((c >> (p * digit)) & (buckets - 1))];
  }
  std::vector<std::uint64_t> tmp(n);
  for (int p = 0; p < passes; ++p) {
    std::uint32_t* h = hist.data() + std::size_t(p) * buckets;
    if (std::any_of(h, h + buckets, [&](std::uint32_t v) { return v == n; })) continue;
    std::uint32_t sum = 0;
    for (std::size_t b = 0; b < buckets; ++b) {
      const std::uint32_t v = h[b];
      h[b] = sum;
      sum += v;
    }
    const int shift = lo + p * digit;
    const std::uint64_t* src = words.data();
    std::uint64_t* dst = tmp.data();
    for (std::size_t i = 0; i < n; ++i) dst[h[(src[i] >> shift) & (buckets - 1)]++] = src[i];
    words.swap(tmp);
  }
}
}  // namespace detail

/// An octree over the points of one cloud (the cloud itself is not stored:
/// leaves hold column indices into it). Non-finite points and points outside
/// the box are not inserted (counted in dropped_count()).
class Octree {
 public:
  Octree() = default;

  /// Builds the octree of the columns of `points` (3xN, metres, any scalar).
  template <class Derived>
  Octree(const OctreeOptions& options, const Eigen::DenseBase<Derived>& points) : options_(options) {
    static_assert(Derived::RowsAtCompileTime == 3 || Derived::RowsAtCompileTime == Eigen::Dynamic,
                  "points must be a 3xN matrix");
    HAMON_ASSERT(points.rows() == 3, "points must have 3 rows, got " << points.rows());
    HAMON_ASSERT(points.cols() < Eigen::Index(std::numeric_limits<std::uint32_t>::max()), "too many points");
    options_.validate();
    depth_ = options_.depth();
    const Eigen::Array3i n = options_.leaves_per_axis();
    const double res = options_.leaf_size_m;
    const auto N = std::size_t(points.cols());
    const auto& P = points.derived();
    const int bits = 3 * depth_;
    // Keys are computed in blocks so that the divisions vectorise; `sink`
    // stores unconditionally and advances only for kept points (no branch on
    // validity in the hot loop).
    auto for_each_key = [&](auto&& sink) {
      constexpr Eigen::Index kBlock = 256;
      Eigen::Array<double, 3, kBlock> f;
      const Eigen::Array3d lo = options_.min_m.array();
      const Eigen::Array3d hi = n.cast<double>();
      for (Eigen::Index b = 0; b < Eigen::Index(N); b += kBlock) {
        const Eigen::Index len = std::min(kBlock, Eigen::Index(N) - b);
        // Double arithmetic and division (not a reciprocal) as PCL's octree
        // does, so both put a point on a leaf boundary into the same leaf.
        f.leftCols(len) = (P.middleCols(b, len).template cast<double>().array().colwise() - lo) / res;
        for (Eigen::Index j = 0; j < len; ++j) {
          const double x = f(0, j), y = f(1, j), z = f(2, j);
          // Written so that NaN fails every comparison and is dropped.
          const bool ok = x >= 0 && y >= 0 && z >= 0 && x < hi.x() && y < hi.y() && z < hi.z();
          sink(std::size_t(b + j), ok ? morton_encode({std::uint32_t(x), std::uint32_t(y), std::uint32_t(z)}) : 0, ok);
        }
      }
    };
    std::size_t m = 0;
    // Bits of a point index and of a run length in a packed word.
    int index_bits = 1;
    while (index_bits < 32 && (std::size_t(1) << index_bits) < N) ++index_bits;
    constexpr int kLenBits = 8;
    constexpr std::uint64_t kMaxRun = (1u << kLenBits) - 1;
    if (bits + index_bits + kLenBits <= 64) {
      // Runs of consecutive points in one leaf (the common case in organised
      // depth clouds, where neighbouring pixels share a voxel) are sorted as
      // one item: a word packing leaf code | first index | run length, so the
      // sort and the expansion after it read memory in order only. Stable
      // sorting keeps the indices of a leaf ascending.
      const int code_shift = index_bits + kLenBits;
      std::vector<std::uint64_t> words(N);
      std::size_t runs = 0;
      std::uint64_t prev = ~0ULL;
      for_each_key([&](std::size_t i, std::uint64_t code, bool ok) {
        if (!ok) {
          prev = ~0ULL;
          return;
        }
        ++m;
        if (code == prev && (words[runs - 1] & kMaxRun) < kMaxRun) {
          ++words[runs - 1];
          return;
        }
        prev = code;
        words[runs++] = (code << code_shift) | (std::uint64_t(i) << kLenBits);
      });
      words.resize(runs);
      detail::radix_sort_words(words, code_shift, bits);
      order_.resize(m);
      leaf_codes_.resize(runs);
      leaf_begin_.resize(runs + 1);
      std::size_t leaves = 0, k = 0;
      prev = ~0ULL;
      const std::uint64_t index_mask = (std::uint64_t(1) << index_bits) - 1;
      for (const std::uint64_t w : words) {
        const std::uint64_t code = w >> code_shift;
        const auto first = std::uint32_t((w >> kLenBits) & index_mask);
        if (code != prev) {
          leaf_codes_[leaves] = code;
          leaf_begin_[leaves++] = std::uint32_t(k);
          prev = code;
        }
        for (std::uint32_t r = 0, len = std::uint32_t(w & kMaxRun) + 1; r < len; ++r) order_[k++] = first + r;
      }
      leaf_codes_.resize(leaves);
      leaf_begin_.resize(leaves + 1);
      leaf_begin_[leaves] = std::uint32_t(m);
    } else {
      std::vector<std::uint64_t> codes(N);
      order_.resize(N);
      for_each_key([&](std::size_t i, std::uint64_t code, bool ok) {
        codes[m] = code;
        order_[m] = std::uint32_t(i);
        m += ok;
      });
      codes.resize(m);
      order_.resize(m);
      detail::radix_sort_pairs(codes, order_, bits);
      for (std::size_t k = 0; k < m; ++k) {
        if (k == 0 || codes[k] != codes[k - 1]) {
          leaf_codes_.push_back(codes[k]);
          leaf_begin_.push_back(std::uint32_t(k));
        }
      }
      leaf_begin_.push_back(std::uint32_t(m));
    }
    dropped_ = N - m;
  }

  [[nodiscard]] const OctreeOptions& options() const noexcept { return options_; }
  /// Levels below the root (the leaves are at level depth()).
  [[nodiscard]] int depth() const noexcept { return depth_; }
  [[nodiscard]] std::size_t leaf_count() const noexcept { return leaf_codes_.size(); }
  /// Points inserted (finite and inside the box).
  [[nodiscard]] std::size_t point_count() const noexcept { return order_.size(); }
  /// Points not inserted (non-finite or outside the box).
  [[nodiscard]] std::size_t dropped_count() const noexcept { return dropped_; }

  /// Morton code of leaf `i` (leaves are sorted by code).
  [[nodiscard]] std::uint64_t leaf_code(std::size_t i) const { return leaf_codes_[i]; }
  [[nodiscard]] const std::vector<std::uint64_t>& leaf_codes() const noexcept { return leaf_codes_; }
  [[nodiscard]] std::uint32_t leaf_size(std::size_t i) const { return leaf_begin_[i + 1] - leaf_begin_[i]; }
  /// Column indices of the points in leaf `i`, ascending.
  [[nodiscard]] std::span<const std::uint32_t> leaf_points(std::size_t i) const {
    return {order_.data() + leaf_begin_[i], leaf_size(i)};
  }

  /// The leaf with Morton code `code`, if occupied.
  [[nodiscard]] std::optional<std::size_t> find_leaf(std::uint64_t code) const {
    const auto it = std::lower_bound(leaf_codes_.begin(), leaf_codes_.end(), code);
    if (it == leaf_codes_.end() || *it != code) return std::nullopt;
    return std::size_t(it - leaf_codes_.begin());
  }
  /// The key of the leaf holding point `p` (metres), or nullopt outside the box.
  [[nodiscard]] std::optional<VoxelKey> key_of(const Eigen::Vector3d& p) const {
    const Eigen::Array3d f = (p - options_.min_m).array() / options_.leaf_size_m;
    const Eigen::Array3i n = options_.leaves_per_axis();
    if (!((f >= 0).all() && (f < n.cast<double>()).all())) return std::nullopt;
    return VoxelKey{std::uint32_t(f.x()), std::uint32_t(f.y()), std::uint32_t(f.z())};
  }
  /// The occupied leaf holding point `p`, if any.
  [[nodiscard]] std::optional<std::size_t> find_leaf_at(const Eigen::Vector3d& p) const {
    const auto k = key_of(p);
    return k ? find_leaf(morton_encode(*k)) : std::nullopt;
  }
  /// Centre of the voxel with key `k` (metres).
  [[nodiscard]] Eigen::Vector3d voxel_center(VoxelKey k) const {
    return options_.min_m + options_.leaf_size_m * (Eigen::Vector3d(k.x, k.y, k.z).array() + 0.5).matrix();
  }

  /// Number of occupied nodes at `level` (0 = root, depth() = leaves).
  [[nodiscard]] std::size_t node_count(int level) const {
    HAMON_ASSERT(level >= 0 && level <= depth_, "level " << level << " outside 0.." << depth_);
    std::size_t count = 0;
    const int shift = 3 * (depth_ - level);
    for (std::size_t i = 0; i < leaf_codes_.size(); ++i)
      count += i == 0 || (leaf_codes_[i] >> shift) != (leaf_codes_[i - 1] >> shift);
    return count;
  }
  /// Calls `f(node_code, first_leaf, end_leaf, point_count)` for each occupied
  /// node at `level`; `node_code` is the leaf code shifted right by 3*(depth-level).
  template <class F>
  void for_each_node(int level, F&& f) const {
    HAMON_ASSERT(level >= 0 && level <= depth_, "level " << level << " outside 0.." << depth_);
    const int shift = 3 * (depth_ - level);
    std::size_t first = 0;
    for (std::size_t i = 1; i <= leaf_codes_.size(); ++i) {
      if (i == leaf_codes_.size() || (leaf_codes_[i] >> shift) != (leaf_codes_[first] >> shift)) {
        f(leaf_codes_[first] >> shift, first, i, std::size_t(leaf_begin_[i] - leaf_begin_[first]));
        first = i;
      }
    }
  }

 private:
  OctreeOptions options_;
  int depth_ = 0;
  std::size_t dropped_ = 0;
  std::vector<std::uint32_t> order_;       // point indices sorted by leaf code
  std::vector<std::uint64_t> leaf_codes_;  // unique, ascending
  std::vector<std::uint32_t> leaf_begin_;  // leaf i's points: order_[leaf_begin_[i] .. leaf_begin_[i+1])
};

/// One point per occupied voxel of edge `voxel_m` (metres): the centroid of
/// the voxel's points, in leaf (Morton) order; non-finite points are left
/// out. For thinning a dense cloud, such as a map stitched from overlapping
/// views, to the density its users need. Throws ConfigError when `voxel_m`
/// is not positive or the cloud spans more than 2^21 voxels along an axis.
template <class Derived>
[[nodiscard]] Eigen::Matrix<typename Derived::Scalar, 3, Eigen::Dynamic> voxel_centroids(const Eigen::DenseBase<Derived>& points,
                                                                                      double voxel_m) {
  using S = typename Derived::Scalar;
  if (!(voxel_m > 0) || !std::isfinite(voxel_m)) throw ConfigError("voxel_centroids voxel_m", "a finite size > 0 (metres)");
  const Octree tree(OctreeOptions::bounding(points, voxel_m, voxel_m), points);
  Eigen::Matrix<S, 3, Eigen::Dynamic> out(3, Eigen::Index(tree.leaf_count()));
  for (std::size_t l = 0; l < tree.leaf_count(); ++l) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (auto k : tree.leaf_points(l)) c += points.derived().col(Eigen::Index(k)).template cast<double>();
    out.col(Eigen::Index(l)) = (c / double(tree.leaf_size(l))).template cast<S>();
  }
  return out;
}

}  // namespace hamon::octree
