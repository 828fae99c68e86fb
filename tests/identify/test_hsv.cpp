// hamon's H-S histogram against OpenCV's cvtColor + calcHist on the same input.
#include <opencv2/imgproc.hpp>

#include "hamon/core/random.hpp"
#include "hamon/identify/hsv_histogram.hpp"
#include "hamon/io/opencv_image.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::identify;

namespace {
cv::Mat cv_hist(const ColorImage& img, const Mask& mask, const HsvHistogramSpec& sp, PixelRect roi) {
  cv::Mat rgb = io::mat_of(img.view()), m = mask.empty() ? cv::Mat() : io::mat_of(mask.view());
  if (roi.width > 0) {
    const cv::Rect r(roi.x, roi.y, roi.width, roi.height);
    rgb = rgb(r);
    if (!m.empty()) m = m(r);
  }
  cv::Mat hsv, hist;
  cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);
  const int channels[] = {0, 1};
  const int sizes[] = {sp.hue_bins, sp.sat_bins};
  const float hr[] = {sp.hue_lo_deg / 2, sp.hue_hi_deg / 2}, sr[] = {sp.sat_lo, sp.sat_hi};
  const float* ranges[] = {hr, sr};
  cv::calcHist(&hsv, 1, channels, m, hist, 2, sizes, ranges, true, false);
  return hist;
}
}  // namespace

TEST_CASE("rgb_to_hue_sat equals cv::cvtColor on every 8-bit colour") {
  const int step = std::getenv("HAMON_SANITIZED") ? 3 : 1;  // every third blue level under ASan
  const int nb = (256 + step - 1) / step;
  ColorImage img(256, 256 * nb);
  for (int b = 0, row = 0; b < 256; b += step)
    for (int g = 0; g < 256; ++g, ++row)
      for (int r = 0; r < 256; ++r) img(r, row) = {std::uint8_t(r), std::uint8_t(g), std::uint8_t(b)};
  cv::Mat hsv;
  cv::cvtColor(io::mat_of(img.view()), hsv, cv::COLOR_RGB2HSV);
  long mismatches = 0;
  for (int v = 0; v < img.height(); ++v)
    for (int u = 0; u < img.width(); ++u) {
      const auto hs = rgb_to_hue_sat(img(u, v));
      const auto& o = hsv.at<cv::Vec3b>(v, u);
      mismatches += hs.hue_half_deg != o[0] || hs.sat != o[1];
    }
  CHECK(mismatches == 0);
}

TEST_CASE("hsv_histogram equals cv::calcHist bin for bin") {
  Rng rng(11);
  ColorImage img(97, 61);
  Mask mask(97, 61);
  for (int v = 0; v < img.height(); ++v)
    for (int u = 0; u < img.width(); ++u) {
      img(u, v) = {std::uint8_t(rng.uniform_int(0, 255)), std::uint8_t(rng.uniform_int(0, 255)),
                   std::uint8_t(rng.uniform_int(0, 255))};
      mask(u, v) = rng.bernoulli(0.6) ? 255 : 0;
    }
  HsvHistogramSpec a;  // 30 x 32 over the full ranges
  HsvHistogramSpec b;
  b.hue_bins = 7, b.sat_bins = 5, b.hue_lo_deg = 20, b.hue_hi_deg = 300, b.sat_lo = 30, b.sat_hi = 200;
  HsvHistogramSpec c;
  c.hue_bins = 180, c.sat_bins = 256;
  for (const auto& spec : {a, b, c})
    for (const PixelRect roi : {PixelRect{}, PixelRect{5, 7, 40, 30}})
      for (bool use_mask : {true, false}) {
        const Mask m = use_mask ? mask : Mask();
        const auto ours = hsv_histogram(img.view(), m.view(), spec, roi);
        const cv::Mat theirs = cv_hist(img, m, spec, roi);
        REQUIRE(theirs.rows == spec.hue_bins);
        REQUIRE(theirs.cols == spec.sat_bins);
        int diff = 0;
        for (int h = 0; h < spec.hue_bins; ++h)
          for (int s = 0; s < spec.sat_bins; ++s) diff += ours(h, s) != theirs.at<float>(h, s);
        CHECK(diff == 0);
        CHECK(ours.total() == float(cv::sum(theirs)[0]));
      }
}

TEST_CASE("dominant_modes finds the two colours of a striped shirt") {
  ColorImage img(60, 60);
  for (int v = 0; v < 60; ++v)
    for (int u = 0; u < 60; ++u) img(u, v) = (v / 6) % 2 ? Rgb8{200, 30, 30} : Rgb8{40, 60, 190};  // red / blue stripes
  for (int u = 0; u < 60; ++u) img(u, 0) = {200, 30, 30};  // red a little stronger
  const auto hist = hsv_histogram(img.view(), MaskView{}, HsvHistogramSpec{});
  const auto modes = dominant_modes(hist, 2);
  REQUIRE(modes.size() == 2);
  auto hue_dist = [](float a, float b) { return std::min(std::abs(a - b), 360 - std::abs(a - b)); };
  CHECK(hue_dist(modes[0].hue_deg, 0) < 8);
  CHECK(hue_dist(modes[1].hue_deg, 231) < 8);
  CHECK(modes[0].saturation == doctest::Approx(0.85).epsilon(0.06));
  CHECK(modes[0].weight > 0.45f);
  CHECK(modes[1].weight > 0.40f);
  CHECK(dominant_modes(HsvHistogram(HsvHistogramSpec{}), 2).empty());
  HsvHistogramSpec bad;
  bad.hue_hi_deg = 400;
  CHECK_THROWS_AS(HsvHistogram{bad}, ConfigError);
  Mask wrong(3, 3);
  CHECK_THROWS_AS((void)hsv_histogram(img.view(), wrong.view(), HsvHistogramSpec{}), InputError);
}
