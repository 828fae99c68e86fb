#pragma once
/// \file
/// PCL interop (component hamon::pcl): PCD reading with clear errors and
/// zero-copy Eigen views of pcl::PointCloud coordinates.
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hamon/core/cloud.hpp"
#include "hamon/core/error.hpp"

namespace hamon::io {

/// What a PCD header declares (check_pcd_header).
struct PcdHeader {
  std::vector<std::string> fields;
  std::vector<int> size, count;
  std::string type;           ///< one of I, U, F per field
  std::uint64_t width = 0, height = 0, points = 0;
  std::string data;           ///< ascii, binary or binary_compressed
  std::uint64_t data_offset = 0;  ///< bytes before the data
  [[nodiscard]] std::uint64_t point_bytes() const {
    std::uint64_t b = 0;
    for (std::size_t i = 0; i < size.size(); ++i) b += std::uint64_t(size[i]) * std::uint64_t(count[i]);
    return b;
  }
};

/// Parses and checks a PCD header strictly before PCL sees the file: PCL
/// 1.13's reader crashes (SIGSEGV) on an empty file, a header cut short and
/// a damaged VERSION, FIELDS or SIZE line, where it should report an
/// error. Every line up to DATA must be a comment or one of the v0.7 keys;
/// FIELDS, SIZE, TYPE (and COUNT, if given) must agree in number, sizes be
/// 1, 2, 4 or 8 bytes, WIDTH x HEIGHT = POINTS, and binary data must be
/// as long as the header says. Throws FileError naming the line.
inline PcdHeader check_pcd_header(const std::filesystem::path& path) {
  std::error_code ec;
  const auto file_size = std::filesystem::file_size(path, ec);
  if (ec || file_size == 0) throw FileError(path, "empty or unreadable PCD file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open PCD file");
  PcdHeader h;
  bool have_fields = false, have_size = false, have_type = false, have_count = false, have_w = false, have_h = false,
       have_points = false;
  std::string line;
  int lineno = 0;
  const auto bad = [&](const std::string& what) -> FileError {
    return FileError(path, "PCD header line " + std::to_string(lineno) + ": " + what);
  };
  const auto whole = [&](std::istringstream& ls, const char* key, std::uint64_t max) {
    std::string tok, extra;
    if (!(ls >> tok) || (ls >> extra)) throw bad(std::string(key) + " needs one number");
    if (tok.empty() || tok.size() > 12 || tok.find_first_not_of("0123456789") != std::string::npos)
      throw bad(std::string(key) + " '" + tok + "' is not a whole number");
    const std::uint64_t v = std::stoull(tok);
    if (v > max) throw bad(std::string(key) + " " + tok + " is too large");
    return v;
  };
  while (std::getline(in, line)) {
    ++lineno;
    if (lineno > 64 || line.size() > 65536) throw FileError(path, "no DATA line in the first 64 lines: not a PCD file");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key, tok;
    ls >> key;
    if (key == "VERSION") {
      if (!(ls >> tok) || (tok != "0.7" && tok != ".7")) throw bad("VERSION must be 0.7");
    } else if (key == "FIELDS") {
      while (ls >> tok) h.fields.push_back(tok);
      if (h.fields.empty() || h.fields.size() > 256) throw bad("FIELDS needs 1-256 names");
      have_fields = true;
    } else if (key == "SIZE" || key == "COUNT") {
      auto& v = key == "SIZE" ? h.size : h.count;
      while (ls >> tok) {
        if (tok.size() > 6 || tok.find_first_not_of("0123456789") != std::string::npos) throw bad(key + " '" + tok + "' is not a whole number");
        v.push_back(std::stoi(tok));
      }
      (key == "SIZE" ? have_size : have_count) = true;
    } else if (key == "TYPE") {
      while (ls >> tok) {
        if (tok != "I" && tok != "U" && tok != "F") throw bad("TYPE '" + tok + "' is not I, U or F");
        h.type += tok;
      }
      have_type = true;
    } else if (key == "WIDTH") {
      h.width = whole(ls, "WIDTH", 1u << 30), have_w = true;
    } else if (key == "HEIGHT") {
      h.height = whole(ls, "HEIGHT", 1u << 30), have_h = true;
    } else if (key == "POINTS") {
      h.points = whole(ls, "POINTS", 1u << 30), have_points = true;
    } else if (key == "VIEWPOINT") {
      double x = 0;
      int n = 0;
      while (ls >> x) ++n;
      if (n != 7 || !ls.eof()) throw bad("VIEWPOINT needs 7 numbers");
    } else if (key == "DATA") {
      if (!(ls >> h.data) || (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed"))
        throw bad("DATA must be ascii, binary or binary_compressed");
      break;
    } else {
      throw bad("unknown key '" + key.substr(0, 32) + "'");
    }
  }
  if (h.data.empty()) throw FileError(path, "PCD header has no DATA line (truncated?)");
  if (!have_fields || !have_size || !have_type || !have_w || !have_h || !have_points)
    throw FileError(path, "PCD header lacks one of FIELDS, SIZE, TYPE, WIDTH, HEIGHT, POINTS");
  if (!have_count) h.count.assign(h.fields.size(), 1);
  if (h.size.size() != h.fields.size() || h.type.size() != h.fields.size() || h.count.size() != h.fields.size())
    throw FileError(path, "PCD header: FIELDS, SIZE, TYPE and COUNT differ in number");
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    const int sz = h.size[i];
    if (sz != 1 && sz != 2 && sz != 4 && sz != 8) throw FileError(path, "PCD header: SIZE of '" + h.fields[i] + "' is not 1, 2, 4 or 8");
    if (h.count[i] < 1 || h.count[i] > 4096) throw FileError(path, "PCD header: COUNT of '" + h.fields[i] + "' is not in [1, 4096]");
    if (h.type[i] == 'F' && sz != 4 && sz != 8) throw FileError(path, "PCD header: float field '" + h.fields[i] + "' of size " + std::to_string(sz));
  }
  if (h.width * h.height != h.points || h.points == 0)
    throw FileError(path, "PCD header: WIDTH x HEIGHT is not POINTS, or no points");
  const auto pos = in.tellg();
  if (pos < 0) throw FileError(path, "PCD file ends after its header");
  h.data_offset = std::uint64_t(pos);
  const std::uint64_t left = file_size - h.data_offset;
  if (h.data == "binary" && left < h.points * h.point_bytes())
    throw FileError(path, "PCD binary data holds " + std::to_string(left) + " bytes, the header needs " +
                              std::to_string(h.points * h.point_bytes()) + " (truncated?)");
  if (h.data == "binary_compressed") {
    std::uint32_t sizes[2] = {0, 0};
    if (left < 8 || !in.read(reinterpret_cast<char*>(sizes), 8)) throw FileError(path, "PCD compressed data cut short");
    if (sizes[0] > left - 8 || sizes[1] != h.points * h.point_bytes())
      throw FileError(path, "PCD compressed data: sizes " + std::to_string(sizes[0]) + " / " + std::to_string(sizes[1]) +
                                " do not fit the file or the header (truncated?)");
  }
  return h;
}

/// Reads a PCD file; throws FileError when it is missing or not a PCD with
/// the fields of `PointT` (its header checked by check_pcd_header first).
template <class PointT>
typename pcl::PointCloud<PointT>::Ptr read_pcd(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw FileError(path, "no such PCD file");
  (void)check_pcd_header(path);
  auto cloud = std::make_shared<pcl::PointCloud<PointT>>();
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  try {
    if (reader.read(path.string(), blob, origin, orientation, version) < 0)
      throw FileError(path, "not a readable PCD file (bad header or truncated data)");
  } catch (const pcl::PCLException& e) {
    throw FileError(path, std::string("not a readable PCD file: ") + e.what());
  }
  if (blob.width * blob.height == 0) throw FileError(path, "PCD file holds no points");
  for (const char* f : {"x", "y", "z"}) {
    bool found = false;
    for (const auto& field : blob.fields) found |= field.name == f;
    if (!found) throw FileError(path, std::string("PCD file has no field '") + f + "'");
  }
  try {
    pcl::fromPCLPointCloud2(blob, *cloud);
  } catch (const pcl::PCLException& e) {
    throw FileError(path, std::string("PCD fields do not convert: ") + e.what());
  }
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
