#pragma once
/// \file
/// Zero-copy adaptors between hamon images and cv::Mat (component hamon::opencv).
#include <opencv2/core.hpp>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"

namespace hamon::io {

namespace detail {
template <class T>
constexpr int cv_type() {
  using U = std::remove_const_t<T>;
  if constexpr (std::is_same_v<U, std::uint8_t>) return CV_8UC1;
  else if constexpr (std::is_same_v<U, std::uint16_t>) return CV_16UC1;
  else if constexpr (std::is_same_v<U, float>) return CV_32FC1;
  else if constexpr (std::is_same_v<U, Rgb8>) return CV_8UC3;
  else if constexpr (std::is_same_v<U, std::int32_t>) return CV_32SC1;
  else static_assert(sizeof(U) == 0, "no OpenCV type for this pixel type");
}
}  // namespace detail

/// A hamon view over a cv::Mat's pixels (no copy). Throws InputError when the
/// Mat's type does not match `T` (e.g. CV_16UC1 for uint16_t depth).
/// Note that an OpenCV colour Mat is usually BGR; Rgb8 views take it as it is.
template <class T>
ImageView<T> view_of(const cv::Mat& m) {
  if (m.empty()) return {};
  if (m.type() != detail::cv_type<T>())
    throw InputError("cv::Mat of type " + cv::typeToString(m.type()) + " where " +
                     cv::typeToString(detail::cv_type<T>()) + " was expected");
  return ImageView<T>(reinterpret_cast<T*>(const_cast<uchar*>(m.data)), m.cols, m.rows,
                      std::ptrdiff_t(m.step1() / std::size_t(m.channels())));
}

/// A cv::Mat header over a hamon view (no copy; the view must outlive it).
template <class T>
cv::Mat mat_of(ImageView<T> v) {
  return cv::Mat(v.height(), v.width(), detail::cv_type<T>(),
                 const_cast<std::remove_const_t<T>*>(v.data()),
                 std::size_t(v.stride()) * sizeof(std::remove_const_t<T>));
}
template <class T>
cv::Mat mat_of(const Image<T>& img) {
  return mat_of(img.view());
}

/// Deep copy of a cv::Mat into a hamon image.
template <class T>
Image<T> image_from(const cv::Mat& m) {
  return Image<T>(view_of<const T>(m));
}

}  // namespace hamon::io
