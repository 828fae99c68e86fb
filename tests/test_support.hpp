#pragma once
// Shared helpers for hamon's tests.
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

#include <unistd.h>

#include <doctest/doctest.h>

namespace hamon::test {

/// Folder of the public data sets, from $HAMON_DATA_DIR or the CMake default.
inline std::filesystem::path data_dir() {
  if (const char* env = std::getenv("HAMON_DATA_DIR"); env && *env) return env;
  return HAMON_DATA_DIR;
}

/// The data subfolder, or an empty path when it is absent (the caller skips).
inline std::filesystem::path data_or_skip(const std::string& sub) {
  auto p = data_dir() / sub;
  if (!std::filesystem::exists(p)) {
    MESSAGE("skipped: data folder " << p.string() << " is absent");
    return {};
  }
  return p;
}

/// A fresh temporary folder for one test.
inline std::filesystem::path temp_dir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("hamon-test-" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

/// A folder of SDF grids shared by every case of this test process (the
/// sdf_cache of TrackerModel and PersonBodyOptions): a case that builds a
/// model of a rig another case built loads its grids (the file names hash
/// the meshes and options). Fresh in each process, removed at exit.
inline const std::filesystem::path& sdf_cache() {
  struct Dir {
    std::filesystem::path path = temp_dir("sdf-cache-" + std::to_string(::getpid()));
    Dir() = default;
    Dir(const Dir&) = delete;
    Dir& operator=(const Dir&) = delete;
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

}  // namespace hamon::test

/// Skips the rest of a test case (with a message) when data is absent.
#define HAMON_REQUIRE_DATA(var, sub)          \
  const auto var = ::hamon::test::data_or_skip(sub); \
  if (var.empty()) return
