#pragma once
/// \file
/// Versioned binary files of SDF grids, so that a caller caches the
/// per-part precomputation (seed 5.3.1.2) across runs.
///
/// Layout (little-endian), version 1:
///   char[8]  "HAMONSDF"
///   uint32   version (1)
///   uint32   byte-order mark 0x01020304
///   uint32   bytes per value (4 = float, 8 = double)
///   uint32   number of grids
///   per grid: int32 nx, ny, nz; float64 origin x, y, z; float64 voxel size (m);
///             values (nx*ny*nz, x fastest); uint64 FNV-1a hash of the value bytes
/// Anything else (foreign magic, other version, truncation, hash mismatch,
/// absurd sizes) throws FileError naming the file.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/sdf/sdf_grid.hpp"

namespace hamon::sdf {

inline constexpr std::uint32_t kSdfFileVersion = 1;

namespace detail {

inline constexpr char kSdfMagic[8] = {'H', 'A', 'M', 'O', 'N', 'S', 'D', 'F'};

inline std::uint64_t fnv1a(const void* data, std::size_t bytes, std::uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

template <class T>
void put(std::ostream& os, const T& v) {
  os.write(reinterpret_cast<const char*>(&v), sizeof(T));
}

struct Reader {
  std::istream& is;
  const std::filesystem::path& path;
  template <class T>
  T get(const char* what) {
    T v;
    if (!is.read(reinterpret_cast<char*>(&v), sizeof(T))) throw FileError(path, std::string("truncated SDF file (reading ") + what + ")");
    return v;
  }
};

}  // namespace detail

/// Writes grids to `path` (overwriting). Throws FileError when it cannot write.
template <class Scalar>
void save_sdfs(const std::filesystem::path& path, std::span<const SdfGrid<Scalar>> grids) {
  std::ofstream os(path, std::ios::binary | std::ios::trunc);
  if (!os) throw FileError(path, "cannot open for writing");
  os.write(detail::kSdfMagic, 8);
  detail::put(os, kSdfFileVersion);
  detail::put(os, std::uint32_t(0x01020304));
  detail::put(os, std::uint32_t(sizeof(Scalar)));
  detail::put(os, std::uint32_t(grids.size()));
  for (const auto& g : grids) {
    HAMON_ASSERT(!g.empty(), "save_sdfs: empty grid");
    for (int a = 0; a < 3; ++a) detail::put(os, std::int32_t(g.dims()[a]));
    for (int a = 0; a < 3; ++a) detail::put(os, double(g.origin()[a]));
    detail::put(os, double(g.voxel_size()));
    const std::size_t bytes = g.values().size() * sizeof(Scalar);
    os.write(reinterpret_cast<const char*>(g.values().data()), std::streamsize(bytes));
    detail::put(os, detail::fnv1a(g.values().data(), bytes));
  }
  if (!os.flush()) throw FileError(path, "write failed");
}

/// One grid.
template <class Scalar>
void save_sdf(const std::filesystem::path& path, const SdfGrid<Scalar>& grid) {
  save_sdfs<Scalar>(path, std::span<const SdfGrid<Scalar>>(&grid, 1));
}

/// Reads every grid of a file written by save_sdfs with the same Scalar.
template <class Scalar = float>
std::vector<SdfGrid<Scalar>> load_sdfs(const std::filesystem::path& path) {
  std::ifstream is(path, std::ios::binary);
  if (!is) throw FileError(path, "cannot open SDF file");
  detail::Reader r{is, path};
  char magic[8];
  if (!is.read(magic, 8)) throw FileError(path, "truncated SDF file (reading the magic)");
  if (std::memcmp(magic, detail::kSdfMagic, 8) != 0) throw FileError(path, "not a hamon SDF file (bad magic)");
  const auto version = r.get<std::uint32_t>("version");
  if (version != kSdfFileVersion)
    throw FileError(path, "SDF file version " + std::to_string(version) + ", expected " + std::to_string(kSdfFileVersion));
  if (r.get<std::uint32_t>("byte-order mark") != 0x01020304u) throw FileError(path, "SDF file of another byte order");
  const auto bytes_per_value = r.get<std::uint32_t>("value size");
  if (bytes_per_value != sizeof(Scalar))
    throw FileError(path, "SDF file holds " + std::to_string(bytes_per_value) + "-byte values, expected " +
                              std::to_string(sizeof(Scalar)));
  const auto count = r.get<std::uint32_t>("grid count");
  if (count > 100000) throw FileError(path, "SDF file claims " + std::to_string(count) + " grids");
  std::vector<SdfGrid<Scalar>> grids;
  grids.reserve(count);
  for (std::uint32_t g = 0; g < count; ++g) {
    Eigen::Vector3i dims;
    for (int a = 0; a < 3; ++a) dims[a] = r.get<std::int32_t>("dims");
    Eigen::Vector3d origin;
    for (int a = 0; a < 3; ++a) origin[a] = r.get<double>("origin");
    const double voxel = r.get<double>("voxel size");
    if ((dims.array() < 2).any() || (dims.array() > 100000).any() ||
        double(dims.x()) * dims.y() * dims.z() > 2e9)
      throw FileError(path, "grid " + std::to_string(g) + " has implausible dims");
    if (!(voxel > 0) || !origin.allFinite()) throw FileError(path, "grid " + std::to_string(g) + " has a bad voxel size or origin");
    std::vector<Scalar> values(std::size_t(dims.x()) * std::size_t(dims.y()) * std::size_t(dims.z()));
    const std::size_t bytes = values.size() * sizeof(Scalar);
    if (!is.read(reinterpret_cast<char*>(values.data()), std::streamsize(bytes)))
      throw FileError(path, "truncated SDF file (values of grid " + std::to_string(g) + ")");
    if (r.get<std::uint64_t>("checksum") != detail::fnv1a(values.data(), bytes))
      throw FileError(path, "checksum mismatch in grid " + std::to_string(g) + " (corrupt file)");
    grids.emplace_back(dims, origin.cast<Scalar>(), Scalar(voxel), std::move(values));
  }
  if (is.peek() != std::char_traits<char>::eof()) throw FileError(path, "trailing bytes after the last grid");
  return grids;
}

/// A file with exactly one grid.
template <class Scalar = float>
SdfGrid<Scalar> load_sdf(const std::filesystem::path& path) {
  auto grids = load_sdfs<Scalar>(path);
  if (grids.size() != 1) throw FileError(path, "expected one SDF grid, found " + std::to_string(grids.size()));
  return std::move(grids.front());
}

}  // namespace hamon::sdf
