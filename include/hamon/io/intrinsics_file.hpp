#pragma once
/// \file
/// Intrinsics from a small JSON file: either
/// `{"fx": 525, "fy": 525, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480}`
/// or `{"preset": "kinect_vga"}` (presets: kinect_vga, kinect_qvga, xtion_vga, xtion_qvga).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "hamon/core/error.hpp"
#include "hamon/core/intrinsics.hpp"

namespace hamon::io {

/// The named preset; throws ConfigError for an unknown name.
inline Intrinsics intrinsics_preset(const std::string& name) {
  if (name == "kinect_vga") return Intrinsics::kinect_vga();
  if (name == "kinect_qvga") return Intrinsics::kinect_qvga();
  if (name == "xtion_vga") return Intrinsics::xtion_vga();
  if (name == "xtion_qvga") return Intrinsics::xtion_qvga();
  throw ConfigError("preset", "one of kinect_vga, kinect_qvga, xtion_vga, xtion_qvga (got '" + name + "')");
}

inline Intrinsics intrinsics_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw FileError(where, "expected a JSON object with fx, fy, cx, cy, width, height or preset");
  if (j.contains("preset")) {
    if (!j["preset"].is_string()) throw FileError(where, "field 'preset' must be a string");
    return intrinsics_preset(j["preset"].get<std::string>());
  }
  Intrinsics K;
  auto num = [&](const char* f) {
    if (!j.contains(f) || !j[f].is_number()) throw FileError(where, std::string("field '") + f + "' missing or not a number");
    return j[f].get<double>();
  };
  K.fx = num("fx");
  K.fy = num("fy");
  K.cx = num("cx");
  K.cy = num("cy");
  auto size = [&](const char* f) {  // a whole number of pixels (the cast of anything else is undefined)
    const double v = num(f);
    if (!(v >= 1 && v <= 1 << 20) || v != std::floor(v))
      throw FileError(where, std::string("field '") + f + "' must be a whole number of pixels in [1, 2^20]");
    return static_cast<int>(v);
  };
  K.width = size("width");
  K.height = size("height");
  try {
    K.validate();
  } catch (const ConfigError& e) {
    throw FileError(where, e.what());
  }
  return K;
}

/// Reads an intrinsics JSON file.
inline Intrinsics read_intrinsics(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open intrinsics file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw FileError(path, std::string("not valid JSON: ") + e.what());
  }
  return intrinsics_from_json(j, path.string());
}

inline nlohmann::json to_json(const Intrinsics& K) {
  return {{"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy}, {"width", K.width}, {"height", K.height}};
}

}  // namespace hamon::io
