#pragma once
/// \file
/// An affine crop that stays sharp and alias-free when it shrinks a large
/// face: only the needed region is cut out, pre-shrunk by area averaging,
/// then warped bilinearly.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace hamon::identify::detail {

/// `dst` (size x size) = `src` warped by `m` (src pixels -> dst pixels),
/// border pixels replicated.
inline void warp_crop(const cv::Mat& src, const cv::Matx23d& m, int size, cv::Mat& dst) {
  const cv::Matx22d A(m(0, 0), m(0, 1), m(1, 0), m(1, 1));
  const double scale = std::sqrt(std::abs(cv::determinant(A)));
  cv::Matx23d inv;
  cv::invertAffineTransform(m, inv);
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& c : {cv::Vec3d(0, 0, 1), cv::Vec3d(size, 0, 1), cv::Vec3d(0, size, 1), cv::Vec3d(size, size, 1)}) {
    const cv::Vec2d p = inv * c;
    x0 = std::min(x0, p[0]), y0 = std::min(y0, p[1]), x1 = std::max(x1, p[0]), y1 = std::max(y1, p[1]);
  }
  const int bx0 = std::max(0, int(std::floor(x0)) - 2), by0 = std::max(0, int(std::floor(y0)) - 2);
  const int bx1 = std::min(src.cols, int(std::ceil(x1)) + 2), by1 = std::min(src.rows, int(std::ceil(y1)) + 2);
  if (bx1 <= bx0 || by1 <= by0 || scale >= 0.5) {
    cv::warpAffine(src, dst, cv::Mat(m), cv::Size(size, size), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    return;
  }
  cv::Mat roi = src(cv::Rect(bx0, by0, bx1 - bx0, by1 - by0)), small;
  const double f = std::min(1.0, 1.5 * scale);  // leave bilinear at most a 1.5x shrink
  cv::resize(roi, small, cv::Size(std::max(1, int(std::lround(roi.cols * f))), std::max(1, int(std::lround(roi.rows * f)))),
             0, 0, cv::INTER_AREA);
  const double fx = double(small.cols) / roi.cols, fy = double(small.rows) / roi.rows;
  // small = S * (p - b): compose so that dst = m * (S^-1 q + b).
  cv::Matx23d m2;
  for (int r = 0; r < 2; ++r) {
    m2(r, 0) = m(r, 0) / fx;
    m2(r, 1) = m(r, 1) / fy;
    m2(r, 2) = m(r, 2) + m(r, 0) * bx0 + m(r, 1) * by0 + 0.5 * (m(r, 0) * (1 / fx - 1) + m(r, 1) * (1 / fy - 1));
  }
  cv::warpAffine(small, dst, cv::Mat(m2), cv::Size(size, size), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
}

}  // namespace hamon::identify::detail
