// hamon's 2D Euclidean distance transform against OpenCV's exact one
// (cv::distanceTransform, DIST_L2, DIST_MASK_PRECISE). Only this test links OpenCV.
#include <opencv2/imgproc.hpp>

#include "hamon/core/random.hpp"
#include "hamon/sdf/distance_transform_2d.hpp"
#include "test_support.hpp"

using namespace hamon;

namespace {

/// A person-like silhouette: an ellipse body, a head disc and two arm bars, plus speckle.
Mask silhouette(int w, int h, std::uint64_t seed) {
  Rng rng(seed);
  Mask m(w, h, 0);
  const double cx = w * rng.uniform(0.3, 0.7), cy = h * rng.uniform(0.4, 0.6);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const double x = u - cx, y = v - cy;
      const bool body = (x * x) / (0.01 * w * w) + (y * y) / (0.06 * h * h) <= 1;
      const bool head = std::hypot(x, y + 0.32 * h) <= 0.06 * h;
      const bool arms = std::abs(y + 0.1 * h) < 0.02 * h && std::abs(x) < 0.25 * w;
      m(u, v) = (body || head || arms || rng.bernoulli(0.001)) ? 255 : 0;
    }
  return m;
}

}  // namespace

TEST_CASE("distance_transform equals cv::distanceTransform(DIST_L2, DIST_MASK_PRECISE)") {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Mask m = silhouette(320, 240, seed);
    const auto ours = sdf::distance_transform(m);
    // OpenCV measures from non-zero pixels to the nearest zero pixel.
    cv::Mat src(m.height(), m.width(), CV_8UC1);
    for (int v = 0; v < m.height(); ++v)
      for (int u = 0; u < m.width(); ++u) src.at<std::uint8_t>(v, u) = m(u, v) ? 0 : 255;
    cv::Mat dst;
    cv::distanceTransform(src, dst, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    double max_diff = 0;
    for (int v = 0; v < m.height(); ++v)
      for (int u = 0; u < m.width(); ++u)
        max_diff = std::max(max_diff, double(std::abs(ours(u, v) - dst.at<float>(v, u))));
    CAPTURE(seed);
    CHECK(max_diff < 1e-3);
  }
}

TEST_CASE("signed transform equals the difference of two OpenCV transforms away from the border") {
  const Mask m = silhouette(160, 120, 7);
  const auto s = sdf::signed_distance_transform(m);
  cv::Mat fg(m.height(), m.width(), CV_8UC1), bg;
  for (int v = 0; v < m.height(); ++v)
    for (int u = 0; u < m.width(); ++u) fg.at<std::uint8_t>(v, u) = m(u, v) ? 255 : 0;
  cv::bitwise_not(fg, bg);
  cv::Mat d_in, d_out;
  cv::distanceTransform(fg, d_in, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);   // inside: to background
  cv::distanceTransform(bg, d_out, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);  // outside: to silhouette
  for (int v = 0; v < m.height(); ++v)
    for (int u = 0; u < m.width(); ++u) {
      const float cv_signed = m(u, v) ? -(d_in.at<float>(v, u) - 0.5f) : d_out.at<float>(v, u) - 0.5f;
      const int border = std::min({u + 1, v + 1, m.width() - u, m.height() - v});
      if (m(u, v) && d_in.at<float>(v, u) > float(border)) continue;  // our border rule differs by design
      CHECK(std::abs(s(u, v) - cv_signed) < 1e-3f);
    }
}
