#pragma once
/// \file
/// A reader for ROS1 bag files, format version 2.0, with no ROS installation
/// (seed 3.6 data: the laser leg bags). It reads the bag header, the index
/// (connection and chunk-info records at `index_pos`), then chunk by chunk
/// the message-data records, checking every chunk's message count against
/// the chunk-info and index-data records. Chunks may be uncompressed or
/// bzip2 (libbz2: link `BZip2::BZip2`); lz4 chunks are read when the program
/// defines HAMON_ROSBAG_LZ4 and links liblz4, and are refused with a clear
/// FileError otherwise. Decoders for `sensor_msgs/LaserScan` and
/// `geometry_msgs/PoseArray` are provided.
///
/// A truncated, corrupted or foreign file throws hamon::FileError naming the
/// file and the byte offset; every length is checked against the bytes left,
/// so a bad file can neither crash the reader nor make it loop.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/forest/detail/bzip2.hpp"

#if defined(HAMON_ROSBAG_LZ4)
#include <lz4frame.h>
#endif

namespace hamon::io {

/// ROS time: seconds and nanoseconds since the epoch.
struct RosTime {
  std::uint32_t sec = 0, nsec = 0;
  [[nodiscard]] double seconds() const { return double(sec) + 1e-9 * double(nsec); }
  friend auto operator<=>(const RosTime&, const RosTime&) = default;
};

/// std_msgs/Header.
struct RosHeader {
  std::uint32_t seq = 0;
  RosTime stamp;
  std::string frame_id;
};

/// sensor_msgs/LaserScan (angles in radians, ranges in metres).
struct LaserScanMsg {
  RosHeader header;
  float angle_min = 0, angle_max = 0, angle_increment = 0, time_increment = 0, scan_time = 0, range_min = 0, range_max = 0;
  std::vector<float> ranges, intensities;
};

/// geometry_msgs/Pose.
struct PoseMsg {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

/// geometry_msgs/PoseArray.
struct PoseArrayMsg {
  RosHeader header;
  std::vector<PoseMsg> poses;
};

/// A connection (topic) of the bag.
struct BagConnection {
  std::uint32_t id = 0;
  std::string topic, type, md5sum, message_definition;
};

/// One message as stored: its connection, receive time and serialised bytes.
struct BagMessageView {
  const BagConnection* connection = nullptr;
  RosTime time;
  const char* data = nullptr;
  std::size_t size = 0;
};

/// A decoded message with the bag's receive time.
template <class Msg>
struct Stamped {
  RosTime time;
  Msg msg;
};

namespace detail {

/// Bounds-checked little-endian reads from a byte range.
class ByteCursor {
 public:
  ByteCursor(const char* b, std::size_t n, const std::filesystem::path& path, std::string what)
      : b_(b), p_(b), e_(b + n), path_(path), what_(std::move(what)) {}
  [[nodiscard]] std::size_t left() const { return std::size_t(e_ - p_); }
  [[nodiscard]] std::size_t pos() const { return std::size_t(p_ - b_); }
  void need(std::size_t n) const {
    if (n > left())
      throw FileError(path_, what_ + ": needs " + std::to_string(n) + " more bytes at offset " + std::to_string(pos()) + ", " +
                                 std::to_string(left()) + " left (truncated or corrupt)");
  }
  template <class T>
  T pod() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
    return v;
  }
  const char* take(std::size_t n) {
    need(n);
    const char* r = p_;
    p_ += n;
    return r;
  }
  std::string string() {
    const auto n = pod<std::uint32_t>();
    const char* s = take(n);
    return {s, n};
  }
  template <class T>
  std::vector<T> array() {
    const auto n = pod<std::uint32_t>();
    need(std::size_t(n) * sizeof(T));
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), take(std::size_t(n) * sizeof(T)), std::size_t(n) * sizeof(T));
    return v;
  }

 private:
  const char* b_;
  const char* p_;
  const char* e_;
  const std::filesystem::path& path_;
  std::string what_;
};

/// The fields of a record header (`name=value` with binary values).
class RecordHeader {
 public:
  RecordHeader(const char* b, std::size_t n, const std::filesystem::path& path, std::size_t offset) : path_(path), offset_(offset) {
    ByteCursor c(b, n, path, "record header at offset " + std::to_string(offset));
    while (c.left() > 0) {
      const auto len = c.pod<std::uint32_t>();
      const char* f = c.take(len);
      const void* eq = std::memchr(f, '=', len);
      if (!eq) throw FileError(path, "record header field without '=' at offset " + std::to_string(offset));
      const auto k = std::size_t(static_cast<const char*>(eq) - f);
      fields_.emplace(std::string(f, k), std::string(f + k + 1, len - k - 1));
    }
  }
  [[nodiscard]] bool has(const std::string& k) const { return fields_.count(k) != 0; }
  [[nodiscard]] const std::string& str(const std::string& k) const {
    auto it = fields_.find(k);
    if (it == fields_.end()) throw FileError(path_, "record at offset " + std::to_string(offset_) + " lacks header field '" + k + "'");
    return it->second;
  }
  template <class T>
  [[nodiscard]] T num(const std::string& k) const {
    const auto& s = str(k);
    if (s.size() != sizeof(T))
      throw FileError(path_, "header field '" + k + "' at offset " + std::to_string(offset_) + " has " + std::to_string(s.size()) +
                                 " bytes, expected " + std::to_string(sizeof(T)));
    T v;
    std::memcpy(&v, s.data(), sizeof(T));
    return v;
  }
  [[nodiscard]] std::uint8_t op() const { return num<std::uint8_t>("op"); }
  [[nodiscard]] RosTime time(const std::string& k) const {
    const auto v = num<std::uint64_t>(k);
    return {std::uint32_t(v & 0xffffffffu), std::uint32_t(v >> 32)};
  }

 private:
  std::map<std::string, std::string> fields_;
  const std::filesystem::path& path_;
  std::size_t offset_;
};

inline RosHeader read_ros_header(ByteCursor& c) {
  RosHeader h;
  h.seq = c.pod<std::uint32_t>();
  h.stamp.sec = c.pod<std::uint32_t>();
  h.stamp.nsec = c.pod<std::uint32_t>();
  h.frame_id = c.string();
  return h;
}

}  // namespace detail

/// Op codes of bag v2 records.
enum class BagOp : std::uint8_t { MessageData = 0x02, BagHeader = 0x03, IndexData = 0x04, Chunk = 0x05, ChunkInfo = 0x06, Connection = 0x07 };

/// An open ROS1 bag (v2.0). Reads the index on open, messages on demand.
class RosBag {
 public:
  struct ChunkInfo {
    std::uint64_t position = 0;
    RosTime start, end;
    std::map<std::uint32_t, std::uint32_t> counts;  ///< messages per connection
  };

  explicit RosBag(const std::filesystem::path& path) : path_(path) {
    in_.open(path, std::ios::binary);
    if (!in_) throw FileError(path, "cannot open ROS bag");
    std::error_code ec;
    size_ = std::filesystem::file_size(path, ec);
    if (ec) throw FileError(path, "cannot determine file size");
    char magic[13];
    read_at(0, magic, 13, "version line");
    if (std::memcmp(magic, "#ROSBAG V2.0\n", 13) != 0) {
      if (std::memcmp(magic, "#ROSBAG V", 9) == 0) throw FileError(path, "unsupported ROS bag version (only V2.0 is read)");
      throw FileError(path, "not a ROS bag (no '#ROSBAG V2.0' line)");
    }
    Record hdr = read_record(13);
    if (hdr.header.op() != std::uint8_t(BagOp::BagHeader)) throw FileError(path, "first record is not a bag header");
    const auto index_pos = hdr.header.num<std::uint64_t>("index_pos");
    const auto conn_count = hdr.header.num<std::uint32_t>("conn_count");
    const auto chunk_count = hdr.header.num<std::uint32_t>("chunk_count");
    if (index_pos == 0) throw FileError(path, "bag is not indexed (index_pos 0: recording was interrupted; run 'rosbag reindex')");
    if (index_pos >= size_ || index_pos < hdr.end)
      throw FileError(path, "index position " + std::to_string(index_pos) + " outside the file of " + std::to_string(size_) + " bytes (truncated?)");
    std::uint64_t pos = index_pos;
    for (std::uint32_t i = 0; i < conn_count; ++i) {
      Record r = read_record(pos);
      if (r.header.op() != std::uint8_t(BagOp::Connection))
        throw FileError(path, "expected connection record " + std::to_string(i) + " at offset " + std::to_string(pos));
      add_connection(r);
      pos = r.end;
    }
    for (std::uint32_t i = 0; i < chunk_count; ++i) {
      Record r = read_record(pos);
      if (r.header.op() != std::uint8_t(BagOp::ChunkInfo))
        throw FileError(path, "expected chunk info record " + std::to_string(i) + " at offset " + std::to_string(pos));
      ChunkInfo ci;
      if (r.header.num<std::uint32_t>("ver") != 1) throw FileError(path, "unsupported chunk info version");
      ci.position = r.header.num<std::uint64_t>("chunk_pos");
      ci.start = r.header.time("start_time");
      ci.end = r.header.time("end_time");
      const auto count = r.header.num<std::uint32_t>("count");
      detail::ByteCursor c(r.data.data(), r.data.size(), path, "chunk info data");
      if (std::size_t(count) * 8 != r.data.size()) throw FileError(path, "chunk info count disagrees with its data size");
      for (std::uint32_t k = 0; k < count; ++k) {
        const auto conn = c.pod<std::uint32_t>();
        ci.counts[conn] += c.pod<std::uint32_t>();
        if (!connection(conn)) throw FileError(path, "chunk info refers to unknown connection " + std::to_string(conn));
      }
      if (ci.position < hdr.end || ci.position >= index_pos) throw FileError(path, "chunk position " + std::to_string(ci.position) + " outside the data section");
      chunks_.push_back(std::move(ci));
      pos = r.end;
    }
  }

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  [[nodiscard]] const std::vector<BagConnection>& connections() const noexcept { return connections_; }
  [[nodiscard]] const std::vector<ChunkInfo>& chunks() const noexcept { return chunks_; }
  [[nodiscard]] const BagConnection* connection(std::uint32_t id) const {
    for (const auto& c : connections_)
      if (c.id == id) return &c;
    return nullptr;
  }
  /// Messages per topic according to the index.
  [[nodiscard]] std::map<std::string, std::size_t> message_counts() const {
    std::map<std::string, std::size_t> m;
    for (const auto& ch : chunks_)
      for (const auto& [conn, n] : ch.counts) m[connection(conn)->topic] += n;
    return m;
  }
  /// The type of a topic ("" when absent).
  [[nodiscard]] std::string topic_type(std::string_view topic) const {
    for (const auto& c : connections_)
      if (c.topic == topic) return c.type;
    return {};
  }

  /// Calls fn(BagMessageView) for every message on `topics` (all when empty),
  /// chunk by chunk in file order, messages in their stored order.
  void for_each_message(const std::vector<std::string>& topics, const std::function<void(const BagMessageView&)>& fn) {
    for (const auto& ci : chunks_) {
      Record chunk = read_record(ci.position);
      if (chunk.header.op() != std::uint8_t(BagOp::Chunk)) throw FileError(path_, "no chunk record at offset " + std::to_string(ci.position));
      const std::string& comp = chunk.header.str("compression");
      const auto usize = chunk.header.num<std::uint32_t>("size");
      std::vector<char> plain = decompress(comp, chunk.data, usize, ci.position);
      std::map<std::uint32_t, std::uint32_t> found;
      std::size_t p = 0;
      while (p < plain.size()) {
        detail::ByteCursor c(plain.data() + p, plain.size() - p, path_, "record in chunk at offset " + std::to_string(ci.position));
        const auto hl = c.pod<std::uint32_t>();
        const char* h = c.take(hl);
        const auto dl = c.pod<std::uint32_t>();
        const char* d = c.take(dl);
        detail::RecordHeader rh(h, hl, path_, ci.position);
        const auto op = rh.op();
        if (op == std::uint8_t(BagOp::MessageData)) {
          const auto conn = rh.num<std::uint32_t>("conn");
          const BagConnection* bc = connection(conn);
          if (!bc) throw FileError(path_, "message on unknown connection " + std::to_string(conn) + " in chunk at offset " + std::to_string(ci.position));
          ++found[conn];
          if (topics.empty() || std::find(topics.begin(), topics.end(), bc->topic) != topics.end())
            fn(BagMessageView{bc, rh.time("time"), d, dl});
        } else if (op != std::uint8_t(BagOp::Connection)) {
          throw FileError(path_, "unexpected record op " + std::to_string(op) + " inside chunk at offset " + std::to_string(ci.position));
        }
        p += c.pos();
      }
      if (found != ci.counts)
        throw FileError(path_, "chunk at offset " + std::to_string(ci.position) + " holds other messages than its index says (corrupt)");
      // The index-data records after the chunk must agree too.
      std::uint64_t pos = chunk.end;
      std::map<std::uint32_t, std::uint32_t> indexed;
      for (std::size_t k = 0; k < ci.counts.size(); ++k) {
        Record r = read_record(pos);
        if (r.header.op() != std::uint8_t(BagOp::IndexData)) throw FileError(path_, "expected index data record at offset " + std::to_string(pos));
        indexed[r.header.num<std::uint32_t>("conn")] += r.header.num<std::uint32_t>("count");
        if (std::size_t(r.header.num<std::uint32_t>("count")) * 12 != r.data.size()) throw FileError(path_, "index data count disagrees with its size");
        pos = r.end;
      }
      if (indexed != ci.counts) throw FileError(path_, "index data after chunk at offset " + std::to_string(ci.position) + " disagrees with the chunk info");
    }
  }

  /// All LaserScan messages of a topic, sorted by receive time.
  std::vector<Stamped<LaserScanMsg>> read_laser_scans(const std::string& topic) {
    check_type(topic, "sensor_msgs/LaserScan");
    std::vector<Stamped<LaserScanMsg>> out;
    for_each_message({topic}, [&](const BagMessageView& m) { out.push_back({m.time, decode_laser_scan(m)}); });
    std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.time < b.time; });
    return out;
  }
  /// All PoseArray messages of a topic, sorted by receive time.
  std::vector<Stamped<PoseArrayMsg>> read_pose_arrays(const std::string& topic) {
    check_type(topic, "geometry_msgs/PoseArray");
    std::vector<Stamped<PoseArrayMsg>> out;
    for_each_message({topic}, [&](const BagMessageView& m) { out.push_back({m.time, decode_pose_array(m)}); });
    std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.time < b.time; });
    return out;
  }

  /// Decodes a serialised sensor_msgs/LaserScan.
  [[nodiscard]] LaserScanMsg decode_laser_scan(const BagMessageView& m) const {
    detail::ByteCursor c(m.data, m.size, path_, "LaserScan on " + m.connection->topic);
    LaserScanMsg s;
    s.header = detail::read_ros_header(c);
    s.angle_min = c.pod<float>();
    s.angle_max = c.pod<float>();
    s.angle_increment = c.pod<float>();
    s.time_increment = c.pod<float>();
    s.scan_time = c.pod<float>();
    s.range_min = c.pod<float>();
    s.range_max = c.pod<float>();
    s.ranges = c.array<float>();
    s.intensities = c.array<float>();
    return s;
  }
  /// Decodes a serialised geometry_msgs/PoseArray.
  [[nodiscard]] PoseArrayMsg decode_pose_array(const BagMessageView& m) const {
    detail::ByteCursor c(m.data, m.size, path_, "PoseArray on " + m.connection->topic);
    PoseArrayMsg a;
    a.header = detail::read_ros_header(c);
    const auto n = c.pod<std::uint32_t>();
    c.need(std::size_t(n) * 56);
    a.poses.resize(n);
    for (auto& p : a.poses) {
      for (int k = 0; k < 3; ++k) p.position[k] = c.pod<double>();
      const double x = c.pod<double>(), y = c.pod<double>(), z = c.pod<double>(), w = c.pod<double>();
      p.orientation = Eigen::Quaterniond(w, x, y, z);
    }
    return a;
  }

 private:
  struct Record {
    detail::RecordHeader header;
    std::vector<char> data;
    std::uint64_t end;
  };

  void read_at(std::uint64_t pos, char* dst, std::size_t n, const char* what) {
    if (pos > size_ || n > size_ - pos)
      throw FileError(path_, std::string("truncated: ") + what + " at offset " + std::to_string(pos) + " needs " + std::to_string(n) +
                                 " bytes, the file has " + std::to_string(size_));
    in_.clear();
    in_.seekg(std::streamoff(pos));
    in_.read(dst, std::streamsize(n));
    if (std::size_t(in_.gcount()) != n) throw FileError(path_, std::string("read failed: ") + what);
  }
  Record read_record(std::uint64_t pos) {
    std::uint32_t hl = 0, dl = 0;
    read_at(pos, reinterpret_cast<char*>(&hl), 4, "record header length");
    if (hl > (1u << 24)) throw FileError(path_, "implausible record header length " + std::to_string(hl) + " at offset " + std::to_string(pos));
    if (pos + 8 + hl > size_) throw FileError(path_, "truncated: record header at offset " + std::to_string(pos) + " runs past the end of the file");
    std::vector<char> h(hl);
    read_at(pos + 4, h.data(), hl, "record header");
    read_at(pos + 4 + hl, reinterpret_cast<char*>(&dl), 4, "record data length");
    if (pos + 8 + hl + std::uint64_t(dl) > size_)
      throw FileError(path_, "truncated: record data at offset " + std::to_string(pos) + " (" + std::to_string(dl) + " bytes) runs past the end of the file");
    std::vector<char> d(dl);
    read_at(pos + 8 + hl, d.data(), dl, "record data");
    return Record{detail::RecordHeader(h.data(), h.size(), path_, pos), std::move(d), pos + 8 + hl + dl};
  }
  void add_connection(const Record& r) {
    BagConnection c;
    c.id = r.header.num<std::uint32_t>("conn");
    c.topic = r.header.str("topic");
    detail::RecordHeader f(r.data.data(), r.data.size(), path_, r.end);
    c.type = f.str("type");
    c.md5sum = f.has("md5sum") ? f.str("md5sum") : "";
    c.message_definition = f.has("message_definition") ? f.str("message_definition") : "";
    if (connection(c.id)) throw FileError(path_, "duplicate connection id " + std::to_string(c.id));
    connections_.push_back(std::move(c));
  }
  void check_type(const std::string& topic, const std::string& type) const {
    const auto t = topic_type(topic);
    if (t.empty()) throw FileError(path_, "no topic '" + topic + "' in the bag");
    if (t != type) throw FileError(path_, "topic '" + topic + "' has type " + t + ", expected " + type);
  }
  std::vector<char> decompress(const std::string& comp, const std::vector<char>& data, std::uint32_t usize, std::uint64_t pos) const {
    if (comp == "none") {
      if (data.size() != usize) throw FileError(path_, "uncompressed chunk at offset " + std::to_string(pos) + " has a size other than declared");
      return data;
    }
    if (comp == "bz2") {
      if (usize > (1u << 30) || usize / 2000 > data.size() + 1)
        throw FileError(path_, "bz2 chunk at offset " + std::to_string(pos) + " declares an implausible size " + std::to_string(usize));
      auto out = forest::detail::bunzip2(data.data(), data.size(), path_, usize);
      if (out.size() != usize) throw FileError(path_, "bz2 chunk at offset " + std::to_string(pos) + " decompresses to a size other than declared");
      return out;
    }
    if (comp == "lz4") {
#if defined(HAMON_ROSBAG_LZ4)
      if (usize > (1u << 30) || usize / 300 > data.size() + 1)
        throw FileError(path_, "lz4 chunk at offset " + std::to_string(pos) + " declares an implausible size " + std::to_string(usize));
      std::vector<char> out(usize);
      LZ4F_dctx* ctx = nullptr;
      if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) throw FileError(path_, "cannot create lz4 context");
      std::size_t src_left = data.size(), dst_done = 0, src_done = 0;
      std::size_t rc = 1;
      while (rc != 0 && src_done < data.size()) {
        std::size_t dst_n = out.size() - dst_done, src_n = data.size() - src_done;
        rc = LZ4F_decompress(ctx, out.data() + dst_done, &dst_n, data.data() + src_done, &src_n, nullptr);
        if (LZ4F_isError(rc)) {
          LZ4F_freeDecompressionContext(ctx);
          throw FileError(path_, std::string("corrupt lz4 chunk: ") + LZ4F_getErrorName(rc));
        }
        if (dst_n == 0 && src_n == 0) break;
        dst_done += dst_n;
        src_done += src_n;
      }
      (void)src_left;
      LZ4F_freeDecompressionContext(ctx);
      if (dst_done != usize) throw FileError(path_, "lz4 chunk at offset " + std::to_string(pos) + " decompresses to a size other than declared");
      return out;
#else
      throw FileError(path_, "lz4-compressed chunk at offset " + std::to_string(pos) +
                                 ": this build reads lz4 bags only with HAMON_ROSBAG_LZ4 and liblz4 (or run 'rosbag decompress')");
#endif
    }
    throw FileError(path_, "unknown chunk compression '" + comp + "' at offset " + std::to_string(pos));
  }

  std::filesystem::path path_;
  std::ifstream in_;
  std::uint64_t size_ = 0;
  std::vector<BagConnection> connections_;
  std::vector<ChunkInfo> chunks_;
};

}  // namespace hamon::io
