#pragma once
/// \file
/// bzip2 decompression through libbz2 (link `BZip2::BZip2` or `-lbz2`), used
/// by the PCL tree reader and the ROS bag reader.
#include <bzlib.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "hamon/core/error.hpp"

namespace hamon::forest::detail {

/// Decompresses a whole bzip2 stream (possibly several concatenated streams).
/// `expected_size`, when non-zero, reserves and caps the output. Corrupt or
/// truncated input throws FileError naming `path`.
inline std::vector<char> bunzip2(const char* data, std::size_t size, const std::filesystem::path& path,
                                 std::size_t expected_size = 0) {
  std::vector<char> out;
  out.resize(expected_size ? expected_size : std::max<std::size_t>(size * 6, 1 << 16));
  std::size_t produced = 0, consumed = 0;
  while (consumed < size) {
    bz_stream s{};
    if (BZ2_bzDecompressInit(&s, 0, 0) != BZ_OK) throw FileError(path, "cannot initialise bzip2 decompressor");
    s.next_in = const_cast<char*>(data + consumed);
    s.avail_in = unsigned(std::min<std::size_t>(size - consumed, 1u << 30));
    int rc = BZ_OK;
    for (;;) {
      if (produced == out.size()) {
        if (expected_size) {
          BZ2_bzDecompressEnd(&s);
          throw FileError(path, "bzip2 data larger than the declared " + std::to_string(expected_size) + " bytes");
        }
        out.resize(out.size() * 2);
      }
      s.next_out = out.data() + produced;
      s.avail_out = unsigned(std::min<std::size_t>(out.size() - produced, 1u << 30));
      const unsigned before_out = s.avail_out;
      const unsigned before_in = s.avail_in;
      rc = BZ2_bzDecompress(&s);
      produced += before_out - s.avail_out;
      consumed += before_in - s.avail_in;
      if (rc == BZ_STREAM_END) break;
      if (rc != BZ_OK) {
        BZ2_bzDecompressEnd(&s);
        throw FileError(path, "corrupt bzip2 data (libbz2 error " + std::to_string(rc) + ")");
      }
      if (s.avail_in == 0 && consumed >= size && s.avail_out != 0) {
        BZ2_bzDecompressEnd(&s);
        throw FileError(path, "truncated bzip2 data");
      }
    }
    BZ2_bzDecompressEnd(&s);
  }
  out.resize(produced);
  return out;
}

/// Reads a whole file into memory.
inline std::vector<char> read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open");
  in.seekg(0, std::ios::end);
  const auto n = std::streamoff(in.tellg());
  if (n < 0) throw FileError(path, "cannot determine size");
  in.seekg(0);
  std::vector<char> buf(static_cast<std::size_t>(n));
  in.read(buf.data(), n);
  if (in.gcount() != n) throw FileError(path, "read failed");
  return buf;
}

}  // namespace hamon::forest::detail
