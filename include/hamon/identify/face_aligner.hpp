#pragma once
/// \file
/// Face alignment of seed 4.2 step c: the eye centres and the mouth centre
/// of the 68 landmarks are mapped by an affine transform to fixed places of
/// a canonical crop, which is then cut out of the image. The default places
/// are those of dlib's 150x150 face chips (padding 0.25), on which the
/// embedding network was trained.
#include <Eigen/Core>
#include <opencv2/imgproc.hpp>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/identify/detail/warp.hpp"
#include "hamon/identify/face_landmark_net.hpp"
#include "hamon/io/opencv_image.hpp"

namespace hamon::identify {

/// How the three reference points are mapped.
enum class AlignMode {
  affine,      ///< the exact affine map of the three points (seed 4.2; may shear)
  similarity,  ///< the least-squares rotation + scale + shift (no shear)
};

/// Options of FaceAligner; places are pixels of the output crop.
struct FaceAlignerOptions {
  int size = 150;                                   ///< output side, pixels
  Eigen::Vector2f image_left_eye{47.55f, 46.60f};   ///< landmarks 36-41
  Eigen::Vector2f image_right_eye{100.48f, 46.60f}; ///< landmarks 42-47
  Eigen::Vector2f mouth{74.01f, 105.42f};           ///< landmarks 48-67
  AlignMode mode = AlignMode::similarity;
  void validate() const {
    if (size < 8 || size > 4096) throw ConfigError("size", "a crop side in [8, 4096] pixels");
    const Eigen::Vector2f a = image_right_eye - image_left_eye, b = mouth - image_left_eye;
    if (std::abs(a.x() * b.y() - a.y() * b.x()) < 1.0f)
      throw ConfigError("image_left_eye/image_right_eye/mouth", "three places that are not on one line");
  }
};

/// The three reference points (eye centres and mouth centre) of 68 landmarks.
struct FaceAnchors {
  Eigen::Vector2f image_left_eye, image_right_eye, mouth;
  static FaceAnchors of(const FaceLandmarks& l) {
    auto mean = [&](int a, int b) {
      Eigen::Vector2f s = Eigen::Vector2f::Zero();
      for (int i = a; i <= b; ++i) s += l[i];
      return Eigen::Vector2f(s / float(b - a + 1));
    };
    return {mean(36, 41), mean(42, 47), mean(48, 67)};
  }
};

/// Cuts canonical face crops.
class FaceAligner {
 public:
  explicit FaceAligner(FaceAlignerOptions opt = {}) : opt_(opt) { opt_.validate(); }

  /// The 2x3 map from image pixels to crop pixels.
  [[nodiscard]] cv::Matx23d transform(const FaceAnchors& a) const {
    std::vector<cv::Point2f> src{{a.image_left_eye.x(), a.image_left_eye.y()},
                                 {a.image_right_eye.x(), a.image_right_eye.y()},
                                 {a.mouth.x(), a.mouth.y()}};
    std::vector<cv::Point2f> dst{{opt_.image_left_eye.x(), opt_.image_left_eye.y()},
                                 {opt_.image_right_eye.x(), opt_.image_right_eye.y()},
                                 {opt_.mouth.x(), opt_.mouth.y()}};
    cv::Mat m;
    if (opt_.mode == AlignMode::affine)
      m = cv::getAffineTransform(src, dst);
    else
      m = similarity(src, dst);
    return cv::Matx23d(m);
  }

  /// The aligned crop (size x size RGB). Throws InputError when the anchors
  /// are degenerate (e.g. all landmarks on one point).
  [[nodiscard]] ColorImage operator()(ImageView<const Rgb8> img, const FaceAnchors& a) const {
    const Eigen::Vector2f e = a.image_right_eye - a.image_left_eye, m = a.mouth - a.image_left_eye;
    if (!(std::abs(e.x() * m.y() - e.y() * m.x()) > 1e-3f) || !e.allFinite() || !m.allFinite())
      throw InputError("face anchors are degenerate (eyes and mouth on one line)");
    ColorImage out(opt_.size, opt_.size);
    cv::Mat dst = io::mat_of(out.view());
    detail::warp_crop(io::mat_of(img), transform(a), opt_.size, dst);
    return out;
  }

  [[nodiscard]] const FaceAlignerOptions& options() const noexcept { return opt_; }

 private:
  // Least-squares similarity (Umeyama without reflection) of point sets.
  static cv::Mat similarity(const std::vector<cv::Point2f>& s, const std::vector<cv::Point2f>& d) {
    Eigen::Matrix<double, 2, 3> S, D;
    for (int i = 0; i < 3; ++i) {
      S.col(i) << s[i].x, s[i].y;
      D.col(i) << d[i].x, d[i].y;
    }
    const Eigen::Vector2d ms = S.rowwise().mean(), md = D.rowwise().mean();
    const Eigen::Matrix<double, 2, 3> Sc = S.colwise() - ms, Dc = D.colwise() - md;
    // For 2D similarity: [a -b; b a] minimising |D - R S|.
    double num_a = 0, num_b = 0, den = 0;
    for (int i = 0; i < 3; ++i) {
      num_a += Sc(0, i) * Dc(0, i) + Sc(1, i) * Dc(1, i);
      num_b += Sc(0, i) * Dc(1, i) - Sc(1, i) * Dc(0, i);
      den += Sc.col(i).squaredNorm();
    }
    const double a = num_a / den, b = num_b / den;
    cv::Mat m = (cv::Mat_<double>(2, 3) << a, -b, 0, b, a, 0);
    m.at<double>(0, 2) = md.x() - (a * ms.x() - b * ms.y());
    m.at<double>(1, 2) = md.y() - (b * ms.x() + a * ms.y());
    return m;
  }

  FaceAlignerOptions opt_;
};

}  // namespace hamon::identify
