#pragma once
/// \file
/// Binary reading and writing for the action module's saved models (the
/// trained EigenJointsClassifier, seed 6.2). The house style of
/// forest/forest.hpp: magic, version, native little-endian values, an end
/// marker; every count is checked against the bytes left in the file so a
/// truncated or foreign file throws FileError instead of allocating wildly.
#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

#include "hamon/core/error.hpp"

namespace hamon::action::detail {

class ModelWriter {
 public:
  explicit ModelWriter(std::ostream& out) : out_(out) {}
  template <class T>
    requires std::is_trivially_copyable_v<T>
  void pod(const T& v) {
    out_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void bytes(const void* p, std::size_t n) { out_.write(static_cast<const char*>(p), std::streamsize(n)); }
  void ints(const std::vector<int>& v) {
    pod(std::uint32_t(v.size()));
    for (int x : v) pod(std::int32_t(x));
  }
  void string(const std::string& s) {
    pod(std::uint32_t(s.size()));
    bytes(s.data(), s.size());
  }
  /// Any float matrix or vector (Eigen), stored as rows, cols, column-major values.
  template <class M>
  void matrix(const M& m) {
    pod(std::uint64_t(m.rows()));
    pod(std::uint64_t(m.cols()));
    const Eigen::MatrixXf c = m.template cast<float>();
    bytes(c.data(), std::size_t(c.size()) * sizeof(float));
  }

 private:
  std::ostream& out_;
};

class ModelReader {
 public:
  ModelReader(std::istream& in, std::filesystem::path path, std::uint64_t size)
      : in_(in), path_(std::move(path)), left_(size) {}
  void bytes(void* dst, std::size_t n, const char* what) {
    if (n > left_) fail(std::string("truncated file while reading ") + what);
    in_.read(static_cast<char*>(dst), std::streamsize(n));
    if (std::size_t(in_.gcount()) != n) fail(std::string("truncated file while reading ") + what);
    left_ -= n;
  }
  template <class T>
  T pod(const char* what) {
    T v{};
    bytes(&v, sizeof(T), what);
    return v;
  }
  bool boolean(const char* what) {
    const auto b = pod<std::uint8_t>(what);
    if (b > 1) fail(std::string("corrupt boolean ") + what);
    return b == 1;
  }
  /// A count of items of `item_bytes` each that must still fit in the file.
  std::uint64_t count(std::size_t item_bytes, const char* what) {
    const auto n = pod<std::uint64_t>(what);
    if (item_bytes > 0 && n > left_ / item_bytes) fail(std::string("corrupt count of ") + what);
    return n;
  }
  std::vector<int> ints(const char* what) {
    const auto n = pod<std::uint32_t>(what);
    if (n > left_ / 4) fail(std::string("corrupt length of ") + what);
    std::vector<int> v(n);
    for (auto& x : v) x = pod<std::int32_t>(what);
    return v;
  }
  std::string string(const char* what) {
    const auto n = pod<std::uint32_t>(what);
    if (n > left_ || n > (1u << 20)) fail(std::string("corrupt length of ") + what);
    std::string s(n, '\0');
    bytes(s.data(), n, what);
    return s;
  }
  Eigen::MatrixXf matrix(const char* what) {
    const auto r = pod<std::uint64_t>(what), c = pod<std::uint64_t>(what);
    if (r > (1ull << 31) || c > (1ull << 31) || (r * c) > left_ / sizeof(float))
      fail(std::string("corrupt size of ") + what);
    Eigen::MatrixXf m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c));
    bytes(m.data(), std::size_t(m.size()) * sizeof(float), what);
    return m;
  }
  Eigen::VectorXf vector(const char* what) {
    Eigen::MatrixXf m = matrix(what);
    if (m.cols() != 1 && m.size() != 0) fail(std::string("corrupt vector ") + what);
    return Eigen::Map<Eigen::VectorXf>(m.data(), m.size());
  }
  [[noreturn]] void fail(const std::string& what) const { throw FileError(path_, what); }
  [[nodiscard]] std::uint64_t left() const noexcept { return left_; }

 private:
  std::istream& in_;
  std::filesystem::path path_;
  std::uint64_t left_;
};

}  // namespace hamon::action::detail
