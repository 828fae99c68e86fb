#pragma once
/// \file
/// Binary little-endian PLY output of a point cloud, optionally coloured.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

#include "hamon/core/cloud.hpp"
#include "hamon/core/error.hpp"

namespace hamon::io {

template <class Scalar>
void write_ply(const std::filesystem::path& path, const Cloud<Scalar>& pts, const std::vector<Rgb8>* colors = nullptr) {
  HAMON_ASSERT(!colors || colors->size() == std::size_t(pts.cols()), "one colour per point expected");
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  if (!out) throw FileError(path, "cannot open for writing");
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << pts.cols()
      << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (colors) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out << "end_header\n";
  for (Eigen::Index i = 0; i < pts.cols(); ++i) {
    const float xyz[3] = {float(pts(0, i)), float(pts(1, i)), float(pts(2, i))};
    out.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
    if (colors) out.write(reinterpret_cast<const char*>(&(*colors)[std::size_t(i)]), 3);
  }
  if (!out) throw FileError(path, "write failed");
}

}  // namespace hamon::io
