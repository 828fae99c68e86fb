#pragma once
/// \file
/// The face pipeline of seed 4.2, steps a-d: detect the largest face, find
/// its 68 landmarks, align it to the canonical crop and embed it as a
/// 128-D descriptor.
#include <algorithm>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/identify/face_aligner.hpp"
#include "hamon/identify/face_detector.hpp"
#include "hamon/identify/face_landmark_net.hpp"
#include "hamon/identify/face_recognition_net.hpp"
#include "hamon/identify/detail/warp.hpp"
#include "hamon/io/opencv_image.hpp"

namespace hamon::identify {

/// Outcome of encoding one image (expected outcomes, not errors).
enum class FaceStatus {
  ok,           ///< a face was found and embedded
  empty_image,  ///< the image has no pixels
  no_face,      ///< no cascade found a face (and the whole-image fallback is off)
};

[[nodiscard]] inline const char* to_string(FaceStatus s) noexcept {
  switch (s) {
    case FaceStatus::ok: return "ok";
    case FaceStatus::empty_image: return "empty image";
    case FaceStatus::no_face: return "no face";
  }
  return "?";
}

/// One face seen in one image.
struct FaceObservation {
  FaceStatus status = FaceStatus::no_face;
  FaceBox box;                ///< detector box (pixels of the input image)
  FaceLandmarks landmarks{};  ///< 68 points, pixels of the input image
  ColorImage aligned;         ///< the canonical crop fed to the embedding net
  FaceEmbedding embedding = FaceEmbedding::Zero();
  [[nodiscard]] bool ok() const noexcept { return status == FaceStatus::ok; }
};

/// Options of FaceEncoder.
struct FaceEncoderOptions {
  FaceDetectorOptions detector;
  FaceAlignerOptions aligner;
  /// Side of the square landmark crop relative to the detector box's side:
  /// OpenCV's cascades give tight boxes (brows to mouth), the landmark net
  /// wants the whole face with a little margin.
  double box_scale = 1.25;
  /// Downward shift of the crop centre, fraction of the box side (cascade
  /// boxes sit high on the face).
  double box_shift_down = 0.08;
  /// Re-crops on the landmarks' own bounding box and runs the net again
  /// this many times (0 = once on the detector box).
  int landmark_refinements = 1;
  /// Margin of a refined crop around the landmarks' bounding box (fraction).
  double refine_margin = 0.10;
  /// Takes the whole image as the face when no cascade fires: the path for
  /// pre-cropped face images such as ORL's 92x112 pictures, whose tight
  /// crops defeat the cascades.
  bool whole_image_fallback = false;
  void validate() const {
    detector.validate();
    aligner.validate();
    if (!(box_scale > 0.5 && box_scale < 4)) throw ConfigError("box_scale", "a factor in (0.5, 4)");
    if (!(std::abs(box_shift_down) < 0.5)) throw ConfigError("box_shift_down", "a fraction in (-0.5, 0.5)");
    if (landmark_refinements < 0 || landmark_refinements > 5)
      throw ConfigError("landmark_refinements", "a count in [0, 5]");
    if (!(refine_margin >= 0 && refine_margin < 1)) throw ConfigError("refine_margin", "a fraction in [0, 1)");
  }
};

/// Steps a-d of seed 4.2. Holds the loaded networks and cascades.
class FaceEncoder {
 public:
  /// Loads the networks from `model_dir` (see scripts/setup.d/face-models.sh)
  /// and the cascades; throws FileError or ConfigError.
  FaceEncoder(const std::filesystem::path& model_dir, FaceEncoderOptions opt = {})
      : opt_((opt.validate(), std::move(opt))),
        detector_(opt_.detector),
        aligner_(opt_.aligner),
        landmarks_(FaceLandmarkNet::load(model_dir)),
        embedder_(FaceRecognitionNet::load(model_dir)) {}

  /// Encodes the largest face of an RGB image.
  [[nodiscard]] FaceObservation operator()(ImageView<const Rgb8> img) const {
    FaceObservation obs;
    if (img.empty()) {
      obs.status = FaceStatus::empty_image;
      return obs;
    }
    const auto box = detector_.largest(img);
    if (box) {
      obs.box = *box;
    } else if (opt_.whole_image_fallback) {
      obs.box = {0, 0, img.width(), img.height(), FaceView::whole_image};
    } else {
      obs.status = FaceStatus::no_face;
      return obs;
    }
    encode_in_box(img, obs);
    return obs;
  }
  /// Encodes the largest face of a grey image (taken as R = G = B).
  [[nodiscard]] FaceObservation operator()(ImageView<const std::uint8_t> grey) const {
    return (*this)(to_rgb(grey).view());
  }

  /// Steps b-d only, for a face box found elsewhere (e.g. a head detector).
  void encode_in_box(ImageView<const Rgb8> img, FaceObservation& obs) const {
    const auto& b = obs.box;
    double side = std::max(b.width, b.height);
    double cx = b.x + 0.5 * b.width, cy = b.y + 0.5 * b.height;
    if (b.view != FaceView::whole_image) {
      cy += opt_.box_shift_down * side;
      side *= opt_.box_scale;
    }
    obs.landmarks = landmarks_in(img, cx, cy, side);
    for (int r = 0; r < opt_.landmark_refinements; ++r) {
      Eigen::Vector2f lo = obs.landmarks[0], hi = obs.landmarks[0];
      for (const auto& p : obs.landmarks) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      const Eigen::Vector2f c = 0.5f * (lo + hi);
      side = (1.0 + 2 * opt_.refine_margin) * double((hi - lo).maxCoeff());
      if (!(side > 4)) break;  // a degenerate answer: keep the previous one
      obs.landmarks = landmarks_in(img, c.x(), c.y(), side);
    }
    obs.aligned = aligner_(img, FaceAnchors::of(obs.landmarks));
    obs.embedding = embedder_(obs.aligned.view());
    obs.status = FaceStatus::ok;
  }

  [[nodiscard]] const FaceDetector& detector() const noexcept { return detector_; }
  [[nodiscard]] const FaceLandmarkNet& landmark_net() const noexcept { return landmarks_; }
  [[nodiscard]] const FaceRecognitionNet& embedding_net() const noexcept { return embedder_; }
  [[nodiscard]] const FaceEncoderOptions& options() const noexcept { return opt_; }

  static ColorImage to_rgb(ImageView<const std::uint8_t> grey) {
    ColorImage out(grey.width(), grey.height());
    for (int v = 0; v < grey.height(); ++v)
      for (int u = 0; u < grey.width(); ++u) {
        const auto g = grey(u, v);
        out(u, v) = {g, g, g};
      }
    return out;
  }

 private:
  // Landmarks of the square (cx, cy, side) of `img`, in image pixels; the
  // part of the square outside the image is filled with the border pixels.
  FaceLandmarks landmarks_in(ImageView<const Rgb8> img, double cx, double cy, double side) const {
    const int n = FaceLandmarkNet::kInputSize;
    const double s = n / side;
    const cv::Matx23d m(s, 0, n * 0.5 - s * cx, 0, s, n * 0.5 - s * cy);
    ColorImage crop(n, n);
    cv::Mat dst = io::mat_of(crop.view());
    detail::warp_crop(io::mat_of(img), m, n, dst);
    FaceLandmarks l = landmarks_(crop.view());
    for (auto& p : l) p = Eigen::Vector2f(float((p.x() - n * 0.5) / s + cx), float((p.y() - n * 0.5) / s + cy));
    return l;
  }

  FaceEncoderOptions opt_;
  FaceDetector detector_;
  FaceAligner aligner_;
  FaceLandmarkNet landmarks_;
  FaceRecognitionNet embedder_;
};

}  // namespace hamon::identify
