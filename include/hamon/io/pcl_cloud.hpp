#pragma once
/// \file
/// PCL interop (component hamon::pcl): PCD reading with clear errors and
/// zero-copy Eigen views of pcl::PointCloud coordinates.
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <filesystem>

#include "hamon/core/cloud.hpp"
#include "hamon/core/error.hpp"

namespace hamon::io {

/// Reads a PCD file; throws FileError when it is missing or not a PCD with
/// the fields of `PointT`.
template <class PointT>
typename pcl::PointCloud<PointT>::Ptr read_pcd(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw FileError(path, "no such PCD file");
  auto cloud = std::make_shared<pcl::PointCloud<PointT>>();
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  if (reader.read(path.string(), blob, origin, orientation, version) < 0)
    throw FileError(path, "not a readable PCD file (bad header or truncated data)");
  if (blob.width * blob.height == 0) throw FileError(path, "PCD file holds no points");
  for (const char* f : {"x", "y", "z"}) {
    bool found = false;
    for (const auto& field : blob.fields) found |= field.name == f;
    if (!found) throw FileError(path, std::string("PCD file has no field '") + f + "'");
  }
  pcl::fromPCLPointCloud2(blob, *cloud);
  return cloud;
}

/// A 3xN Eigen view of the xyz of a PCL cloud (no copy). NaN points stay.
template <class PointT>
auto xyz_view(const pcl::PointCloud<PointT>& cloud) {
  static_assert(sizeof(PointT) % sizeof(float) == 0, "PCL point types are float-aligned");
  using MapT = Eigen::Map<const Eigen::Matrix<float, 3, Eigen::Dynamic>, Eigen::Unaligned, Eigen::OuterStride<>>;
  const auto stride = Eigen::Index(sizeof(PointT) / sizeof(float));
  return MapT(cloud.empty() ? nullptr : &cloud.points[0].x, 3, Eigen::Index(cloud.size()), Eigen::OuterStride<>(stride));
}

/// The finite points of a PCL cloud as a hamon cloud (a copy, NaNs dropped).
template <class PointT>
Cloudf to_cloud(const pcl::PointCloud<PointT>& cloud) {
  Cloudf out(3, Eigen::Index(cloud.size()));
  Eigen::Index n = 0;
  for (const auto& p : cloud.points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out.col(n++) << p.x, p.y, p.z;
  out.conservativeResize(3, n);
  return out;
}

}  // namespace hamon::io
