#pragma once
/// \file
/// Face detection of seed 4.2 step a with OpenCV's cascade classifiers
/// (Debian's opencv-data): a frontal cascade, then a profile cascade on the
/// image and on its mirror (the profile cascade knows one side only). The
/// seed keeps the largest of the candidate boxes.
#include <algorithm>
#include <filesystem>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/io/opencv_image.hpp"

namespace hamon::identify {

/// Which cascade found a face.
enum class FaceView { frontal, profile_left, profile_right, whole_image };

/// A face box in pixels of the image it was found in.
struct FaceBox {
  int x = 0, y = 0, width = 0, height = 0;
  FaceView view = FaceView::frontal;
  [[nodiscard]] int area() const noexcept { return width * height; }
};

/// Options of FaceDetector (validated once by the constructor).
struct FaceDetectorOptions {
  /// Folder of the cascades; Debian's opencv-data installs them here.
  std::filesystem::path cascade_dir = "/usr/share/opencv4";
  std::string frontal = "haarcascades/haarcascade_frontalface_alt2.xml";  ///< relative to cascade_dir
  std::string profile = "lbpcascades/lbpcascade_profileface.xml";          ///< "" disables profiles
  double scale_factor = 1.1;  ///< pyramid step (> 1)
  int min_neighbors = 3;      ///< detections a box needs to be kept (>= 0)
  int min_size_px = 24;       ///< smallest face side, pixels (>= 1)
  bool equalize = true;       ///< equalise the grey image's histogram first (helps dark scenes)
  /// Larger images are searched at this longest side (pixels) and the boxes
  /// scaled back: the cascades cost grows with the area and a robot camera
  /// gives 640x480 anyway. 0 = always full resolution.
  int max_side_px = 640;
  void validate() const {
    if (!(scale_factor > 1.0 && scale_factor < 2.0)) throw ConfigError("scale_factor", "a pyramid step in (1, 2)");
    if (min_neighbors < 0) throw ConfigError("min_neighbors", "a count >= 0");
    if (min_size_px < 1) throw ConfigError("min_size_px", "a face side >= 1 pixel");
    if (max_side_px < 0) throw ConfigError("max_side_px", "a side in pixels >= 0 (0 = full resolution)");
    if (frontal.empty()) throw ConfigError("frontal", "the file of a frontal-face cascade");
  }
};

/// Cascade face detector. `detect` is const but OpenCV's cascades keep
/// scratch state: use one detector per thread.
class FaceDetector {
 public:
  /// Loads the cascades; throws ConfigError for bad options and FileError
  /// for a missing or unreadable cascade file.
  explicit FaceDetector(FaceDetectorOptions opt = {}) : opt_(std::move(opt)) {
    opt_.validate();
    frontal_ = load(opt_.cascade_dir / opt_.frontal);
    if (!opt_.profile.empty()) profile_ = load(opt_.cascade_dir / opt_.profile);
  }

  /// All candidate faces of an 8-bit grey image, frontal first. An empty
  /// image has no faces.
  [[nodiscard]] std::vector<FaceBox> detect(ImageView<const std::uint8_t> grey) const {
    std::vector<FaceBox> out;
    if (grey.empty()) return out;
    cv::Mat g = io::mat_of(grey).clone();
    double f = 1.0;
    if (const int side = std::max(g.cols, g.rows); opt_.max_side_px > 0 && side > opt_.max_side_px) {
      f = double(opt_.max_side_px) / side;
      cv::resize(g, g, cv::Size(), f, f, cv::INTER_AREA);
    }
    if (opt_.equalize) cv::equalizeHist(g, g);
    const cv::Size min_size(opt_.min_size_px, opt_.min_size_px);
    std::vector<cv::Rect> r;
    frontal_->detectMultiScale(g, r, opt_.scale_factor, opt_.min_neighbors, 0, min_size);
    for (const auto& b : r) out.push_back({b.x, b.y, b.width, b.height, FaceView::frontal});
    if (profile_) {
      r.clear();
      profile_->detectMultiScale(g, r, opt_.scale_factor, opt_.min_neighbors, 0, min_size);
      for (const auto& b : r) out.push_back({b.x, b.y, b.width, b.height, FaceView::profile_left});
      cv::Mat flipped;
      cv::flip(g, flipped, 1);
      r.clear();
      profile_->detectMultiScale(flipped, r, opt_.scale_factor, opt_.min_neighbors, 0, min_size);
      for (const auto& b : r) out.push_back({g.cols - b.x - b.width, b.y, b.width, b.height, FaceView::profile_right});
    }
    if (f != 1.0)
      for (auto& b : out) {
        const int x1 = int(std::lround((b.x + b.width) / f)), y1 = int(std::lround((b.y + b.height) / f));
        b.x = int(std::lround(b.x / f));
        b.y = int(std::lround(b.y / f));
        b.width = x1 - b.x;
        b.height = y1 - b.y;
      }
    return out;
  }
  [[nodiscard]] std::vector<FaceBox> detect(ImageView<const Rgb8> rgb) const { return detect(to_grey(rgb).view()); }

  /// The largest face (seed 4.2), or nothing.
  template <class Pixel>
  [[nodiscard]] std::optional<FaceBox> largest(ImageView<const Pixel> img) const {
    const auto all = detect(img);
    if (all.empty()) return std::nullopt;
    return *std::max_element(all.begin(), all.end(), [](const FaceBox& a, const FaceBox& b) { return a.area() < b.area(); });
  }

  [[nodiscard]] const FaceDetectorOptions& options() const noexcept { return opt_; }

  static Image<std::uint8_t> to_grey(ImageView<const Rgb8> rgb) {
    Image<std::uint8_t> g(rgb.width(), rgb.height());
    if (rgb.empty()) return g;
    cv::Mat out = io::mat_of(g.view());
    cv::cvtColor(io::mat_of(rgb), out, cv::COLOR_RGB2GRAY);
    return g;
  }

 private:
  static std::shared_ptr<cv::CascadeClassifier> load(const std::filesystem::path& file) {
    if (!std::filesystem::exists(file))
      throw FileError(file, "no such cascade file (install Debian's opencv-data or set cascade_dir)");
    auto c = std::make_shared<cv::CascadeClassifier>();
    bool ok = false;
    try {
      ok = c->load(file.string());
    } catch (const cv::Exception& e) {
      throw FileError(file, std::string("not a readable OpenCV cascade: ") + e.what());
    }
    if (!ok || c->empty()) throw FileError(file, "not a readable OpenCV cascade");
    return c;
  }

  FaceDetectorOptions opt_;
  std::shared_ptr<cv::CascadeClassifier> frontal_, profile_;
};

}  // namespace hamon::identify
