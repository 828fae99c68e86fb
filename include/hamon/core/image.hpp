#pragma once
/// \file
/// Images: an owning `Image<T>` and a non-owning `ImageView<T>` (row-major,
/// explicit row stride), with Eigen maps over arithmetic pixels so that no
/// pixel is copied between hamon, Eigen and OpenCV (see io/opencv_image.hpp).
/// Raw depth is `uint16_t` millimetres with 0 = no reading; metric depth is
/// `float` metres with 0 or NaN = no reading.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "hamon/core/assert.hpp"

namespace hamon {

/// An 8-bit RGB pixel.
struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8&, const Rgb8&) = default;
};
static_assert(sizeof(Rgb8) == 3, "Rgb8 must be packed to map OpenCV CV_8UC3 buffers");

/// A non-owning view of a row-major image; `T` may be const.
template <class T>
class ImageView {
 public:
  using value_type = std::remove_const_t<T>;

  ImageView() = default;
  /// `stride` is the distance between rows in elements (>= width).
  ImageView(T* data, int width, int height, std::ptrdiff_t stride = -1)
      : data_(data), width_(width), height_(height), stride_(stride < 0 ? width : stride) {
    HAMON_ASSERT(width >= 0 && height >= 0, "negative image size " << width << 'x' << height);
    HAMON_ASSERT(stride_ >= width_, "row stride " << stride_ << " below width " << width_);
    HAMON_ASSERT(data != nullptr || width * height == 0, "null pixel buffer");
  }
  /// A mutable view converts to a const view.
  template <class U, class = std::enable_if_t<std::is_same_v<const U, T> && !std::is_same_v<U, T>>>
  ImageView(const ImageView<U>& o) : ImageView(o.data(), o.width(), o.height(), o.stride()) {}

  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }
  [[nodiscard]] std::ptrdiff_t stride() const noexcept { return stride_; }
  [[nodiscard]] bool empty() const noexcept { return width_ == 0 || height_ == 0; }
  [[nodiscard]] std::size_t size() const noexcept { return std::size_t(width_) * std::size_t(height_); }
  [[nodiscard]] T* data() const noexcept { return data_; }
  [[nodiscard]] T* row(int v) const noexcept { return data_ + v * stride_; }
  /// Pixel at column u, row v (no bounds check; see `at`).
  [[nodiscard]] T& operator()(int u, int v) const noexcept { return data_[v * stride_ + u]; }
  [[nodiscard]] T& at(int u, int v) const {
    HAMON_ASSERT(u >= 0 && v >= 0 && u < width_ && v < height_,
                 "pixel (" << u << ',' << v << ") outside " << width_ << 'x' << height_);
    return (*this)(u, v);
  }
  [[nodiscard]] bool contains(int u, int v) const noexcept {
    return u >= 0 && v >= 0 && u < width_ && v < height_;
  }

  /// An Eigen map (rows = height, cols = width) over the same pixels.
  [[nodiscard]] auto eigen() const {
    static_assert(std::is_arithmetic_v<value_type>, "Eigen maps need arithmetic pixels");
    using Mat = Eigen::Matrix<value_type, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    using MapT = std::conditional_t<std::is_const_v<T>, const Mat, Mat>;
    return Eigen::Map<MapT, Eigen::Unaligned, Eigen::OuterStride<>>(data_, height_, width_,
                                                                     Eigen::OuterStride<>(stride_));
  }

 private:
  T* data_ = nullptr;
  int width_ = 0, height_ = 0;
  std::ptrdiff_t stride_ = 0;
};

/// An owning, contiguous row-major image.
template <class T>
class Image {
 public:
  using value_type = T;
  Image() = default;
  Image(int width, int height, const T& fill = T{})
      : width_(width), height_(height), pixels_(std::size_t(width) * std::size_t(height), fill) {
    HAMON_ASSERT(width >= 0 && height >= 0, "negative image size " << width << 'x' << height);
  }
  /// Deep copy of a view.
  template <class U>
  explicit Image(const ImageView<U>& v) : Image(v.width(), v.height()) {
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x) (*this)(x, y) = v(x, y);
  }

  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }
  [[nodiscard]] bool empty() const noexcept { return pixels_.empty(); }
  [[nodiscard]] std::size_t size() const noexcept { return pixels_.size(); }
  [[nodiscard]] T* data() noexcept { return pixels_.data(); }
  [[nodiscard]] const T* data() const noexcept { return pixels_.data(); }
  [[nodiscard]] T& operator()(int u, int v) noexcept { return pixels_[std::size_t(v) * width_ + u]; }
  [[nodiscard]] const T& operator()(int u, int v) const noexcept {
    return pixels_[std::size_t(v) * width_ + u];
  }
  [[nodiscard]] bool contains(int u, int v) const noexcept {
    return u >= 0 && v >= 0 && u < width_ && v < height_;
  }
  void fill(const T& value) { std::fill(pixels_.begin(), pixels_.end(), value); }
  [[nodiscard]] std::vector<T>& pixels() noexcept { return pixels_; }
  [[nodiscard]] const std::vector<T>& pixels() const noexcept { return pixels_; }

  [[nodiscard]] ImageView<T> view() noexcept { return {data(), width_, height_}; }
  [[nodiscard]] ImageView<const T> view() const noexcept { return {data(), width_, height_}; }
  operator ImageView<T>() noexcept { return view(); }
  operator ImageView<const T>() const noexcept { return view(); }
  [[nodiscard]] auto eigen() noexcept { return view().eigen(); }
  [[nodiscard]] auto eigen() const noexcept { return view().eigen(); }

 private:
  int width_ = 0, height_ = 0;
  std::vector<T> pixels_;
};

using DepthImageMm = Image<std::uint16_t>;        ///< raw depth, millimetres, 0 = none
using DepthViewMm = ImageView<const std::uint16_t>;
using DepthImageM = Image<float>;                 ///< metric depth, metres, 0/NaN = none
using DepthViewM = ImageView<const float>;
using ColorImage = Image<Rgb8>;
using ColorView = ImageView<const Rgb8>;
using Mask = Image<std::uint8_t>;                 ///< 0 = background, non-zero = foreground
using MaskView = ImageView<const std::uint8_t>;
using LabelImage = Image<std::uint8_t>;           ///< per-pixel class labels

/// Raw millimetre depth to metres (0 stays 0).
inline DepthImageM depth_to_metres(DepthViewMm depth_mm) {
  DepthImageM out(depth_mm.width(), depth_mm.height());
  for (int v = 0; v < depth_mm.height(); ++v) {
    const auto* in = depth_mm.row(v);
    for (int u = 0; u < depth_mm.width(); ++u) out(u, v) = 0.001f * float(in[u]);
  }
  return out;
}

/// Number of pixels with a depth reading.
inline std::size_t count_valid_depth(DepthViewMm depth_mm) {
  std::size_t n = 0;
  for (int v = 0; v < depth_mm.height(); ++v) {
    const auto* in = depth_mm.row(v);
    for (int u = 0; u < depth_mm.width(); ++u) n += in[u] != 0;
  }
  return n;
}

}  // namespace hamon
