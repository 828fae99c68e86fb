#pragma once
/// \file
/// Reading and writing depth and colour image files through OpenCV
/// (component hamon::opencv). Depth files are 16-bit single-channel PNG or
/// TIFF in millimetres; 32-bit float TIFFs are taken as metres.
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/io/opencv_image.hpp"

namespace hamon::io {

namespace detail {
inline cv::Mat imread_checked(const std::filesystem::path& path, int flags) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw FileError(path, "no such file");
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a folder, expected an image file");
  cv::Mat m;
  try {
    m = cv::imread(path.string(), flags);
  } catch (const cv::Exception& e) {
    throw FileError(path, std::string("not a readable image (") + e.what() + ")");
  }
  if (m.empty()) throw FileError(path, "not a readable image (unknown format or truncated file)");
  return m;
}
}  // namespace detail

/// Reads a depth image in millimetres. Throws FileError for a missing or
/// unreadable file, an 8-bit or multi-channel image, or a float image with
/// values that cannot be metres, and InputError when no pixel has depth.
/// In float images NaN and non-positive values become 0 (no reading).
inline DepthImageMm read_depth_mm(const std::filesystem::path& path) {
  const cv::Mat m = detail::imread_checked(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  if (m.channels() != 1)
    throw FileError(path, "has " + std::to_string(m.channels()) +
                              " channels, expected a single-channel 16-bit depth image (millimetres)");
  DepthImageMm out;
  if (m.depth() == CV_16U) {
    out = image_from<std::uint16_t>(m);
  } else if (m.depth() == CV_32F) {
    out = DepthImageMm(m.cols, m.rows);
    for (int v = 0; v < m.rows; ++v)
      for (int u = 0; u < m.cols; ++u) {
        const float z = m.at<float>(v, u);
        if (std::isfinite(z) && z > 0) {
          if (z > 65.535f) throw FileError(path, "float depth " + std::to_string(z) + " at (" +
                                                     std::to_string(u) + "," + std::to_string(v) +
                                                     "), expected metres below 65.5");
          out(u, v) = static_cast<std::uint16_t>(std::lround(z * 1000.0f));
        }
      }
  } else if (m.depth() == CV_8U || m.depth() == CV_8S) {
    throw FileError(path, "is an 8-bit image, expected a 16-bit depth image in millimetres");
  } else {
    throw FileError(path, "has pixel depth " + cv::typeToString(m.type()) +
                              ", expected 16-bit unsigned millimetres or 32-bit float metres");
  }
  if (count_valid_depth(out) == 0) throw InputError(path.string() + ": no pixel has a depth reading (all zero or NaN)");
  return out;
}

/// Reads a colour image as RGB (grey images are expanded).
inline ColorImage read_color(const std::filesystem::path& path) {
  cv::Mat m = detail::imread_checked(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_COLOR);
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  if (m.depth() != CV_8U) throw FileError(path, "expected an 8-bit colour image, found " + cv::typeToString(m.type()));
  cv::Mat rgb;
  cv::cvtColor(m, rgb, cv::COLOR_BGR2RGB);
  return image_from<Rgb8>(rgb);
}

/// Writes any 8-bit grey, RGB or 16-bit grey image (format from the extension).
template <class T>
void write_image(const std::filesystem::path& path, ImageView<const T> img) {
  cv::Mat m = mat_of(img);
  if constexpr (std::is_same_v<std::remove_const_t<T>, Rgb8>) {
    cv::Mat bgr;
    cv::cvtColor(m, bgr, cv::COLOR_RGB2BGR);
    m = bgr;
  }
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), m);
  } catch (const cv::Exception& e) {
    throw FileError(path, std::string("cannot write image: ") + e.what());
  }
  if (!ok) throw FileError(path, "cannot write image (unsupported extension or unwritable folder)");
}
template <class T>
void write_image(const std::filesystem::path& path, const Image<T>& img) {
  write_image<T>(path, img.view());
}

}  // namespace hamon::io
