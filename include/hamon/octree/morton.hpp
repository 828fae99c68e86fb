#pragma once
/// \file
/// Morton (Z-order) codes of integer voxel keys: the bits of x, y and z
/// interleaved, so that sorting the codes lists the leaves of an octree in
/// depth-first order and every octree node is a contiguous run of codes
/// (seed 3.3, 7.3: the octree of the change detector).
#include <cstdint>

namespace hamon::octree {

/// Largest number of bits per axis a 64-bit Morton code holds (2^21 leaves per axis).
inline constexpr int kMaxMortonBits = 21;

namespace detail {
/// Spreads the low 21 bits of `v` so that bit i moves to bit 3i.
constexpr std::uint64_t spread_bits3(std::uint64_t v) noexcept {
  v &= 0x1fffffULL;
  v = (v | (v << 32)) & 0x1f00000000ffffULL;
  v = (v | (v << 16)) & 0x1f0000ff0000ffULL;
  v = (v | (v << 8)) & 0x100f00f00f00f00fULL;
  v = (v | (v << 4)) & 0x10c30c30c30c30c3ULL;
  v = (v | (v << 2)) & 0x1249249249249249ULL;
  return v;
}
/// Inverse of spread_bits3.
constexpr std::uint32_t compact_bits3(std::uint64_t v) noexcept {
  v &= 0x1249249249249249ULL;
  v = (v ^ (v >> 2)) & 0x10c30c30c30c30c3ULL;
  v = (v ^ (v >> 4)) & 0x100f00f00f00f00fULL;
  v = (v ^ (v >> 8)) & 0x1f0000ff0000ffULL;
  v = (v ^ (v >> 16)) & 0x1f00000000ffffULL;
  v = (v ^ (v >> 32)) & 0x1fffffULL;
  return std::uint32_t(v);
}
}  // namespace detail

/// Integer voxel key (leaf indices along x, y, z from the box minimum).
struct VoxelKey {
  std::uint32_t x = 0, y = 0, z = 0;
  friend bool operator==(const VoxelKey&, const VoxelKey&) = default;
};

/// Morton code of a key; each component must be below 2^21.
constexpr std::uint64_t morton_encode(VoxelKey k) noexcept {
  return (detail::spread_bits3(k.x) << 2) | (detail::spread_bits3(k.y) << 1) | detail::spread_bits3(k.z);
}

/// The key of a Morton code.
constexpr VoxelKey morton_decode(std::uint64_t code) noexcept {
  return {detail::compact_bits3(code >> 2), detail::compact_bits3(code >> 1), detail::compact_bits3(code)};
}

static_assert(morton_decode(morton_encode({123456, 7, 2097151})) == VoxelKey{123456, 7, 2097151});
static_assert(morton_encode({1, 0, 0}) == 4 && morton_encode({0, 1, 0}) == 2 && morton_encode({0, 0, 1}) == 1);

}  // namespace hamon::octree
