#pragma once
// Helpers shared by the identify tests.
#include <cstdlib>
#include <filesystem>

#include "test_support.hpp"

namespace hamon::test {

/// The face-api model folder ($HAMON_FACE_MODEL_DIR or the CMake default),
/// or an empty path (with a message) when scripts/setup.d/face-models.sh
/// has not been run.
inline std::filesystem::path face_models_or_skip() {
  std::filesystem::path p = HAMON_FACE_MODEL_DIR;
  if (const char* env = std::getenv("HAMON_FACE_MODEL_DIR"); env && *env) p = env;
  if (!std::filesystem::exists(p / "face_recognition_model.bin")) {
    MESSAGE("skipped: face models absent in " << p.string() << " (run scripts/setup.d/face-models.sh)");
    return {};
  }
  return p;
}

}  // namespace hamon::test

#define HAMON_REQUIRE_FACE_MODELS(var)                    \
  const auto var = ::hamon::test::face_models_or_skip(); \
  if (var.empty()) return
