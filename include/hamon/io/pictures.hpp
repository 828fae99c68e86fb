#pragma once
/// \file
/// Pictures for people to look at: depth colour maps, mask and skeleton
/// overlays (component hamon::opencv).
#include <opencv2/imgproc.hpp>
#include <algorithm>
#include <string>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/core/skeleton.hpp"
#include "hamon/io/opencv_image.hpp"

namespace hamon::io {

/// Depth (mm) as an RGB picture with the turbo colour map between `near_mm`
/// and `far_mm`; pixels without depth are black.
inline ColorImage depth_colormap(DepthViewMm depth_mm, int near_mm = 500, int far_mm = 5000) {
  HAMON_ASSERT(far_mm > near_mm, "far_mm " << far_mm << " must exceed near_mm " << near_mm);
  cv::Mat grey(depth_mm.height(), depth_mm.width(), CV_8UC1);
  for (int v = 0; v < depth_mm.height(); ++v)
    for (int u = 0; u < depth_mm.width(); ++u) {
      const int d = depth_mm(u, v);
      grey.at<uchar>(v, u) = d == 0 ? 0 : cv::saturate_cast<uchar>(1 + 254.0 * (d - near_mm) / (far_mm - near_mm));
    }
  cv::Mat bgr;
  cv::applyColorMap(grey, bgr, cv::COLORMAP_TURBO);
  bgr.setTo(cv::Scalar::all(0), grey == 0);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return image_from<Rgb8>(rgb);
}

/// Tints the pixels of `mask` with `color` at opacity `alpha` in place.
inline void overlay_mask(ImageView<Rgb8> img, MaskView mask, Rgb8 color = {0, 255, 0}, float alpha = 0.45f) {
  HAMON_ASSERT(img.width() == mask.width() && img.height() == mask.height(), "mask size differs from image size");
  for (int v = 0; v < img.height(); ++v)
    for (int u = 0; u < img.width(); ++u)
      if (mask(u, v)) {
        auto& p = img(u, v);
        p.r = std::uint8_t(p.r * (1 - alpha) + color.r * alpha);
        p.g = std::uint8_t(p.g * (1 - alpha) + color.g * alpha);
        p.b = std::uint8_t(p.b * (1 - alpha) + color.b * alpha);
      }
}

/// Draws a skeleton (camera-frame joints) projected with `K` onto `img`;
/// unknown joints and bones touching them are skipped.
inline void draw_skeleton(ImageView<Rgb8> img, const Skeleton& s, const Intrinsics& K,
                          Rgb8 color = {255, 255, 0}, int thickness = 2) {
  cv::Mat m = mat_of(img);
  const double sx = double(img.width()) / K.width, sy = double(img.height()) / K.height;
  auto px = [&](Joint j) {
    const Eigen::Vector2f uv = K.project<float>(s[j]);
    return cv::Point(int(std::lround(uv.x() * sx)), int(std::lround(uv.y() * sy)));
  };
  auto ok = [&](Joint j) { return s.known(j) && s[j].z() > 0; };
  const cv::Scalar c(color.r, color.g, color.b);  // the Mat holds RGB
  for (auto [a, b] : kBones)
    if (ok(a) && ok(b)) cv::line(m, px(a), px(b), c, thickness, cv::LINE_AA);
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const auto j = static_cast<Joint>(i);
    if (ok(j)) cv::circle(m, px(j), thickness + 2, c, cv::FILLED, cv::LINE_AA);
  }
}

/// Writes text with a dark outline so it reads on any background.
inline void draw_label(ImageView<Rgb8> img, const std::string& text, int u, int v, Rgb8 color = {255, 255, 255},
                       double scale = 0.5) {
  cv::Mat m = mat_of(img);
  cv::putText(m, text, {u, v}, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(m, text, {u, v}, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(color.r, color.g, color.b), 1, cv::LINE_AA);
}

/// A contact-sheet tile of one frame: the depth colour map (0.5-6 m), the
/// person's mask (white, translucent; none when empty), the skeleton (green;
/// none when null) and lines of text down the top left (the first white, the
/// others yellow). Throws InputError when the mask's size differs from the depth's.
inline ColorImage annotated_frame(DepthViewMm depth_mm, const Intrinsics& K, MaskView mask = {}, const Skeleton* skeleton = nullptr,
                                  const std::vector<std::string>& lines = {}) {
  if (!mask.empty() && (mask.width() != depth_mm.width() || mask.height() != depth_mm.height()))
    throw InputError("annotated_frame: mask " + std::to_string(mask.width()) + "x" + std::to_string(mask.height()) + " differs from depth " +
                     std::to_string(depth_mm.width()) + "x" + std::to_string(depth_mm.height()));
  ColorImage img = depth_colormap(depth_mm, 500, 6000);
  if (!mask.empty()) overlay_mask(img.view(), mask, {255, 255, 255}, 0.35f);
  if (skeleton) draw_skeleton(img.view(), *skeleton, K, {40, 255, 40}, 2);
  for (std::size_t i = 0; i < lines.size(); ++i)
    draw_label(img.view(), lines[i], 4, 14 + 16 * int(i), i == 0 ? Rgb8{255, 255, 255} : Rgb8{255, 255, 0}, 0.42);
  return img;
}

/// Tiles of equal size on a grid, `columns` wide, row by row (a contact
/// sheet of a stream). Throws InputError when the tiles differ in size.
inline ColorImage contact_sheet(const std::vector<ColorImage>& tiles, int columns) {
  if (tiles.empty()) return {};
  if (columns < 1) throw ConfigError("contact_sheet columns", ">= 1");
  const int w = tiles[0].width(), h = tiles[0].height();
  for (const auto& t : tiles)
    if (t.width() != w || t.height() != h) throw InputError("contact_sheet: tiles of different sizes");
  const int cols = std::min<int>(columns, int(tiles.size()));
  const int rows = int((tiles.size() + std::size_t(cols) - 1) / std::size_t(cols));
  ColorImage sheet(w * cols, h * rows, Rgb8{0, 0, 0});
  for (std::size_t k = 0; k < tiles.size(); ++k) {
    const int ox = int(k % std::size_t(cols)) * w, oy = int(k / std::size_t(cols)) * h;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) sheet(ox + u, oy + v) = tiles[k](u, v);
  }
  return sheet;
}

}  // namespace hamon::io
