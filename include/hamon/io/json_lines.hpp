#pragma once
/// \file
/// A JSON-lines result writer: one JSON object per line, flushed per record.
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "hamon/core/error.hpp"
#include "hamon/core/skeleton.hpp"

namespace hamon::io {

class JsonLinesWriter {
 public:
  explicit JsonLinesWriter(const std::filesystem::path& path) : path_(path) {
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    out_.open(path, std::ios::out | std::ios::trunc);
    if (!out_) throw FileError(path, "cannot open for writing");
  }
  void write(const nlohmann::json& record) {
    out_ << record.dump() << '\n';
    out_.flush();
    if (!out_) throw FileError(path_, "write failed (disk full?)");
    ++count_;
  }
  [[nodiscard]] std::size_t count() const noexcept { return count_; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
  std::ofstream out_;
  std::size_t count_ = 0;
};

/// A skeleton as `{"head": [x, y, z, confidence], ...}` (metres).
inline nlohmann::json to_json(const Skeleton& s) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < kJointCount; ++i)
    j[std::string(kJointNames[i])] = {s.positions[i].x(), s.positions[i].y(), s.positions[i].z(), s.confidence[i]};
  return j;
}

}  // namespace hamon::io
