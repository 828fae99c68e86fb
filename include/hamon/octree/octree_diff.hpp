#pragma once
/// \file
/// Change detection between two clouds through their octrees (seed 3.3 and
/// 7.3, Kammerl et al.): the points of leaves occupied in the new cloud but
/// not in the old one ("added", what PCL's OctreePointCloudChangeDetector
/// returns) and of leaves occupied in the old cloud but not in the new one
/// ("removed", which PCL does not give). Both octrees are sorted leaf arrays,
/// so the diff is one linear merge.
#include <cstdint>
#include <vector>

#include "hamon/octree/octree.hpp"

namespace hamon::octree {

/// Options of diff().
struct DiffOptions {
  /// A changed leaf is reported only when it holds at least this many points
  /// (in the cloud where it is occupied); filters single-point sensor noise.
  std::uint32_t min_points_per_leaf = 1;
  void validate() const {
    if (min_points_per_leaf < 1) throw ConfigError("DiffOptions::min_points_per_leaf", "an integer >= 1");
  }
};

/// Result of diff(): column indices into the clouds the octrees were built on.
struct OctreeDiff {
  std::vector<std::uint32_t> added;    ///< points of `after` in leaves empty in `before`
  std::vector<std::uint32_t> removed;  ///< points of `before` in leaves empty in `after`
  std::size_t added_leaves = 0;        ///< leaves counted in `added`
  std::size_t removed_leaves = 0;      ///< leaves counted in `removed`
};

/// The leaves that appeared and vanished from `before` to `after`. Both
/// octrees must share box and leaf size (precondition).
inline OctreeDiff diff(const Octree& before, const Octree& after, const DiffOptions& opt = {}) {
  opt.validate();
  const auto& a = before.options();
  const auto& b = after.options();
  HAMON_ASSERT(a.min_m == b.min_m && a.max_m == b.max_m && a.leaf_size_m == b.leaf_size_m,
               "octrees of a diff need the same bounding box and leaf size");
  OctreeDiff out;
  const auto& ca = before.leaf_codes();
  const auto& cb = after.leaf_codes();
  std::size_t i = 0, j = 0;
  auto take = [&](const Octree& t, std::size_t leaf, std::vector<std::uint32_t>& dst, std::size_t& leaves) {
    if (t.leaf_size(leaf) < opt.min_points_per_leaf) return;
    const auto pts = t.leaf_points(leaf);
    dst.insert(dst.end(), pts.begin(), pts.end());
    ++leaves;
  };
  while (i < ca.size() || j < cb.size()) {
    if (j == cb.size() || (i < ca.size() && ca[i] < cb[j])) {
      take(before, i++, out.removed, out.removed_leaves);
    } else if (i == ca.size() || cb[j] < ca[i]) {
      take(after, j++, out.added, out.added_leaves);
    } else {
      ++i, ++j;
    }
  }
  return out;
}

/// Builds the octrees of two clouds (3xN, metres) in one box and diffs them.
template <class DerivedA, class DerivedB>
OctreeDiff diff_clouds(const Eigen::DenseBase<DerivedA>& before, const Eigen::DenseBase<DerivedB>& after,
                       const OctreeOptions& box, const DiffOptions& opt = {}) {
  return diff(Octree(box, before), Octree(box, after), opt);
}

}  // namespace hamon::octree
