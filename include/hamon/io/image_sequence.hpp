#pragma once
/// \file
/// A frame source over a folder of depth images (16-bit PNG/TIFF, millimetres)
/// with optional colour images, ordered by name (component hamon::opencv).
///
/// A file whose name contains "depth" is a depth frame; one containing "rgb",
/// "color" or "colour" is colour. A colour file pairs with the depth file whose
/// name is the same once those words are removed (e.g. `frame_1_depth.tiff` and
/// `frame_1_rgb.tiff`). Intrinsics come from `intrinsics.json` in the folder
/// (see intrinsics_file.hpp), else from the option, else Kinect VGA scaled to
/// the image width.
#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>
#include <array>
#include <cctype>
#include <string_view>
#include <string>
#include <vector>

#include "hamon/core/frame.hpp"
#include "hamon/io/image_file.hpp"
#include "hamon/io/intrinsics_file.hpp"

namespace hamon::io {

struct ImageSequenceOptions {
  std::optional<Intrinsics> intrinsics;  ///< overrides intrinsics.json when set
  double fps = 30.0;                     ///< timestamps are index / fps
  bool require_color = false;            ///< throw when a depth frame has no colour partner
};

namespace detail {
inline std::string ascii_lower(std::string s) {
  for (auto& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
/// `name` without every case-insensitive occurrence of `words` (at each
/// position the first word of the list that matches, so list longer
/// spellings first); `found` counts the occurrences.
template <std::size_t N>
std::string erase_words(const std::string& name, const std::array<std::string_view, N>& words, int& found) {
  const std::string low = ascii_lower(name);
  std::string out;
  found = 0;
  for (std::size_t i = 0; i < name.size();) {
    std::size_t len = 0;
    for (auto w : words)
      if (low.compare(i, w.size(), w) == 0) {
        len = w.size();
        break;
      }
    if (len) {
      ++found;
      i += len;
    } else {
      out += name[i++];
    }
  }
  return out;
}
/// Does the file name end in an image extension (any case)?
inline bool has_image_extension(const std::string& name) {
  const std::string ext = ascii_lower(std::filesystem::path(name).extension().string());
  for (std::string_view e : {".png", ".tif", ".tiff", ".pgm", ".ppm", ".jpg", ".jpeg", ".bmp"})
    if (ext == e) return true;
  return false;
}
}  // namespace detail

class ImageSequenceSource {
 public:
  /// Lists the folder; throws FileError when it is missing, not a folder or
  /// holds no depth image.
  explicit ImageSequenceSource(const std::filesystem::path& folder, ImageSequenceOptions opt = {})
      : folder_(folder), opt_(std::move(opt)) {
    std::error_code ec;
    if (!std::filesystem::exists(folder, ec)) throw FileError(folder, "no such folder");
    if (!std::filesystem::is_directory(folder, ec)) throw FileError(folder, "is not a folder");
    if (!(opt_.fps > 0)) throw ConfigError("ImageSequenceOptions::fps", "a positive frame rate");
    // "depth" marks a depth image and "rgb", "color" or "colour" (any case) a
    // colour image; the name without the marker pairs them.
    static constexpr std::array<std::string_view, 1> kDepth = {"depth"};
    static constexpr std::array<std::string_view, 3> kColour = {"colour", "color", "rgb"};
    std::map<std::string, std::filesystem::path> depth, color;
    for (const auto& e : std::filesystem::directory_iterator(folder)) {
      if (!e.is_regular_file()) continue;
      const std::string name = e.path().filename().string();
      if (!detail::has_image_extension(name)) continue;
      int found = 0;
      if (auto key = detail::erase_words(name, kDepth, found); found)
        depth[key] = e.path();
      else if (auto ckey = detail::erase_words(name, kColour, found); found)
        color[ckey] = e.path();
    }
    if (depth.empty())
      throw FileError(folder, "holds no depth image (expected files named *depth*.png or *depth*.tiff)");
    for (const auto& [key, path] : depth) {
      Entry en{path, {}};
      // The pairing key ignores the extension so that depth TIFF pairs with colour PNG.
      const auto stem_key = std::filesystem::path(key).stem().string();
      for (const auto& [ck, cp] : color)
        if (std::filesystem::path(ck).stem().string() == stem_key) en.color = cp;
      if (opt_.require_color && !en.color) throw FileError(path, "has no colour image beside it");
      entries_.push_back(std::move(en));
    }
    if (!opt_.intrinsics && std::filesystem::exists(folder / "intrinsics.json"))
      opt_.intrinsics = read_intrinsics(folder / "intrinsics.json");
  }

  [[nodiscard]] std::size_t size() const noexcept { return entries_.size(); }
  [[nodiscard]] std::size_t position() const noexcept { return next_; }
  void rewind() noexcept { next_ = 0; }

  /// The next frame, or nullopt at the end. Throws FileError/InputError for a
  /// bad file (the caller may catch and skip it: the position has advanced).
  std::optional<Frame> next() {
    if (next_ >= entries_.size()) return std::nullopt;
    const Entry& e = entries_[next_];
    Frame f;
    f.index = std::int64_t(next_);
    f.timestamp_s = double(next_) / opt_.fps;
    f.origin = e.depth.string();
    ++next_;
    f.depth_mm = read_depth_mm(e.depth);
    if (e.color) {
      f.color = read_color(*e.color);
      if (f.color->width() != f.depth_mm.width() || f.color->height() != f.depth_mm.height())
        throw FileError(*e.color, "colour image is " + std::to_string(f.color->width()) + "x" +
                                      std::to_string(f.color->height()) + ", expected the depth size " +
                                      std::to_string(f.depth_mm.width()) + "x" + std::to_string(f.depth_mm.height()));
    }
    f.intrinsics = opt_.intrinsics ? *opt_.intrinsics : Intrinsics::kinect_vga().scaled(f.depth_mm.width() / 640.0);
    if (f.intrinsics.width != f.depth_mm.width() || f.intrinsics.height != f.depth_mm.height())
      throw FileError(e.depth, "depth image is " + std::to_string(f.depth_mm.width()) + "x" +
                                   std::to_string(f.depth_mm.height()) + " but the intrinsics are for " +
                                   std::to_string(f.intrinsics.width) + "x" + std::to_string(f.intrinsics.height));
    return f;
  }

 private:
  struct Entry {
    std::filesystem::path depth;
    std::optional<std::filesystem::path> color;
  };
  std::filesystem::path folder_;
  ImageSequenceOptions opt_;
  std::vector<Entry> entries_;
  std::size_t next_ = 0;
};

}  // namespace hamon::io
