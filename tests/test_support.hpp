#pragma once
// Shared helpers for hamon's tests.
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <new>
#include <random>
#include <string>
#include <system_error>
#include <typeinfo>
#include <vector>

#include <hamon/core/error.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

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

/// The whole content of a file.
inline std::string file_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  REQUIRE_MESSAGE(in.good(), "cannot read " << file.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const std::filesystem::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  REQUIRE_MESSAGE(out.good(), "cannot write " << file.string());
}

/// Silences this process's stderr while it lives (a library that prints a
/// complaint for each of many bad files a test hands it: libpng, PCL).
class SilencedStderr {
 public:
  SilencedStderr() {
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY);
    REQUIRE(saved_ >= 0);
    REQUIRE(null >= 0);
    ::dup2(null, 2);
    ::close(null);
  }
  ~SilencedStderr() {
    std::fflush(stderr);
    ::dup2(saved_, 2);
    ::close(saved_);
  }
  SilencedStderr(const SilencedStderr&) = delete;
  SilencedStderr& operator=(const SilencedStderr&) = delete;

 private:
  int saved_ = -1;
};

/// How the corrupted copies of a file fared (check_corruptions).
struct CorruptionCounts {
  int truncated = 0, truncated_loaded = 0;  ///< truncated copies, and how many loaded anyway
  int changed = 0, changed_loaded = 0;      ///< copies with bytes overwritten, and how many loaded
};

/// "Bad input is a clear error, never a crash": hands `load` (a callable
/// taking a path) corrupted copies of the valid file `good`: every
/// truncation at `cuts` evenly spaced lengths (and 0, 1 and one byte short),
/// then `changes` copies with 1-4 bytes overwritten at random positions by
/// 0x00, 0xFF or a random value (length and count fields become zero or
/// huge). Each load must return or throw hamon::Error; any other exception
/// (std::bad_alloc from an unchecked length, a library's own exception type)
/// fails the test, and a crash or an out-of-bounds read is caught by the
/// sanitizer build. Returns the counts; the caller decides whether a
/// truncated copy may load (a text format cut at a line end may be valid).
template <class Load>
CorruptionCounts check_corruptions(const std::filesystem::path& good, Load&& load, int cuts = 64, int changes = 256,
                                   std::uint64_t seed = 1) {
  const std::string bytes = file_bytes(good);
  REQUIRE(!bytes.empty());
  const auto bad = good.parent_path() / (good.filename().string() + ".corrupt" + good.extension().string());
  CorruptionCounts n;
  const auto attempt = [&](const std::string& copy, const std::string& what) {
    write_bytes(bad, copy);
    try {
      load(bad);
      return true;
    } catch (const ::hamon::Error&) {
      return false;
    } catch (const std::bad_alloc&) {
      FAIL_CHECK(good.filename().string() << ", " << what << ": std::bad_alloc (an unchecked size)");
    } catch (const std::exception& e) {
      FAIL_CHECK(good.filename().string() << ", " << what << ": " << typeid(e).name() << " (not a hamon::Error): " << e.what());
    }
    return false;
  };
  std::vector<std::size_t> lengths = {0, 1, bytes.size() - 1};
  for (int k = 1; k < cuts; ++k) lengths.push_back(bytes.size() * std::size_t(k) / std::size_t(cuts));
  for (const std::size_t len : lengths) {
    if (len >= bytes.size()) continue;
    ++n.truncated;
    n.truncated_loaded += attempt(bytes.substr(0, len), "cut to " + std::to_string(len) + " of " + std::to_string(bytes.size()) + " bytes");
  }
  std::mt19937_64 rng(seed);
  for (int k = 0; k < changes; ++k) {
    std::string copy = bytes;
    const int count = 1 + int(rng() % 4);
    std::string what = "bytes changed at";
    for (int c = 0; c < count; ++c) {
      const std::size_t at = std::size_t(rng() % copy.size());
      const auto kind = rng() % 3;
      copy[at] = char(kind == 0 ? 0x00 : kind == 1 ? 0xFF : int(rng() % 256));
      what += " " + std::to_string(at);
    }
    ++n.changed;
    n.changed_loaded += attempt(copy, what);
  }
  std::error_code ec;
  std::filesystem::remove(bad, ec);
  return n;
}

}  // namespace hamon::test

/// Skips the rest of a test case (with a message) when data is absent.
#define HAMON_REQUIRE_DATA(var, sub)          \
  const auto var = ::hamon::test::data_or_skip(sub); \
  if (var.empty()) return
