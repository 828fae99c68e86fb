#pragma once
/// \file
/// Clothing colour features of seed 4.3 (Table 2, features 6-11): the two
/// dominant hue/saturation modes of the torso and the dominant one of the
/// upper legs. The regions are polygons of the shoulder, hip and knee
/// joints projected onto the colour image, intersected with the person's
/// silhouette mask (arms and lower legs are left out: sleeves and shorts
/// would show skin).
#include <Eigen/Core>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/core/skeleton.hpp"
#include "hamon/identify/hsv_histogram.hpp"
#include "hamon/io/opencv_image.hpp"

namespace hamon::identify {

/// The colour features of one person in one frame.
struct BodyColour {
  HueSatMode torso[2];  ///< two strongest torso colours, in order of hue (the second has weight 0 when the shirt is plain)
  HueSatMode legs;      ///< strongest upper-leg colour
};

/// Options of body_colour().
struct BodyColourOptions {
  HsvHistogramSpec histogram{18, 8};  ///< coarse bins: clothes, not textures
  /// Pixels darker than this (max of R, G, B) are left out: hue is noise there.
  int min_value = 30;
  /// The torso polygon is shrunk towards its centre by this fraction, so
  /// that arms held by the body and background at the edges stay out.
  float shrink = 0.15f;
  int min_pixels = 30;  ///< fewer region pixels give no feature
  /// A second torso colour counts only when it covers at least this share
  /// of the torso region: a sliver of trousers at the hips or of the
  /// background at a side view is not a two-coloured shirt (it would flip
  /// a plain shirt's feature between views).
  float min_second_mode = 0.2f;
  void validate() const {
    histogram.validate();
    if (min_value < 0 || min_value > 255) throw ConfigError("min_value", "an 8-bit value in [0, 255]");
    if (!(shrink >= 0 && shrink < 0.9f)) throw ConfigError("shrink", "a fraction in [0, 0.9)");
    if (min_pixels < 1) throw ConfigError("min_pixels", "a pixel count >= 1");
    if (!(min_second_mode >= 0 && min_second_mode <= 1)) throw ConfigError("min_second_mode", "a fraction in [0, 1]");
  }
};

/// Region masks of the torso and upper legs (for pictures and checks).
struct BodyRegions {
  Mask torso, legs;
};

/// Rasterises the torso (shoulders and hips) and upper-leg (hips and knees)
/// polygons of `s` projected with `K` (the colour camera's intrinsics,
/// joints in its frame), intersected with `silhouette` when it is not
/// empty. Returns nothing when a needed joint is unknown or behind the camera.
[[nodiscard]] inline std::optional<BodyRegions> body_regions(const Skeleton& s, const Intrinsics& K, int width,
                                                             int height, MaskView silhouette, float shrink = 0.15f) {
  using J = Joint;
  for (J j : {J::left_shoulder, J::right_shoulder, J::left_hip, J::right_hip, J::left_knee, J::right_knee})
    if (!s.known(j) || !(s[j].z() > 0.05f)) return std::nullopt;
  const double sx = double(width) / K.width, sy = double(height) / K.height;
  auto px = [&](J j) {
    const Eigen::Vector2f uv = K.project<float>(s[j]);
    return cv::Point2f(float(uv.x() * sx), float(uv.y() * sy));
  };
  auto shrunk = [&](std::vector<cv::Point2f> poly) {
    cv::Point2f c(0, 0);
    for (const auto& p : poly) c += p;
    c *= 1.0f / float(poly.size());
    std::vector<cv::Point> out;
    for (const auto& p : poly) out.emplace_back(cv::Point(cvRound(c.x + (p.x - c.x) * (1 - shrink)), cvRound(c.y + (p.y - c.y) * (1 - shrink))));
    return out;
  };
  BodyRegions r{Mask(width, height), Mask(width, height)};
  cv::Mat torso = io::mat_of(r.torso.view()), legs = io::mat_of(r.legs.view());
  const auto tp = shrunk({px(J::left_shoulder), px(J::right_shoulder), px(J::right_hip), px(J::left_hip)});
  cv::fillConvexPoly(torso, tp, cv::Scalar(255));
  // Each thigh as its own quad, half a hip width wide.
  const cv::Point2f lh = px(J::left_hip), rh = px(J::right_hip), lk = px(J::left_knee), rk = px(J::right_knee);
  const cv::Point2f half = 0.25f * (rh - lh);
  for (auto [hip, knee] : {std::pair{lh, lk}, std::pair{rh, rk}}) {
    const auto q = shrunk({hip - half, hip + half, knee + half, knee - half});
    cv::fillConvexPoly(legs, q, cv::Scalar(255));
  }
  if (!silhouette.empty()) {
    if (silhouette.width() != width || silhouette.height() != height)
      throw InputError("body_regions: silhouette mask size differs from the colour image");
    const cv::Mat sil = io::mat_of(silhouette) != 0;
    cv::bitwise_and(torso, sil, torso);
    cv::bitwise_and(legs, sil, legs);
  }
  return r;
}

/// The colour features of the person with skeleton `s` (colour camera
/// frame, metres) in `rgb`, or nothing when joints are missing or a
/// region has too few usable pixels.
[[nodiscard]] inline std::optional<BodyColour> body_colour(ImageView<const Rgb8> rgb, MaskView silhouette,
                                                           const Skeleton& s, const Intrinsics& K,
                                                           const BodyColourOptions& opt = {}) {
  opt.validate();
  const auto regions = body_regions(s, K, rgb.width(), rgb.height(), silhouette, opt.shrink);
  if (!regions) return std::nullopt;
  // Dark pixels are dropped from the region masks.
  auto usable = [&](const Mask& m) {
    Mask out = m;
    int n = 0;
    for (int v = 0; v < rgb.height(); ++v)
      for (int u = 0; u < rgb.width(); ++u)
        if (out(u, v)) {
          const Rgb8 p = rgb(u, v);
          if (std::max(p.r, std::max(p.g, p.b)) < opt.min_value) out(u, v) = 0;
          else ++n;
        }
    return std::pair{out, n};
  };
  const auto [torso, nt] = usable(regions->torso);
  const auto [legs, nl] = usable(regions->legs);
  // A region that is there but mostly too dark (black clothes) is an
  // achromatic colour: saturation 0, rather than no feature at all.
  auto modes = [&](const Mask& region, const Mask& bright, int n_bright, int k) -> std::optional<std::vector<HueSatMode>> {
    if (n_bright >= opt.min_pixels) return dominant_modes(hsv_histogram(rgb, bright.view(), opt.histogram), k);
    int n = 0;
    for (auto v : region.pixels()) n += v != 0;
    if (n < opt.min_pixels) return std::nullopt;
    return std::vector<HueSatMode>{HueSatMode{0.0f, 0.0f, 1.0f}};
  };
  const auto th = modes(regions->torso, torso, nt, 2);
  const auto lh = modes(regions->legs, legs, nl, 1);
  if (!th || !lh || th->empty() || lh->empty()) return std::nullopt;
  BodyColour c;
  c.torso[0] = (*th)[0];
  c.torso[1] = th->size() > 1 ? (*th)[1] : (*th)[0];
  if (th->size() < 2 || c.torso[1].weight < opt.min_second_mode) {
    c.torso[1] = c.torso[0];
    c.torso[1].weight = 0;
  }
  // The order of two equally strong stripe colours flips from frame to
  // frame; a fixed order (by hue) keeps the feature vector stable.
  if (c.torso[1].weight > 0 && c.torso[1].hue_deg < c.torso[0].hue_deg) std::swap(c.torso[0], c.torso[1]);
  c.legs = (*lh)[0];
  return c;
}

}  // namespace hamon::identify
