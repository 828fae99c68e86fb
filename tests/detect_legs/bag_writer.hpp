#pragma once
// A minimal ROS bag v2 writer for tests (one chunk, LaserScan messages).
#include <bzlib.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace hamon::test {

inline void put_u32(std::string& s, std::uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); }
inline void put_u64(std::string& s, std::uint64_t v) { s.append(reinterpret_cast<const char*>(&v), 8); }
inline void put_f32(std::string& s, float v) { s.append(reinterpret_cast<const char*>(&v), 4); }
inline std::string field(const std::string& name, const std::string& value) {
  std::string f;
  put_u32(f, std::uint32_t(name.size() + 1 + value.size()));
  return f + name + "=" + value;
}
template <class T>
std::string bin(T v) {
  return std::string(reinterpret_cast<const char*>(&v), sizeof v);
}
inline std::string record(const std::string& header, const std::string& data) {
  std::string r;
  put_u32(r, std::uint32_t(header.size()));
  r += header;
  put_u32(r, std::uint32_t(data.size()));
  return r + data;
}
inline std::string laser_scan_bytes(std::uint32_t seq, const std::vector<float>& ranges) {
  std::string m;
  put_u32(m, seq);
  put_u32(m, 100 + seq);
  put_u32(m, 0);
  put_u32(m, 5);
  m += "laser";
  for (float v : {-1.0f, 1.0f, 0.01f, 0.f, 0.1f, 0.05f, 20.f}) put_f32(m, v);
  put_u32(m, std::uint32_t(ranges.size()));
  for (float r : ranges) put_f32(m, r);
  put_u32(m, 0);
  return m;
}

/// A bag with `n` LaserScan messages on /scan, chunk compression "none", "bz2" or "lz4" (stored raw, marked lz4).
inline std::string make_bag(int n, const std::string& compression) {
  const std::string conn_data = field("topic", "/scan") + field("type", "sensor_msgs/LaserScan") + field("md5sum", "90c7ef2dc6895d81024acba2ac42f369");
  const std::string conn_rec = record(field("op", bin<std::uint8_t>(7)) + field("conn", bin<std::uint32_t>(0)) + field("topic", "/scan"), conn_data);
  std::string plain = conn_rec, index_data;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t t = (std::uint64_t(i) << 32) | 1000u;  // sec = 1000, nsec = i
    put_u64(index_data, t);
    put_u32(index_data, std::uint32_t(plain.size()));
    plain += record(field("op", bin<std::uint8_t>(2)) + field("conn", bin<std::uint32_t>(0)) + field("time", bin(t)),
                    laser_scan_bytes(std::uint32_t(i), {1.f + 0.1f * float(i), 2.f, 3.f}));
  }
  std::string chunk_data = plain;
  if (compression == "bz2") {
    std::vector<char> out(plain.size() * 2 + 600);
    unsigned len = unsigned(out.size());
    BZ2_bzBuffToBuffCompress(out.data(), &len, plain.data(), unsigned(plain.size()), 9, 0, 0);
    chunk_data.assign(out.data(), len);
  }
  std::string file = "#ROSBAG V2.0\n";
  const std::size_t header_pos = file.size();
  const std::size_t chunk_pos = header_pos + 4096;
  std::string chunk = record(field("op", bin<std::uint8_t>(5)) + field("compression", compression) + field("size", bin<std::uint32_t>(std::uint32_t(plain.size()))), chunk_data);
  std::string idx = record(field("op", bin<std::uint8_t>(4)) + field("ver", bin<std::uint32_t>(1)) + field("conn", bin<std::uint32_t>(0)) +
                               field("count", bin<std::uint32_t>(std::uint32_t(n))), index_data);
  const std::size_t index_pos = chunk_pos + chunk.size() + idx.size();
  std::string ci_data;
  put_u32(ci_data, 0);
  put_u32(ci_data, std::uint32_t(n));
  const std::string chunk_info = record(field("op", bin<std::uint8_t>(6)) + field("ver", bin<std::uint32_t>(1)) + field("chunk_pos", bin<std::uint64_t>(chunk_pos)) +
                                            field("start_time", bin<std::uint64_t>(1000)) + field("end_time", bin<std::uint64_t>(1000)) +
                                            field("count", bin<std::uint32_t>(1)), ci_data);
  std::string bh = field("op", bin<std::uint8_t>(3)) + field("index_pos", bin<std::uint64_t>(index_pos)) + field("conn_count", bin<std::uint32_t>(1)) +
                   field("chunk_count", bin<std::uint32_t>(1));
  const std::size_t pad = 4096 - 8 - bh.size();
  file += record(bh, std::string(pad, ' '));
  file += chunk + idx + conn_rec + chunk_info;
  return file;
}

}  // namespace hamon::test
