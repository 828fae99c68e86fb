#pragma once
/// \file
/// hamon's error hierarchy. Bad configuration, files or input data throw a
/// subclass of hamon::Error whose message names the file or field and what was
/// expected. Expected numeric outcomes (no convergence, tracking lost) are
/// statuses in results, never exceptions.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace hamon {

/// Base of every exception hamon throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file is missing, unreadable, truncated or not in the expected format.
class FileError : public Error {
 public:
  FileError(const std::filesystem::path& file, const std::string& what)
      : Error(file.string() + ": " + what), file_(file) {}
  [[nodiscard]] const std::filesystem::path& file() const noexcept { return file_; }

 private:
  std::filesystem::path file_;
};

/// An options struct or configuration file holds a value out of range.
class ConfigError : public Error {
 public:
  ConfigError(const std::string& field, const std::string& expected)
      : Error("invalid option '" + field + "': expected " + expected), field_(field) {}
  [[nodiscard]] const std::string& field() const noexcept { return field_; }

 private:
  std::string field_;
};

/// Input data (a frame, a cloud, a sequence) cannot be processed as given.
class InputError : public Error {
 public:
  using Error::Error;
};

/// A device or external resource failed (no camera, driver error).
class DeviceError : public Error {
 public:
  using Error::Error;
};

/// A broken precondition, thrown by HAMON_ASSERT when HAMON_ASSERT_THROWS is set.
class AssertionError : public Error {
 public:
  using Error::Error;
};

}  // namespace hamon
