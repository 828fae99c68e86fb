#pragma once
/// \file
/// Head-and-shoulders verification by template matching, as the seed does it
/// (3.4, second stage): depth templates of the head and shoulders of the
/// Human10 body, rendered over yaw, elevation, roll and pose (standing,
/// walking, sitting, bending; about 1,000 by default), are matched with
/// OpenCV's LINEMOD (opencv-contrib `cv::linemod`, DepthNormal modality: the
/// quantised surface normals) against the candidate's silhouette, brought to
/// the templates' scale from the candidate's depth.
///
/// OpenCV + render + body: not part of `hamon/detect.hpp` (Eigen only);
/// include this header and link `hamon::opencv`.
///
/// Building the default set renders and trains 960 templates (see
/// docs/detect.md for the time); `LinemodVerifier::load_or_build` keeps them
/// in a versioned cache file.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd/linemod.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "hamon/body/body_rig.hpp"
#include "hamon/body/human10.hpp"
#include "hamon/body/motion.hpp"
#include "hamon/body/procedural_motion.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/core/progress.hpp"
#include "hamon/detect/ground_plane.hpp"
#include "hamon/detect/head_detector.hpp"
#include "hamon/detect/head_verifier.hpp"
#include "hamon/render/camera_placement.hpp"
#include "hamon/render/renderer.hpp"

namespace hamon::detect {

/// Body poses the templates are rendered in.
enum class TemplatePose : std::uint8_t { stand, walk, sit, half_bend, bend };

inline const char* to_string(TemplatePose p) {
  switch (p) {
    case TemplatePose::stand: return "stand";
    case TemplatePose::walk: return "walk";
    case TemplatePose::sit: return "sit";
    case TemplatePose::half_bend: return "half_bend";
    case TemplatePose::bend: return "bend";
  }
  return "?";
}

/// How the template set is rendered and trained. Every field is part of the
/// cache key: a cache built with other options is rebuilt.
struct LinemodTemplateOptions {
  int yaw_steps = 16;                                        ///< body yaw, evenly over 360 degrees
  std::vector<float> elevations_deg = {-12, 0, 12, 25};      ///< camera above the head's horizontal (degrees)
  std::vector<float> rolls_deg = {-10, 0, 10};               ///< about the optical axis (degrees)
  std::vector<TemplatePose> poses = {TemplatePose::stand, TemplatePose::walk, TemplatePose::sit,
                                     TemplatePose::half_bend, TemplatePose::bend};
  float distance_m = 2.5f;        ///< camera to head; candidates are rescaled to it
  float drop_m = 0.55f;           ///< a template covers the body from its top to this far below (head and shoulders)
  float body_g = 1.0f;            ///< Human10 global scale (height ~1.75 m at 1)
  float body_s = 0.05f;           ///< Human10 width factor
  Intrinsics intrinsics = Intrinsics::kinect_qvga();  ///< template camera
  int num_features = 63;          ///< LINEMOD features per template (its 8-bit similarity sums allow 63)
  int difference_threshold_mm = 80;  ///< DepthNormal: neighbours differing more are another surface
  int extract_threshold = 2;      ///< DepthNormal: normal votes needed in a 5x5 patch for a template feature
  std::vector<int> T = {4, 8};    ///< LINEMOD spreading per pyramid level (pixels)

  void validate() const {
    if (yaw_steps < 1) throw ConfigError("LinemodTemplateOptions::yaw_steps", ">= 1");
    if (elevations_deg.empty() || rolls_deg.empty() || poses.empty())
      throw ConfigError("LinemodTemplateOptions::elevations_deg/rolls_deg/poses", "non-empty lists");
    for (float e : elevations_deg)
      if (!(std::abs(e) < 80)) throw ConfigError("LinemodTemplateOptions::elevations_deg", "degrees in (-80, 80)");
    if (!(distance_m > 0.5f && distance_m < 8)) throw ConfigError("LinemodTemplateOptions::distance_m", "metres in (0.5, 8)");
    if (!(drop_m > 0.2f && drop_m < 1.5f)) throw ConfigError("LinemodTemplateOptions::drop_m", "metres in (0.2, 1.5)");
    if (!(body_g > 0.5f && body_g < 1.5f)) throw ConfigError("LinemodTemplateOptions::body_g", "in (0.5, 1.5)");
    if (!(body_s > -0.5f && body_s < 1.0f)) throw ConfigError("LinemodTemplateOptions::body_s", "in (-0.5, 1)");
    if (num_features < 8 || num_features > 63) throw ConfigError("LinemodTemplateOptions::num_features", "in [8, 63]");
    if (difference_threshold_mm < 1) throw ConfigError("LinemodTemplateOptions::difference_threshold_mm", ">= 1");
    if (T.empty()) throw ConfigError("LinemodTemplateOptions::T", "one spreading per pyramid level");
    for (int t : T)
      if (t < 1 || t > 16) throw ConfigError("LinemodTemplateOptions::T", "pixels in [1, 16]");
    intrinsics.validate();
  }
  [[nodiscard]] int count() const {
    return yaw_steps * int(elevations_deg.size() * rolls_deg.size() * poses.size());
  }
  /// Everything the templates depend on, as text (the cache key).
  [[nodiscard]] std::string key() const {
    std::ostringstream k;
    k.precision(6);
    k << "yaw" << yaw_steps << " el";
    for (float e : elevations_deg) k << ' ' << e;
    k << " roll";
    for (float r : rolls_deg) k << ' ' << r;
    k << " poses";
    for (auto p : poses) k << ' ' << to_string(p);
    k << " d" << distance_m << " drop" << drop_m << " g" << body_g << " s" << body_s << " K" << intrinsics.width << 'x'
      << intrinsics.height << ' ' << intrinsics.fx << ' ' << intrinsics.fy << " f" << num_features << " diff"
      << difference_threshold_mm << " ext" << extract_threshold << " T";
    for (int t : T) k << ' ' << t;
    return k.str();
  }
};

/// How candidates are matched.
struct LinemodMatchOptions {
  float threshold = 85.0f;        ///< LINEMOD similarity (percent) a match needs (alone; with the geometric test 80 suffices)
  float head_tolerance_m = 0.12f; ///< the template's head must land this near the candidate's head (at template scale)
  bool use_mask = true;           ///< keep only the candidate's silhouette (as the templates hold only the body)
  /// Silhouette check of the best matches (LINEMOD's normals alone also fit
  /// flat furniture fronts): intersection over union, within the template's
  /// head-and-shoulders rectangle, of the template's mask and the
  /// candidate's pixels within depth_tolerance_m of the template's depth.
  float min_iou = 0.65f;          ///< alone; with the geometric test (AllOf) 0.4 suffices
  float depth_tolerance_m = 0.10f;
  int checked_matches = 4;        ///< silhouette-check this many best head-aligned matches
  int crop_px = 128;              ///< square window, template pixels; a multiple of 4 * 2^(levels-1) * T
  int head_row = 24;              ///< row of the head point in the window

  void validate() const {
    if (!(threshold > 0 && threshold <= 100)) throw ConfigError("LinemodMatchOptions::threshold", "percent in (0, 100]");
    if (!(head_tolerance_m > 0)) throw ConfigError("LinemodMatchOptions::head_tolerance_m", "> 0 metres");
    if (crop_px < 32 || crop_px > 512 || crop_px % 16 != 0)
      throw ConfigError("LinemodMatchOptions::crop_px", "a multiple of 16 in [32, 512]");
    if (head_row < 0 || head_row >= crop_px) throw ConfigError("LinemodMatchOptions::head_row", "inside the window");
    if (!(min_iou >= 0 && min_iou <= 1)) throw ConfigError("LinemodMatchOptions::min_iou", "in [0, 1]");
    if (!(depth_tolerance_m > 0)) throw ConfigError("LinemodMatchOptions::depth_tolerance_m", "> 0 metres");
    if (checked_matches < 1) throw ConfigError("LinemodMatchOptions::checked_matches", ">= 1");
  }
};

/// Where a template's head point sits in it and what it was rendered from.
struct LinemodTemplateInfo {
  int head_dx = 0, head_dy = 0;  ///< head pixel minus the template's top-left corner (level 0)
  int patch_dx = 0, patch_dy = 0;  ///< top-left of `patch` minus the template's top-left corner
  cv::Mat patch;                 ///< CV_16U depth of the head-and-shoulders mask, head at distance_m; 0 outside
  float yaw_deg = 0, elevation_deg = 0, roll_deg = 0;
  TemplatePose pose = TemplatePose::stand;
};

/// A rendered template view (kept for pictures and tests).
struct TemplateView {
  cv::Mat depth_mm;  ///< CV_16U, body only
  cv::Mat mask;      ///< CV_8U, the head-and-shoulders part
  int head_u = 0, head_v = 0;
};

namespace detail {

inline body::HumanPose template_pose(const body::MotionBody& mb, TemplatePose p) {
  namespace mo = body::motions;
  switch (p) {
    case TemplatePose::stand: return mo::stand(mb, 5)(1.0);
    case TemplatePose::walk: return mo::walk(mb, 4, 1.0)(1.3);  // mid stride
    case TemplatePose::sit: return mo::sit_idle(mb, 6)(2.0);
    case TemplatePose::half_bend: return mo::bend(mb, 4, 0.6)(2.0);
    case TemplatePose::bend: return mo::bend(mb, 4, 1.2)(2.0);
  }
  return mo::stand(mb, 5)(1.0);
}

/// Renders one head-and-shoulders view: the body at the origin turned by
/// `yaw`, the camera `distance_m` from its head at `elevation` above the
/// head's horizontal, looking at the head, rolled by `roll`.
inline TemplateView render_template(const render::Renderer& renderer, const body::BodyRig<body::Human10>& rig,
                                    const body::HumanPose& pose0, const LinemodTemplateOptions& o, float yaw_deg,
                                    float elevation_deg, float roll_deg) {
  constexpr double deg = 3.14159265358979323846 / 180.0;
  body::HumanPose pose = pose0;
  const Eigen::Quaterniond Rz(Eigen::AngleAxisd(yaw_deg * deg, Eigen::Vector3d::UnitZ()));
  pose.translation = Rz * pose.translation;
  pose.rotations[0] = Rz * pose.rotations[0];
  render::RenderScene scene;
  scene.persons.push_back({body::pose_body(rig, pose), {}});
  scene.persons[0].palette = render::PartPalette::uniform(int(rig.part_count), Rgb8{128, 128, 128});
  const Eigen::Vector3d head = scene.persons[0].body.joints.positions[std::size_t(Joint::head)].cast<double>();
  const double el = elevation_deg * deg;
  const Eigen::Vector3d eye = head + o.distance_m * Eigen::Vector3d(-std::cos(el), 0.0, std::sin(el));
  Transformd w_T_c = render::look_at(eye, head);
  w_T_c.rotation = w_T_c.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(roll_deg * deg, Eigen::Vector3d::UnitZ()));
  const auto r = renderer.render(scene, w_T_c);
  const int W = r.depth_mm.width(), H = r.depth_mm.height();
  const Transformf wTc = w_T_c.cast<float>();
  const auto& K = o.intrinsics;
  // The head point as the head detector finds it: the highest visible point.
  Image<float> z_world(W, H, -1e9f);
  float top = -1e9f;
  TemplateView tv;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      if (r.mask(u, v) && r.depth_mm(u, v)) {
        z_world(u, v) = (wTc * K.back_project<float>(float(u), float(v), 0.001f * r.depth_mm(u, v))).z();
        if (z_world(u, v) > top) {
          top = z_world(u, v);
          tv.head_u = u;
          tv.head_v = v;
        }
      }
  tv.depth_mm = cv::Mat(H, W, CV_16U, cv::Scalar(0));
  tv.mask = cv::Mat(H, W, CV_8U, cv::Scalar(0));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      if (r.mask(u, v) && r.depth_mm(u, v)) {
        tv.depth_mm.at<std::uint16_t>(v, u) = r.depth_mm(u, v);
        if (z_world(u, v) >= top - o.drop_m) tv.mask.at<std::uint8_t>(v, u) = 255;
      }
  return tv;
}

inline cv::Ptr<cv::linemod::Detector> make_detector(const LinemodTemplateOptions& o) {
  // Pixels beyond distance_threshold get no normal: templates are at
  // distance_m and candidates are shifted to it, so 2 x distance_m is ample.
  std::vector<cv::Ptr<cv::linemod::Modality>> mods{cv::makePtr<cv::linemod::DepthNormal>(
      int(2000 * o.distance_m) + 1000, o.difference_threshold_mm, std::size_t(o.num_features), o.extract_threshold)};
  return cv::makePtr<cv::linemod::Detector>(mods, o.T);
}

inline constexpr int kLinemodCacheVersion = 1;
inline const char* const kLinemodClass = "person";

}  // namespace detail

/// The LINEMOD head-and-shoulders verifier (a `HeadVerifierFor` policy).
/// Copies share the trained templates (read-only after building).
class LinemodVerifier {
 public:
  /// Renders and trains the template set (`progress` per template).
  [[nodiscard]] static LinemodVerifier build(const LinemodTemplateOptions& templates = {}, LinemodMatchOptions match = {},
                                             const Progress& progress = {}) {
    templates.validate();
    match.validate();
    LinemodVerifier lv;
    lv.topt_ = templates;
    lv.mopt_ = match;
    lv.key_ = templates.key();
    lv.detector_ = detail::make_detector(templates);
    const body::Human10 human;
    const body::BodyRig<body::Human10> rig(human, body::RigOptions{templates.body_s});
    const auto mb = body::MotionBody::of(rig, templates.body_g);
    render::RenderOptions ro;
    ro.intrinsics = templates.intrinsics;
    const render::Renderer renderer(ro);
    const std::size_t total = std::size_t(templates.count());
    std::size_t done = 0;
    for (auto p : templates.poses) {
      const auto pose = detail::template_pose(mb, p);
      for (int y = 0; y < templates.yaw_steps; ++y)
        for (float el : templates.elevations_deg)
          for (float roll : templates.rolls_deg) {
            const float yaw = 360.0f * float(y) / float(templates.yaw_steps);
            const auto tv = detail::render_template(renderer, rig, pose, templates, yaw, el, roll);
            cv::Rect bb;
            const int id = cv::countNonZero(tv.mask) > 0
                               ? lv.detector_->addTemplate({tv.depth_mm}, detail::kLinemodClass, tv.mask, &bb)
                               : -1;
            if (id >= 0) {
              HAMON_ASSERT(std::size_t(id) == lv.info_.size(), "LINEMOD template ids out of order");
              const cv::Rect r = cv::boundingRect(tv.mask);
              const int shift = int(std::lround(1000.0f * templates.distance_m)) - tv.depth_mm.at<std::uint16_t>(tv.head_v, tv.head_u);
              cv::Mat patch(r.height, r.width, CV_16U, cv::Scalar(0));
              for (int v = 0; v < r.height; ++v)
                for (int u = 0; u < r.width; ++u)
                  if (tv.mask.at<std::uint8_t>(r.y + v, r.x + u))
                    patch.at<std::uint16_t>(v, u) = std::uint16_t(std::clamp(tv.depth_mm.at<std::uint16_t>(r.y + v, r.x + u) + shift, 1, 65535));
              lv.info_.push_back({tv.head_u - bb.x, tv.head_v - bb.y, r.x - bb.x, r.y - bb.y, patch, yaw, el, roll, p});
            }
            report(progress, ++done, total, "LINEMOD templates");
          }
    }
    if (lv.info_.empty()) throw InputError("LinemodVerifier::build: no template has enough features");
    return lv;
  }

  /// Reads a cache written by `save`. Throws FileError for a missing,
  /// unreadable or damaged file, or one of another version.
  [[nodiscard]] static LinemodVerifier load(const std::filesystem::path& path, LinemodMatchOptions match = {}) {
    match.validate();
    if (!std::filesystem::exists(path)) throw FileError(path, "no such LINEMOD template cache");
    LinemodVerifier lv;
    lv.mopt_ = match;
    try {
      cv::FileStorage fs(path.string(), cv::FileStorage::READ);
      if (!fs.isOpened()) throw FileError(path, "cannot be read as a LINEMOD template cache");
      const cv::FileNode ver = fs["hamon_linemod_version"];
      if (ver.empty() || !ver.isInt()) throw FileError(path, "not a hamon LINEMOD template cache");
      if (int(ver) != detail::kLinemodCacheVersion)
        throw FileError(path, "LINEMOD template cache version " + std::to_string(int(ver)) + ", this build reads version " +
                                  std::to_string(detail::kLinemodCacheVersion));
      lv.key_ = std::string(fs["options_key"]);
      lv.detector_ = cv::makePtr<cv::linemod::Detector>();
      lv.detector_->read(fs["detector"]);
      lv.detector_->readClass(fs["class"]);
      cv::Mat info;
      fs["info"] >> info;
      const int n = lv.detector_->numTemplates(detail::kLinemodClass);
      std::vector<cv::Mat> patches;
      fs["patches"] >> patches;
      if (info.type() != CV_32F || info.cols != 8 || info.rows != n || n == 0 || int(patches.size()) != n)
        throw FileError(path, "damaged LINEMOD template cache (" + std::to_string(n) + " templates, " +
                                  std::to_string(info.rows) + " descriptions, " + std::to_string(patches.size()) + " patches)");
      for (int i = 0; i < n; ++i) {
        const float* r = info.ptr<float>(i);
        if (patches[std::size_t(i)].type() != CV_16U || patches[std::size_t(i)].empty())
          throw FileError(path, "damaged LINEMOD template cache (patch " + std::to_string(i) + ")");
        // Offsets are whole pixels of a template's size, the pose one of the
        // five, the angles finite: anything else is damage (and the casts
        // of out-of-range floats would be undefined).
        const auto offset_ok = [](float x) { return std::abs(x) <= 1e4f && x == std::floor(x); };
        if (!offset_ok(r[0]) || !offset_ok(r[1]) || !offset_ok(r[6]) || !offset_ok(r[7]) || !(r[5] >= 0 && r[5] <= 4) ||
            r[5] != std::floor(r[5]) || !std::isfinite(r[2]) || !std::isfinite(r[3]) || !std::isfinite(r[4]))
          throw FileError(path, "damaged LINEMOD template cache (description " + std::to_string(i) + ")");
        lv.info_.push_back({int(r[0]), int(r[1]), int(r[6]), int(r[7]), patches[std::size_t(i)], r[2], r[3], r[4],
                            TemplatePose(int(r[5]))});
      }
      lv.topt_.distance_m = float(fs["distance_m"]);
      lv.topt_.intrinsics.fx = double(fs["fx"]);
      lv.topt_.intrinsics.fy = double(fs["fy"]);
      if (!(lv.topt_.distance_m > 0.5f) || !(lv.topt_.intrinsics.fx > 0) || lv.detector_->pyramidLevels() < 1)
        throw FileError(path, "damaged LINEMOD template cache (bad header)");
    } catch (const cv::Exception& e) {
      throw FileError(path, std::string("damaged LINEMOD template cache: ") + e.what());
    }
    return lv;
  }

  /// The cache at `path` when it holds templates built with `templates`;
  /// otherwise (missing, damaged, other version or options) builds them and
  /// rewrites it. `rebuilt` (optional) tells which happened.
  [[nodiscard]] static LinemodVerifier load_or_build(const std::filesystem::path& path,
                                                     const LinemodTemplateOptions& templates = {},
                                                     LinemodMatchOptions match = {}, const Progress& progress = {},
                                                     bool* rebuilt = nullptr) {
    templates.validate();
    try {
      auto lv = load(path, match);
      if (lv.key_ == templates.key()) {
        lv.topt_ = templates;
        if (rebuilt) *rebuilt = false;
        return lv;
      }
    } catch (const FileError&) {
      // missing or unusable: build below
    }
    auto lv = build(templates, match, progress);
    lv.save(path);
    if (rebuilt) *rebuilt = true;
    return lv;
  }

  /// Writes the templates (OpenCV FileStorage; `.yml.gz` compresses).
  void save(const std::filesystem::path& path) const {
    try {
      if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
      const auto tmp = path.string() + ".tmp" + path.extension().string();  // FileStorage picks the format by extension
      {
        cv::FileStorage fs(tmp, cv::FileStorage::WRITE);
        if (!fs.isOpened()) throw FileError(tmp, "cannot be written");
        fs << "hamon_linemod_version" << detail::kLinemodCacheVersion;
        fs << "options_key" << key();
        fs << "distance_m" << topt_.distance_m << "fx" << topt_.intrinsics.fx << "fy" << topt_.intrinsics.fy;
        cv::Mat info(int(info_.size()), 8, CV_32F);
        std::vector<cv::Mat> patches;
        for (int i = 0; i < info.rows; ++i) {
          const auto& t = info_[std::size_t(i)];
          float* r = info.ptr<float>(i);
          r[0] = float(t.head_dx), r[1] = float(t.head_dy), r[2] = t.yaw_deg, r[3] = t.elevation_deg, r[4] = t.roll_deg;
          r[5] = float(int(t.pose)), r[6] = float(t.patch_dx), r[7] = float(t.patch_dy);
          patches.push_back(t.patch);
        }
        fs << "info" << info;
        fs << "patches" << patches;
        fs << "detector" << "{";
        detector_->write(fs);
        fs << "}";
        fs << "class" << "{";
        detector_->writeClass(detail::kLinemodClass, fs);
        fs << "}";
      }
      std::filesystem::rename(tmp, path);  // never leave a half-written cache under the real name
    } catch (const cv::Exception& e) {
      throw FileError(path, std::string("cannot write the LINEMOD template cache: ") + e.what());
    } catch (const std::filesystem::filesystem_error& e) {
      throw FileError(path, std::string("cannot write the LINEMOD template cache: ") + e.what());
    }
  }

  /// Matches the templates around `c`: the window about the head, rescaled
  /// by (its depth / distance_m) and shifted in depth to distance_m, the
  /// silhouette `mask` kept (when `use_mask`), LINEMOD similarity of the best
  /// template whose head lands within head_tolerance_m of the candidate's.
  [[nodiscard]] HeadVerdict operator()(DepthViewMm depth_mm, const Intrinsics& K, const GroundPlane&, MaskView mask,
                                       const HeadCandidate& c) const {
    const auto m = best_match(depth_mm, K, mask, c);
    const bool ok = m.similarity >= mopt_.threshold && m.iou >= mopt_.min_iou;
    return {ok, ok ? 0.5f * (m.similarity / 100.0f + m.iou) : 0.0f};
  }

  /// The best match: LINEMOD similarity (percent, 0 when none), its
  /// silhouette IoU and template.
  struct Best {
    float similarity = 0;
    float iou = 0;
    int template_id = -1;
  };
  [[nodiscard]] Best best_match(DepthViewMm depth_mm, const Intrinsics& K, MaskView mask, const HeadCandidate& c) const {
    HAMON_ASSERT(detector_ && !info_.empty(), "LinemodVerifier used before build() or load()");
    const float z = c.head_camera.z();
    if (!(z > 0.3f) || !std::isfinite(z)) return {};
    const cv::Mat crop = window(depth_mm, K, mask, c);
    std::vector<cv::linemod::Match> matches;
    detector_->match({crop}, mopt_.threshold, matches, {detail::kLinemodClass});
    const float tol_px = mopt_.head_tolerance_m * float(topt_.intrinsics.fx) / topt_.distance_m;
    // Matches come best first; the head-aligned ones are silhouette-checked.
    Best best;
    int checked = 0;
    for (const auto& m : matches) {
      const auto& t = info_[std::size_t(m.template_id)];
      const float du = float(m.x + t.head_dx - mopt_.crop_px / 2), dv = float(m.y + t.head_dy - mopt_.head_row);
      if (du * du + dv * dv > tol_px * tol_px) continue;
      const float iou = silhouette_iou(crop, t, m.x + t.patch_dx, m.y + t.patch_dy);
      if (best.template_id < 0 || (iou >= mopt_.min_iou) > (best.iou >= mopt_.min_iou) ||
          ((iou >= mopt_.min_iou) == (best.iou >= mopt_.min_iou) && m.similarity + 100 * iou > best.similarity + 100 * best.iou))
        best = {m.similarity, iou, m.template_id};
      if (++checked >= mopt_.checked_matches) break;
    }
    return best;
  }

  /// The candidate's window at template scale (CV_16U), for pictures and tests.
  [[nodiscard]] cv::Mat window(DepthViewMm depth_mm, const Intrinsics& K, MaskView mask, const HeadCandidate& c) const {
    const int S = mopt_.crop_px;
    cv::Mat out(S, S, CV_16U, cv::Scalar(0));
    const float z = c.head_camera.z();
    // Source pixels per template pixel: the body is smaller by distance_m / z
    // and the focal lengths may differ (VGA input, QVGA templates).
    const float su = float(K.fx / topt_.intrinsics.fx) * topt_.distance_m / z;
    const float sv = float(K.fy / topt_.intrinsics.fy) * topt_.distance_m / z;
    const int shift = int(std::lround(1000.0f * (topt_.distance_m - z)));
    const bool masked = mopt_.use_mask && !mask.empty();
    for (int j = 0; j < S; ++j) {
      const int v = round_to_pixel(float(c.v) + float(j - mopt_.head_row) * sv);
      if (v < 0 || v >= depth_mm.height()) continue;
      auto* row = out.ptr<std::uint16_t>(j);
      for (int i = 0; i < S; ++i) {
        const int u = round_to_pixel(float(c.u) + float(i - S / 2) * su);
        if (u < 0 || u >= depth_mm.width()) continue;
        const int d = depth_mm(u, v);
        if (!d || (masked && !mask(u, v))) continue;
        const int ds = d + shift;
        if (ds > 0 && ds < 65535) row[i] = std::uint16_t(ds);
      }
    }
    return out;
  }

  [[nodiscard]] int size() const noexcept { return int(info_.size()); }

 private:
  // IoU of the template's mask (placed at x0, y0 in the window) and the
  // window's pixels within depth_tolerance_m of the template's depth, inside
  // the template's rectangle: a flat cupboard front fills the rectangle's
  // corners beside the head, a head on shoulders leaves them empty.
  [[nodiscard]] float silhouette_iou(const cv::Mat& win, const LinemodTemplateInfo& t, int x0, int y0) const {
    const int tol = int(1000.0f * mopt_.depth_tolerance_m);
    // Counts over the whole rectangle and over its top half (the head, where
    // a box differs most from a person); the verdict takes the smaller IoU.
    int inter[2] = {0, 0}, tmpl[2] = {0, 0}, query[2] = {0, 0};
    for (int v = 0; v < t.patch.rows; ++v) {
      const int y = y0 + v, part = 2 * v < t.patch.rows ? 1 : 0;
      const bool row_in = y >= 0 && y < win.rows;
      const auto* tp = t.patch.ptr<std::uint16_t>(v);
      const auto* wp = row_in ? win.ptr<std::uint16_t>(y) : nullptr;
      for (int u = 0; u < t.patch.cols; ++u) {
        const int x = x0 + u;
        const int q = (row_in && x >= 0 && x < win.cols) ? wp[x] : 0;
        const bool in_t = tp[u] != 0;
        // The window's pixels near the template's depth (or near the head's
        // depth where the template is empty) count as the candidate's.
        const bool in_q = q != 0 && std::abs(q - int(in_t ? tp[u] : 1000.0f * topt_.distance_m)) < (in_t ? tol : 3 * tol);
        for (int k = 0; k <= part; ++k) {
          tmpl[k] += in_t;
          query[k] += in_q;
          inter[k] += in_t && in_q;
        }
      }
    }
    float iou = 1.0f;
    for (int k = 0; k < 2; ++k) {
      const int uni = tmpl[k] + query[k] - inter[k];
      iou = std::min(iou, uni > 0 ? float(inter[k]) / float(uni) : 0.0f);
    }
    return iou;
  }

 public:
  [[nodiscard]] const std::vector<LinemodTemplateInfo>& templates() const noexcept { return info_; }
  [[nodiscard]] const LinemodMatchOptions& match_options() const noexcept { return mopt_; }
  /// Changes the matching options (the templates stay).
  void set_match_options(const LinemodMatchOptions& m) {
    m.validate();
    mopt_ = m;
  }
  /// The cache key of the templates (LinemodTemplateOptions::key at build time).
  [[nodiscard]] const std::string& key() const noexcept { return key_; }

 private:
  LinemodTemplateOptions topt_;
  LinemodMatchOptions mopt_;
  cv::Ptr<cv::linemod::Detector> detector_;
  std::vector<LinemodTemplateInfo> info_;
  std::string key_;
};

static_assert(HeadVerifierFor<LinemodVerifier>);

}  // namespace hamon::detect
