#pragma once
/// \file
/// A frame from an RGB-D source.
#include <cstdint>
#include <optional>
#include <string>

#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"

namespace hamon {

/// One RGB-D frame: raw depth (mm), optional colour registered to depth, the
/// depth camera's intrinsics, a timestamp and where it came from.
struct Frame {
  DepthImageMm depth_mm;
  std::optional<ColorImage> color;
  Intrinsics intrinsics;
  double timestamp_s = 0;   ///< seconds since the source started
  std::int64_t index = 0;   ///< frame number within its source
  std::string origin;       ///< file name or device URI, for messages
};

/// Status of reading the next frame.
enum class FrameStatus { ok, end_of_stream, timeout, bad_frame };

}  // namespace hamon
