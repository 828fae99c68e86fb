// bench-hsv: hamon's masked H-S histogram against OpenCV's cvtColor +
// calcHist (the peer) on the same 640x480 clothing-like image, silhouette
// mask and torso rectangle. Both give the same bins (checked here too).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <hamon/core/random.hpp>
#include <hamon/identify/hsv_histogram.hpp>
#include <hamon/io/opencv_image.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

using namespace hamon;
using namespace hamon::identify;

namespace {
template <class F>
double median_us(F&& f, int reps) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(t.begin(), t.begin() + long(t.size() / 2), t.end());
  return t[t.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench-hsv: hamon::identify::hsv_histogram vs cv::cvtColor + cv::calcHist"};
  int reps = 200, threads = 1;
  app.add_option("--reps", reps, "repetitions per case (median reported)");
  app.add_option("--threads", threads, "OpenCV threads (1 = one core, like hamon)");
  CLI11_PARSE(app, argc, argv);
  cv::setNumThreads(threads);

  // A person-sized silhouette wearing a two-colour striped shirt over a
  // textured background, with sensor-like noise.
  Rng rng(5);
  ColorImage img(640, 480);
  Mask mask(640, 480);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const bool person = std::abs(u - 320) < 90 + (v > 200 ? 20 : 0) && v > 40;
      mask(u, v) = person ? 255 : 0;
      Rgb8 c = person ? ((v / 12) % 2 ? Rgb8{180, 40, 40} : Rgb8{40, 70, 170}) : Rgb8{std::uint8_t(90 + u % 50), 110, std::uint8_t(60 + v % 70)};
      auto n = [&](int x) { return std::uint8_t(std::clamp(x + int(rng.normal(0, 6)), 0, 255)); };
      img(u, v) = {n(c.r), n(c.g), n(c.b)};
    }
  const PixelRect torso{210, 60, 220, 220};
  HsvHistogramSpec spec;  // 30 hue x 32 saturation bins
  const cv::Mat rgb = io::mat_of(img.view()), m = io::mat_of(mask.view());
  const cv::Rect r(torso.x, torso.y, torso.width, torso.height);
  cv::Mat hsv, hist;
  const int channels[] = {0, 1}, sizes[] = {spec.hue_bins, spec.sat_bins};
  const float hr[] = {0, 180}, sr[] = {0, 256};
  const float* ranges[] = {hr, sr};
  auto peer = [&](const cv::Mat& im, const cv::Mat& mk) {
    cv::cvtColor(im, hsv, cv::COLOR_RGB2HSV);
    cv::calcHist(&hsv, 1, channels, mk, hist, 2, sizes, ranges, true, false);
  };
  HsvHistogram ours;

  struct Case {
    const char* name;
    double hamon_us, cv_us;
  };
  std::vector<Case> cases;
  cases.push_back({"full image, no mask", median_us([&] { ours = hsv_histogram(img.view(), MaskView{}, spec); }, reps),
                   median_us([&] { peer(rgb, cv::Mat()); }, reps)});
  cases.push_back({"full image, silhouette mask", median_us([&] { ours = hsv_histogram(img.view(), mask.view(), spec); }, reps),
                   median_us([&] { peer(rgb, m); }, reps)});
  cases.push_back({"torso rectangle + mask", median_us([&] { ours = hsv_histogram(img.view(), mask.view(), spec, torso); }, reps),
                   median_us([&] { peer(rgb(r), m(r)); }, reps)});
  int diff = 0;
  for (int h = 0; h < spec.hue_bins; ++h)
    for (int s = 0; s < spec.sat_bins; ++s) diff += ours(h, s) != hist.at<float>(h, s);

  std::printf("640x480 RGB, %d x %d H-S bins, %d reps, OpenCV %s with %d thread(s)\n", spec.hue_bins, spec.sat_bins, reps,
              CV_VERSION, cv::getNumThreads());
  std::printf("%-30s %12s %12s %8s\n", "case", "hamon us", "opencv us", "speedup");
  for (const auto& c : cases) std::printf("%-30s %12.1f %12.1f %8.2f\n", c.name, c.hamon_us, c.cv_us, c.cv_us / c.hamon_us);
  std::printf("bins differing from calcHist: %d\n", diff);
  const auto& main_case = cases[2];
  std::printf("RESULT speedup_vs_calchist=%.2f hamon_us=%.1f calchist_us=%.1f speedup_full_mask=%.2f speedup_full_nomask=%.2f bins_differ=%d\n",
              main_case.cv_us / main_case.hamon_us, main_case.hamon_us, main_case.cv_us, cases[1].cv_us / cases[1].hamon_us,
              cases[0].cv_us / cases[0].hamon_us, diff);
  return diff == 0 ? 0 : 1;
}
