#pragma once
/// \file
/// The single-shot body-part classifier of seed 5.2.1 (Shotton et al. 2011)
/// replacing NiTE: per-pixel probabilities of 22 body parts on a person's
/// depth (`DepthFeature`; background and missing depth read as a large
/// constant), joints by weighted Gaussian mean shift per part
/// (mean_shift.hpp), and the body orientation of seed 3.5 (orientation.hpp)
/// from a second forest with joint part-group x orientation leaves.
///
/// Parts: the 10 rendered parts of the seed's body (body::Human10Layout)
/// split into 22 finer parts (the seed used 32), computed from the ground
/// truth joints: the head and the four torso quadrants left / right of the
/// shoulder line's normal plane and above / below the torso joint, every limb
/// part in a proximal and a distal half along its bone. Finer parts put part
/// boundaries where the joints are.
///
/// Joints (NiTE's 15): each joint j is an affine combination of up to
/// three part-set modes, J = w_a m_A + w_b m_B + (1 - w_a - w_b) m_C, pushed
/// back along the viewing ray by zeta_j metres (modes lie on the visible
/// surface, joints inside the body). The sets are fixed (`kJointSources`):
/// the head's and the torso's own modes (w = 1); the neck between head and
/// upper torso; shoulders from the upper torso quadrant and both upper-arm
/// halves, hips from the lower torso quadrant and both thigh halves, elbows
/// and knees from the halves that meet there and the limb half before them,
/// hands and feet by extrapolating along the forearm / shin halves. The
/// weights and zeta_j are fitted by least squares on held-apart training
/// frames through the trained classifier (`calibrate_joints`) and stored in
/// the model; when the third mode is missing the fitted two-mode weight is
/// used, when only one mode exists that mode. A joint's confidence is the
/// visible area of its parts, a / (a + 20 cm^2), the smallest of them.
///
/// Training data: `BodyPartDataGenerator` renders Human10 bodies of many
/// shapes (g, s) in procedural and BVH motions, at random orientations
/// (-120..120 degrees relative to the camera), distances and camera
/// placements (height 1.0-1.5 m, tilt 0-25 degrees), some behind occluders,
/// with the Kinect sensor model. `train_body_part_model` trains both forests
/// through hamon's trainer (all threads, deterministic for a seed, progress).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "hamon/body/bvh.hpp"
#include "hamon/body/human10.hpp"
#include "hamon/body/motion.hpp"
#include "hamon/body/procedural_motion.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/core/progress.hpp"
#include "hamon/core/random.hpp"
#include "hamon/core/skeleton.hpp"
#include "hamon/forest/depth_feature.hpp"
#include "hamon/forest/forest.hpp"
#include "hamon/forest/mean_shift.hpp"
#include "hamon/forest/objectives.hpp"
#include "hamon/forest/orientation.hpp"
#include "hamon/forest/train.hpp"
#include "hamon/render/camera_placement.hpp"
#include "hamon/render/labels.hpp"
#include "hamon/render/scene.hpp"
#include "hamon/render/synthetic_sequence.hpp"

namespace hamon::forest {

/// The 22 parts of the classifier (person's left / right).
enum class BodyPart : std::uint8_t {
  head_left, head_right, torso_upper_left, torso_upper_right, torso_lower_left, torso_lower_right,
  left_upper_arm_prox, left_upper_arm_dist, left_forearm_prox, left_forearm_dist,
  right_upper_arm_prox, right_upper_arm_dist, right_forearm_prox, right_forearm_dist,
  left_thigh_prox, left_thigh_dist, left_shin_prox, left_shin_dist,
  right_thigh_prox, right_thigh_dist, right_shin_prox, right_shin_dist,
};
inline constexpr int kNumBodyParts = 22;
/// Label of pixels that are not the person in part label images.
inline constexpr std::uint8_t kNotPerson = 255;

inline constexpr std::array<std::string_view, kNumBodyParts> kBodyPartNames = {
    "head_left", "head_right", "torso_upper_left", "torso_upper_right", "torso_lower_left", "torso_lower_right",
    "left_upper_arm_prox", "left_upper_arm_dist", "left_forearm_prox", "left_forearm_dist",
    "right_upper_arm_prox", "right_upper_arm_dist", "right_forearm_prox", "right_forearm_dist",
    "left_thigh_prox", "left_thigh_dist", "left_shin_prox", "left_shin_dist",
    "right_thigh_prox", "right_thigh_dist", "right_shin_prox", "right_shin_dist"};

/// The 10-part (Human10Layout) part of each fine part.
inline constexpr std::array<int, kNumBodyParts> kCoarsePartOf = {1, 1, 0, 0, 0, 0, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9};

/// Part groups of the orientation forest (seed 3.5: joint part x orientation
/// leaves): the four torso quadrants (the parts orientation is read from),
/// head, arms, legs.
inline constexpr int kNumOrientationGroups = 7;
inline constexpr std::array<int, kNumBodyParts> kOrientationGroupOf = {4, 4, 0, 1, 2, 3, 5, 5, 5, 5, 5, 5, 5, 5, 6, 6, 6, 6, 6, 6, 6, 6};
inline constexpr std::array<int, 4> kTorsoGroups = {0, 1, 2, 3};
/// The parts' side evidence for the orientation's front / back mirror
/// (PartSideEvidence): a person turned left shows the camera more of their
/// right side. +1 for the person's right parts, -1 for the left ones.
inline constexpr std::array<float, kNumBodyParts> kPartTurnedLeftSign = {
    -1, 1, -1, 1, -1, 1, -1, -1, -1, -1, 1, 1, 1, 1, -1, -1, -1, -1, 1, 1, 1, 1};

namespace detail {
constexpr std::uint32_t bits(std::initializer_list<int> parts) {
  std::uint32_t m = 0;
  for (int p : parts) m |= 1u << p;
  return m;
}
}  // namespace detail

/// The part sets (bit masks over BodyPart) whose modes make each joint (NiTE
/// order); c = 0: two modes only; a == b: the mode of one set.
struct JointSource {
  std::uint32_t a, b, c;
  float bandwidth_scale = 1.f;  ///< times MeanShiftOptions::bandwidth_m (broad flat parts need a wider kernel)
};
inline constexpr std::array<JointSource, kJointCount> kJointSources = {{
    {detail::bits({0, 1}), detail::bits({0, 1}), 0, 1.5f},               // head: the head's mode
    {detail::bits({0, 1}), detail::bits({2, 3}), 0, 2.f},                // neck: head / upper torso
    {detail::bits({2, 3, 4, 5}), detail::bits({2, 3, 4, 5}), 0, 3.f},    // torso: the torso's centre
    {detail::bits({2}), detail::bits({6}), detail::bits({7})},           // left shoulder: upper torso, upper arm halves
    {detail::bits({7}), detail::bits({8}), detail::bits({6})},           // left elbow: upper arm / forearm
    {detail::bits({8}), detail::bits({9}), detail::bits({7})},           // left hand: along the forearm
    {detail::bits({3}), detail::bits({10}), detail::bits({11})},
    {detail::bits({11}), detail::bits({12}), detail::bits({10})},
    {detail::bits({12}), detail::bits({13}), detail::bits({11})},
    {detail::bits({4}), detail::bits({14}), detail::bits({15})},         // left hip: lower torso, thigh halves
    {detail::bits({15}), detail::bits({16}), detail::bits({14})},        // left knee: thigh / shin
    {detail::bits({16}), detail::bits({17}), detail::bits({15})},        // left foot: along the shin
    {detail::bits({5}), detail::bits({18}), detail::bits({19})},
    {detail::bits({19}), detail::bits({20}), detail::bits({18})},
    {detail::bits({20}), detail::bits({21}), detail::bits({19})},
}};

/// Fine part labels (0..21, kNotPerson elsewhere) of a rendered frame from
/// its coarse part labels (render labels 1..10 of the subject), its ideal
/// depth and its ground-truth joints (see the file comment).
inline LabelImage fine_part_labels(const render::SyntheticFrame& f) {
  const int W = f.labels.width(), H = f.labels.height();
  LabelImage out(W, H, kNotPerson);
  const auto& J = f.joints_cam;
  auto j = [&](Joint k) { return J[k]; };
  Eigen::Vector3f r = j(Joint::right_shoulder) - j(Joint::left_shoulder);
  if (r.norm() < 1e-6f) r = Eigen::Vector3f::UnitX();
  r.normalize();
  Eigen::Vector3f up = j(Joint::neck) - 0.5f * (j(Joint::left_hip) + j(Joint::right_hip));
  if (up.norm() < 1e-6f) up = -Eigen::Vector3f::UnitY();
  up.normalize();
  struct Bone {
    Joint p, d;
    int fine;
  };
  // coarse part 2.. 9: proximal and distal joints, first fine part
  const Bone bones[8] = {{Joint::left_shoulder, Joint::left_elbow, 6},  {Joint::left_elbow, Joint::left_hand, 8},
                         {Joint::right_shoulder, Joint::right_elbow, 10}, {Joint::right_elbow, Joint::right_hand, 12},
                         {Joint::left_hip, Joint::left_knee, 14},       {Joint::left_knee, Joint::left_foot, 16},
                         {Joint::right_hip, Joint::right_knee, 18},     {Joint::right_knee, Joint::right_foot, 20}};
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const int c = render::part_of_label(f.labels(u, v));
      if (c < 0 || c >= 10 || f.person(u, v) != 1) continue;
      const std::uint16_t d = f.depth_clean_mm(u, v);
      if (d == 0) continue;
      const Eigen::Vector3f x = f.intrinsics.back_project(float(u), float(v), 0.001f * float(d));
      int fine;
      if (c == 1) {
        fine = (x - j(Joint::head)).dot(r) < 0 ? 0 : 1;
      } else if (c == 0) {
        const Eigen::Vector3f q = x - j(Joint::torso);
        fine = 2 + (q.dot(up) > 0 ? 0 : 2) + (q.dot(r) < 0 ? 0 : 1);
      } else {
        const Bone& b = bones[c - 2];
        const Eigen::Vector3f P = j(b.p), D = j(b.d), e = D - P;
        const float t = e.squaredNorm() > 1e-8f ? (x - P).dot(e) / e.squaredNorm() : 0.f;
        fine = b.fine + (t < 0.5f ? 0 : 1);
      }
      out(u, v) = std::uint8_t(fine);
    }
  return out;
}

// --------------------------------------------------------------------------
// Training data

/// What the training (and evaluation) frames look like (validated once).
struct BodyPartDataOptions {
  int num_shapes = 12;                          ///< body shapes (g, s) drawn once
  double g_min = 0.86, g_max = 1.12;            ///< overall scale g (seed 5.3.1.1)
  double s_min = -0.12, s_max = 0.35;           ///< width s
  double distance_min_m = 1.4, distance_max_m = 4.2;  ///< camera to person on the floor
  double azimuth_max_deg = 16;                  ///< person's bearing off the optical axis
  double height_min_m = 1.0, height_max_m = 1.5;      ///< camera height
  double tilt_min_deg = 0, tilt_max_deg = 25;   ///< camera tilt down
  double yaw_min_deg = -120, yaw_max_deg = 120; ///< body orientation relative to the camera (orientation.hpp)
  double occluder_probability = 0.15;           ///< a box between camera and person
  bool sensor_noise = true;                     ///< the Kinect sensor model (render/sensor_model.hpp)
  Intrinsics intrinsics = Intrinsics::kinect_qvga();
  std::vector<std::filesystem::path> bvh_files; ///< BVH motions added to the procedural ones
  std::uint64_t seed = 1;

  void validate() const {
    if (num_shapes < 1) throw ConfigError("BodyPartDataOptions::num_shapes", ">= 1");
    if (!(g_min > 0.3 && g_min <= g_max && g_max < 2)) throw ConfigError("BodyPartDataOptions::g_min/g_max", "0.3 < g_min <= g_max < 2");
    if (!(s_min > -0.9 && s_min <= s_max && s_max < 3)) throw ConfigError("BodyPartDataOptions::s_min/s_max", "-0.9 < s_min <= s_max < 3");
    if (!(distance_min_m > 0.5 && distance_min_m <= distance_max_m && distance_max_m < 10))
      throw ConfigError("BodyPartDataOptions::distance_min_m/max", "0.5 < min <= max < 10 metres");
    if (!(azimuth_max_deg >= 0 && azimuth_max_deg < 40)) throw ConfigError("BodyPartDataOptions::azimuth_max_deg", "degrees in [0, 40)");
    if (!(height_min_m > 0.2 && height_min_m <= height_max_m && height_max_m < 3)) throw ConfigError("BodyPartDataOptions::height_min_m/max", "0.2 < min <= max < 3 metres");
    if (!(tilt_min_deg > -45 && tilt_min_deg <= tilt_max_deg && tilt_max_deg < 60)) throw ConfigError("BodyPartDataOptions::tilt_min_deg/max", "-45 < min <= max < 60 degrees");
    if (!(yaw_min_deg >= -180 && yaw_min_deg <= yaw_max_deg && yaw_max_deg <= 180)) throw ConfigError("BodyPartDataOptions::yaw_min_deg/max", "-180 <= min <= max <= 180 degrees");
    if (!(occluder_probability >= 0 && occluder_probability <= 1)) throw ConfigError("BodyPartDataOptions::occluder_probability", "in [0, 1]");
    intrinsics.validate();
  }
};

/// One rendered person with its fine part labels and orientation.
struct BodyPartSample {
  render::SyntheticFrame frame;  ///< depth_mm (sensor), mask, joints_cam (ground truth) ...
  LabelImage parts;              ///< fine parts 0..21, kNotPerson elsewhere
  double orientation_deg = 0;    ///< ground truth (orientation.hpp)
  bool occluded = false;         ///< an occluder box was placed in front
  std::string motion;            ///< name of the motion
  double shape_g = 1, shape_s = 0;  ///< the body shape (BodyPartDataOptions' g and s)
};

namespace detail {
inline std::uint64_t bp_mix(std::uint64_t a, std::uint64_t b) { return mix_seed(a, b); }
}  // namespace detail

/// Renders training and test people deterministically: sample(i) depends
/// only on the options and i (thread-safe, any order).
class BodyPartDataGenerator {
 public:
  explicit BodyPartDataGenerator(BodyPartDataOptions opt) : opt_(std::move(opt)) {
    opt_.validate();
    std::vector<body::Bvh> bvhs;
    for (const auto& f : opt_.bvh_files) bvhs.push_back(body::read_bvh(f));
    Rng rng(detail::bp_mix(opt_.seed, 0x5A4E5));
    const body::Human10 human;
    namespace mo = body::motions;
    for (int k = 0; k < opt_.num_shapes; ++k) {
      Shape s;
      s.g = rng.uniform(opt_.g_min, opt_.g_max);
      s.s = rng.uniform(opt_.s_min, opt_.s_max);
      s.rig = std::make_shared<body::BodyRig<body::Human10>>(human, body::RigOptions{float(s.s)});
      const auto mb = body::MotionBody::of(*s.rig, s.g);
      s.motions = {{"stand", mo::stand(mb, 5)},          {"walk", mo::walk(mb, 4, 1.0)},
                   {"walk-slow", mo::walk(mb, 4, 0.6)},  {"turn", mo::turn_around(mb, 2)},
                   {"sit", mo::sit_idle(mb, 6)},         {"sit-down", mo::sit_down(mb, 2.5)},
                   {"wave", mo::wave(mb, 4)},            {"wave-seated", mo::wave(mb, 4, true)},
                   {"drink", mo::drink(mb, 5)},          {"reach", mo::reach_forward(mb, 4)},
                   {"bend", mo::bend(mb, 4, 0.8)},       {"leg-crossing", mo::leg_crossing(mb, 5)}};
      for (std::size_t b = 0; b < bvhs.size(); ++b)
        s.motions.push_back({"bvh:" + opt_.bvh_files[b].filename().string(), body::retarget_bvh(bvhs[b], mb)});
      shapes_.push_back(std::move(s));
    }
  }
  [[nodiscard]] const BodyPartDataOptions& options() const noexcept { return opt_; }

  /// Person number i.
  [[nodiscard]] BodyPartSample sample(std::size_t i) const {
    Rng rng(detail::bp_mix(opt_.seed, 0x9000 + i));
    const double deg = std::numbers::pi / 180.0;
    const Shape& shape = shapes_[std::size_t(rng.uniform_int(0, std::int64_t(shapes_.size()) - 1))];
    const auto& [name, motion] = shape.motions[std::size_t(rng.uniform_int(0, std::int64_t(shape.motions.size()) - 1))];
    body::HumanPose p = motion(rng.uniform(0.0, motion.duration));
    render::CameraPlacement cam;
    cam.height_m = rng.uniform(opt_.height_min_m, opt_.height_max_m);
    cam.tilt_rad = rng.uniform(opt_.tilt_min_deg, opt_.tilt_max_deg) * deg;
    const double dist = rng.uniform(opt_.distance_min_m, opt_.distance_max_m);
    const double phi = rng.uniform(-opt_.azimuth_max_deg, opt_.azimuth_max_deg) * deg;
    const double theta = rng.uniform(opt_.yaw_min_deg, opt_.yaw_max_deg) * deg;
    // Turn the pose so that its heading is the camera-facing heading plus
    // theta, then put the root at the chosen spot (heading 0 faces +y).
    const double facing = std::atan2(std::cos(phi), -std::sin(phi));
    const Eigen::Quaterniond R(Eigen::AngleAxisd(facing + theta - body::heading(p), Eigen::Vector3d::UnitZ()));
    p.rotations[0] = R * p.rotations[0];
    p.translation = R * p.translation;
    p.translation.x() = dist * std::cos(phi);
    p.translation.y() = dist * std::sin(phi);

    render::SequenceOptions so;
    so.render.intrinsics = opt_.intrinsics;
    so.camera = cam;
    so.frames = 1;
    so.sensor_noise = opt_.sensor_noise;
    so.seed = detail::bp_mix(opt_.seed, 0x7000 + i);
    so.scene = render::Scene{};
    BodyPartSample out;
    if (rng.uniform() < opt_.occluder_probability) {
      const double od = dist - rng.uniform(0.5, 0.9), oa = phi + rng.uniform(-0.08, 0.08);
      const Eigen::Vector3f size(float(rng.uniform(0.3, 0.8)), 0.3f, float(rng.uniform(0.5, 1.1) * cam.height_m / 1.3));
      so.scene.add(render::make_box(size, {150, 130, 110}, render::label_of(render::SceneClass::occluder))
                       .place(float(od * std::cos(oa)), float(od * std::sin(oa)), float(oa + std::numbers::pi / 2)));
      out.occluded = true;
    }
    auto rig = shape.rig;
    const render::SyntheticSequence seq([rig, p](double) { return body::pose_body(*rig, p); }, so);
    out.frame = seq.frame(0);
    out.parts = fine_part_labels(out.frame);
    const Eigen::Vector3d forward = p.rotations[0] * Eigen::Vector3d::UnitY();
    out.orientation_deg = body_orientation_deg(forward, p.translation, cam.world_T_camera().translation);
    out.motion = name;
    out.shape_g = shape.g;
    out.shape_s = shape.s;
    return out;
  }

 private:
  struct Shape {
    double g = 1, s = 0;
    std::shared_ptr<const body::BodyRig<body::Human10>> rig;
    std::vector<std::pair<std::string, body::Motion>> motions;
  };
  BodyPartDataOptions opt_;
  std::vector<Shape> shapes_;
};

// --------------------------------------------------------------------------
// The model

/// Joint calibration (see the file comment): three-mode weights (w_a, w_b),
/// the two-mode weight w2 (J = w2 m_A + (1 - w2) m_B) and the push-back zeta.
struct JointCalibration {
  std::array<float, kJointCount> wa{}, wb{}, w2{};
  std::array<float, kJointCount> zeta_m{};
  JointCalibration() {
    w2.fill(0.5f);
    wa.fill(0.34f);
    wb.fill(0.33f);
    for (Joint j : {Joint::head, Joint::torso}) w2[index(j)] = wa[index(j)] = 1.f, wb[index(j)] = 0.f;
    zeta_m.fill(0.04f);
  }
};

/// Inference options (validated once).
struct BodyPartOptions {
  /// Kernel width 0.12 m (times the per-joint scale of kJointSources) and a
  /// vote threshold of 0.55: chosen on 150 held-apart people (eval-bodyparts,
  /// data seed 1001): 0.06 m / 0.1 gave 51 % of the joints within 0.1 m, 0.12 m / 0.55 63 %.
  MeanShiftOptions mean_shift = [] {
    MeanShiftOptions o;
    o.bandwidth_m = 0.12f;
    return o;
  }();
  float min_part_probability = 0.55f;  ///< pixels below this part-set probability do not vote for its mode
  float min_area_m2 = 0.0003f;        ///< a part set with less visible area (3 cm^2) gives no mode
  float confidence_area_m2 = 0.002f;  ///< confidence = a / (a + this)
  float fallback_confidence = 0.3f;   ///< factor when only one of a joint's two modes exists
  int min_pixels = 50;                ///< fewer foreground pixels: no estimate
  OrientationOptions orientation;
  /// Seed 3.5 marginalises the orientation leaves over the torso groups only
  /// (false); true (the default) uses every part group, which eval-orientation
  /// measures as better on rendered people on every test seed (legs and feet
  /// tell a profile's direction; docs/forest.md).
  bool orientation_all_groups = true;
  void validate() const {
    mean_shift.validate();
    orientation.validate();
    if (!(min_part_probability >= 0 && min_part_probability < 1)) throw ConfigError("BodyPartOptions::min_part_probability", "in [0, 1)");
    if (!(min_area_m2 >= 0)) throw ConfigError("BodyPartOptions::min_area_m2", ">= 0 square metres");
    if (!(confidence_area_m2 > 0)) throw ConfigError("BodyPartOptions::confidence_area_m2", "> 0 square metres");
    if (!(fallback_confidence >= 0 && fallback_confidence <= 1)) throw ConfigError("BodyPartOptions::fallback_confidence", "in [0, 1]");
    if (min_pixels < 1) throw ConfigError("BodyPartOptions::min_pixels", ">= 1");
  }
};

/// The trained model: part forest, orientation forest, joint calibration.
struct BodyPartModel {
  Forest<DepthFeature> parts;        ///< leaves: kNumBodyParts probabilities
  Forest<DepthFeature> orientation;  ///< leaves: kNumOrientationGroups x 32 joint histogram (may be empty)
  Forest<DepthFeature> direction;    ///< leaves: p(turned right), p(turned left) (may be empty; orientation.hpp)
  /// The profile side decision over per-group evidence (orientation.hpp's
  /// SideModel, train_side_model); empty: the fixed rule.
  SideModel side;
  JointCalibration joints;

  /// 2 added the direction forest, 3 the side model, 4 its side descriptor;
  /// version 1 to 3 files still load.
  static constexpr std::uint32_t kVersion = 4;

  /// Writes the versioned model file: magic "HAMONBP\n", version, part and
  /// group counts, the joint calibration, then both forests with their leaf
  /// distributions stored sparsely and quantised to 16 bits.
  void save(const std::filesystem::path& path) const;
  /// Reads a model; a missing, truncated, foreign, wrong-version or
  /// inconsistent file throws FileError naming the file.
  static BodyPartModel load(const std::filesystem::path& path);
};

namespace detail {
inline constexpr char kBpMagic[8] = {'H', 'A', 'M', 'O', 'N', 'B', 'P', '\n'};

/// A leaf distribution as 16-bit counts summing to exactly 65535 (largest
/// remainders; ties to the lower index), all zero for an all-zero leaf. The
/// loader divides by the sum, so loading and saving again gives the same
/// counts: a model file survives any number of load / save round trips.
inline void quantise_leaf(const float* p, int n, std::vector<std::uint16_t>& q) {
  q.assign(std::size_t(n), 0);
  double sum = 0;
  for (int k = 0; k < n; ++k) sum += std::max(0.0, double(p[k]));
  if (!(sum > 0) || !std::isfinite(sum)) return;
  std::vector<std::pair<double, int>> rest;
  long total = 0;
  for (int k = 0; k < n; ++k) {
    const double x = std::max(0.0, double(p[k])) / sum * 65535.0;
    const double fl = std::floor(x);
    q[std::size_t(k)] = std::uint16_t(fl);
    total += long(fl);
    if (x > fl) rest.emplace_back(x - fl, k);
  }
  std::sort(rest.begin(), rest.end(), [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
  for (std::size_t i = 0; i < rest.size() && total < 65535; ++i, ++total) ++q[std::size_t(rest[i].second)];
}

inline void write_bp_forest(std::ostream& out, const Forest<DepthFeature>& f) {
  write_pod(out, std::uint32_t(f.num_trees()));
  if (f.num_trees() == 0) return;
  const auto opt = f.feature().options();
  write_pod(out, std::uint32_t(sizeof opt));
  write_pod(out, opt);
  write_pod(out, std::uint32_t(f.leaf_dim()));
  for (const auto& t : f.trees()) {
    write_pod(out, std::int32_t(t.depth));
    write_pod(out, std::uint64_t(t.nodes.size()));
    for (const auto& n : t.nodes) {
      write_pod(out, n.params);
      write_pod(out, n.threshold);
      write_pod(out, n.child);
    }
    const std::size_t nl = t.num_leaves(f.leaf_dim());
    write_pod(out, std::uint64_t(nl));
    std::vector<std::uint16_t> q;
    for (std::size_t l = 0; l < nl; ++l) {
      quantise_leaf(t.leaves.data() + l * std::size_t(f.leaf_dim()), f.leaf_dim(), q);
      std::uint32_t nnz = 0;
      for (auto v : q) nnz += v > 0;
      write_pod(out, nnz);
      for (int k = 0; k < f.leaf_dim(); ++k)
        if (q[std::size_t(k)] > 0) {
          write_pod(out, std::uint16_t(k));
          write_pod(out, q[std::size_t(k)]);
        }
    }
  }
}

inline Forest<DepthFeature> read_bp_forest(Reader& r, const std::filesystem::path& path, int expected_leaf_dim) {
  using Params = DepthFeature::Params;
  const auto ntrees = r.pod<std::uint32_t>("tree count");
  if (ntrees == 0) return {};
  if (ntrees > 64) r.fail("corrupt tree count " + std::to_string(ntrees));
  if (r.pod<std::uint32_t>("feature options size") != sizeof(DepthFeature::Options)) r.fail("feature options size differs");
  const auto opt = r.pod<DepthFeature::Options>("feature options");
  const auto ld = r.pod<std::uint32_t>("leaf dim");
  if (int(ld) != expected_leaf_dim) r.fail("leaf dimension " + std::to_string(ld) + ", expected " + std::to_string(expected_leaf_dim));
  const auto file_size = std::filesystem::file_size(path);
  std::vector<Tree<Params>> trees(ntrees);
  for (auto& t : trees) {
    t.depth = r.pod<std::int32_t>("tree depth");
    const auto nn = r.pod<std::uint64_t>("node count");
    if (nn == 0 || nn > file_size / 16) r.fail("corrupt node count");
    t.nodes.resize(nn);
    for (auto& n : t.nodes) {
      n.params = r.pod<Params>("node");
      n.threshold = r.pod<float>("node");
      n.child = r.pod<std::int32_t>("node");
    }
    const auto nl = r.pod<std::uint64_t>("leaf count");
    if (nl == 0 || nl > nn) r.fail("corrupt leaf count");
    t.leaves.assign(nl * ld, 0.f);
    for (std::size_t l = 0; l < nl; ++l) {
      const auto nnz = r.pod<std::uint32_t>("leaf entry count");
      if (nnz > ld) r.fail("corrupt leaf entry count");
      float* p = t.leaves.data() + l * ld;
      double sum = 0;
      for (std::uint32_t e = 0; e < nnz; ++e) {
        const auto k = r.pod<std::uint16_t>("leaf entry");
        const auto q = r.pod<std::uint16_t>("leaf entry");
        if (k >= ld) r.fail("corrupt leaf entry index");
        p[k] = float(q) / 65535.f;
        sum += p[k];
      }
      if (sum > 0)  // undo the quantisation's drift from 1
        for (std::uint32_t k = 0; k < ld; ++k) p[k] = float(p[k] / sum);
    }
    for (std::size_t i = 0; i < t.nodes.size(); ++i) {
      const auto& n = t.nodes[i];
      if (n.child >= 0 && (std::size_t(n.child) <= i || std::size_t(n.child) + 1 >= t.nodes.size()))
        r.fail("corrupt tree: node " + std::to_string(i) + " has child index " + std::to_string(n.child));
      if (n.child < 0 && std::uint64_t(n.leaf_index()) >= nl)
        r.fail("corrupt tree: node " + std::to_string(i) + " refers to missing leaf " + std::to_string(n.leaf_index()));
    }
  }
  try {
    return Forest<DepthFeature>(DepthFeature(opt), int(ld), std::move(trees));
  } catch (const ConfigError& e) {
    throw FileError(path, std::string("corrupt feature options: ") + e.what());
  }
}
}  // namespace detail

inline void BodyPartModel::save(const std::filesystem::path& path) const {
  if (parts.num_trees() == 0) throw InputError("BodyPartModel::save: no part forest");
  std::ofstream out(path, std::ios::binary);
  if (!out) throw FileError(path, "cannot open for writing");
  out.write(detail::kBpMagic, sizeof detail::kBpMagic);
  detail::write_pod(out, kVersion);
  detail::write_pod(out, std::uint32_t(kNumBodyParts));
  detail::write_pod(out, std::uint32_t(kNumOrientationGroups));
  detail::write_pod(out, std::uint32_t(OrientationBins::kCount));
  for (std::size_t j = 0; j < kJointCount; ++j) {
    detail::write_pod(out, joints.wa[j]);
    detail::write_pod(out, joints.wb[j]);
    detail::write_pod(out, joints.w2[j]);
    detail::write_pod(out, joints.zeta_m[j]);
  }
  detail::write_bp_forest(out, parts);
  detail::write_bp_forest(out, orientation);
  detail::write_bp_forest(out, direction);
  detail::write_pod(out, std::uint32_t(side.weights.size()));
  detail::write_pod(out, side.descriptor);
  for (float w : side.weights) detail::write_pod(out, w);
  detail::write_pod(out, side.bias);
  out.write(hamon::forest::detail::kEnd, sizeof hamon::forest::detail::kEnd);
  if (!out) throw FileError(path, "write failed");
}

inline BodyPartModel BodyPartModel::load(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open body-part model");
  detail::Reader r(in, path);
  char magic[sizeof detail::kBpMagic];
  r.bytes(magic, sizeof magic, "magic");
  if (std::memcmp(magic, detail::kBpMagic, sizeof magic) != 0) r.fail("not a hamon body-part model (bad magic)");
  const auto version = r.pod<std::uint32_t>("version");
  if (version < 1 || version > kVersion)
    r.fail("body-part model version " + std::to_string(version) + ", expected 1 to " + std::to_string(kVersion));
  if (r.pod<std::uint32_t>("part count") != std::uint32_t(kNumBodyParts)) r.fail("part count differs from this build's 22 parts");
  if (r.pod<std::uint32_t>("group count") != std::uint32_t(kNumOrientationGroups)) r.fail("orientation group count differs");
  if (r.pod<std::uint32_t>("orientation bins") != std::uint32_t(OrientationBins::kCount)) r.fail("orientation bin count differs");
  BodyPartModel m;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    m.joints.wa[j] = r.pod<float>("joint calibration");
    m.joints.wb[j] = r.pod<float>("joint calibration");
    m.joints.w2[j] = r.pod<float>("joint calibration");
    m.joints.zeta_m[j] = r.pod<float>("joint calibration");
    if (!(std::abs(m.joints.wa[j]) < 100) || !(std::abs(m.joints.wb[j]) < 100) || !(std::abs(m.joints.w2[j]) < 100) ||
        !(std::abs(m.joints.zeta_m[j]) < 1))
      r.fail("corrupt joint calibration");
  }
  m.parts = detail::read_bp_forest(r, path, kNumBodyParts);
  if (m.parts.num_trees() == 0) r.fail("no part forest");
  m.orientation = detail::read_bp_forest(r, path, kNumOrientationGroups * OrientationBins::kCount);
  if (version >= 2) m.direction = detail::read_bp_forest(r, path, 2);
  if (version >= 3) {
    const auto nw = r.pod<std::uint32_t>("side model size");
    m.side.descriptor = version >= 4 ? r.pod<std::uint32_t>("side descriptor size") : 0;
    if (m.side.descriptor != 0 && m.side.descriptor != std::uint32_t(SideDescriptor::kSize))
      r.fail("side descriptor of " + std::to_string(m.side.descriptor) + " features, expected 0 or " + std::to_string(SideDescriptor::kSize));
    const auto groups_w = 2 * std::uint32_t(kNumOrientationGroups);
    if (nw != 0 && nw != groups_w + m.side.descriptor)
      r.fail("side model of " + std::to_string(nw) + " weights, expected 0 or " + std::to_string(groups_w + m.side.descriptor));
    m.side.weights.resize(nw);
    for (auto& w : m.side.weights) w = r.pod<float>("side model");
    m.side.bias = r.pod<float>("side model");
    for (float w : m.side.weights)
      if (!std::isfinite(w)) r.fail("corrupt side model");
    if (!std::isfinite(m.side.bias)) r.fail("corrupt side model");
  }
  char end[sizeof hamon::forest::detail::kEnd];
  r.bytes(end, sizeof end, "end marker");
  if (std::memcmp(end, hamon::forest::detail::kEnd, sizeof end) != 0) r.fail("corrupt end marker");
  return m;
}

// --------------------------------------------------------------------------
// Inference

/// Per-pixel part probabilities of one person.
struct PartProbabilities {
  int width = 0, height = 0;
  std::vector<std::uint32_t> pixels;  ///< foreground pixels, v * width + u
  std::vector<float> prob;            ///< kNumBodyParts per foreground pixel
  [[nodiscard]] const float* at(std::size_t i) const { return prob.data() + i * kNumBodyParts; }
  /// Argmax labels (kNotPerson off the person).
  [[nodiscard]] LabelImage labels() const {
    LabelImage out(width, height, kNotPerson);
    for (std::size_t i = 0; i < pixels.size(); ++i) out.pixels()[pixels[i]] = std::uint8_t(std::max_element(at(i), at(i) + kNumBodyParts) - at(i));
    return out;
  }
};

/// The tracker initialiser's input: a Skeleton (camera frame, metres) with
/// per-joint confidence (Skeleton::confidence, 0 = unknown).
struct JointEstimate {
  Skeleton skeleton;
  std::array<Mode, kJointCount> source_a{}, source_b{};  ///< the modes each joint came from (diagnostics)
  std::size_t foreground_pixels = 0;
};

class BodyPartClassifier {
 public:
  BodyPartClassifier() = default;
  explicit BodyPartClassifier(BodyPartModel model, BodyPartOptions opt = {}) : model_(std::move(model)), opt_(opt) {
    opt_.validate();
    if (model_.parts.num_trees() == 0 || model_.parts.leaf_dim() != kNumBodyParts)
      throw ConfigError("BodyPartClassifier model", "a part forest with 22-part leaves");
  }
  static BodyPartClassifier load(const std::filesystem::path& path, BodyPartOptions opt = {}) {
    return BodyPartClassifier(BodyPartModel::load(path), opt);
  }
  [[nodiscard]] const BodyPartModel& model() const noexcept { return model_; }
  [[nodiscard]] const BodyPartOptions& options() const noexcept { return opt_; }
  [[nodiscard]] bool has_orientation() const noexcept { return model_.orientation.num_trees() > 0; }
  /// The model resolves the front / back mirror of profiles (orientation.hpp).
  [[nodiscard]] bool has_direction() const noexcept { return model_.direction.num_trees() > 0; }

  /// The person's depth for the forests: depth (mm, 0 = none) outside `mask`
  /// (when not empty) set to background. Throws InputError on size mismatch.
  [[nodiscard]] DepthImageMm prepare(DepthViewMm depth_mm, MaskView mask) const {
    if (!mask.empty() && (mask.width() != depth_mm.width() || mask.height() != depth_mm.height()))
      throw InputError("body parts: mask " + std::to_string(mask.width()) + "x" + std::to_string(mask.height()) + " differs from depth " +
                       std::to_string(depth_mm.width()) + "x" + std::to_string(depth_mm.height()));
    return model_.parts.feature().prepare_depth(depth_mm, mask);
  }

  /// Part probabilities of every foreground pixel of a prepared depth image.
  [[nodiscard]] PartProbabilities probabilities(DepthViewMm prepared) const {
    PartProbabilities out;
    out.width = prepared.width();
    out.height = prepared.height();
    const auto& forest = model_.parts;
    const auto& f = forest.feature();
    const int w = prepared.width();
    for (int v = 0; v < prepared.height(); ++v)
      for (int u = 0; u < w; ++u)
        if (f.is_foreground(prepared(u, v))) out.pixels.push_back(std::uint32_t(v * w + u));
    out.prob.assign(out.pixels.size() * kNumBodyParts, 0.f);
    std::vector<const float*> leaves(out.pixels.size());
    const float inv = 1.f / float(forest.num_trees());
    for (std::size_t t = 0; t < forest.num_trees(); ++t) {
      leaves_at_pixels(forest, t, prepared, out.pixels, leaves.data());
      for (std::size_t i = 0; i < leaves.size(); ++i)
        for (int k = 0; k < kNumBodyParts; ++k) out.prob[i * kNumBodyParts + k] += inv * leaves[i][k];
    }
    return out;
  }
  /// Part labels (0..21, kNotPerson off the person) of a person's depth.
  [[nodiscard]] LabelImage label(DepthViewMm depth_mm, MaskView mask = {}) const {
    const auto prepared = prepare(depth_mm, mask);
    return probabilities(prepared.view()).labels();
  }

  /// The mean-shift mode of each distinct part set of kJointSources.
  /// Entry 3 j + k is set k (a, b, c) of joint j; empty when the set is
  /// unused (c = 0) or too little of it is seen.
  [[nodiscard]] std::array<std::optional<Mode>, kJointCount * 3> joint_modes(const PartProbabilities& pp, DepthViewMm prepared,
                                                                            const Intrinsics& K) const {
    std::array<std::optional<Mode>, kJointCount * 3> modes;
    std::vector<std::uint64_t> done_sets;  // part set and kernel width
    std::vector<std::optional<Mode>> done_modes;
    const float area = float(1.0 / (K.fx * K.fy));
    std::vector<Eigen::Vector3f> pts;
    std::vector<float> wts;
    for (std::size_t j = 0; j < kJointCount * 3; ++j) {
      const auto& src = kJointSources[j / 3];
      const std::uint32_t set = j % 3 == 0 ? src.a : (j % 3 == 1 ? src.b : src.c);
      if (set == 0) continue;
      MeanShiftOptions ms = opt_.mean_shift;
      ms.bandwidth_m *= src.bandwidth_scale;
      const std::uint64_t key = set | std::uint64_t(std::lround(ms.bandwidth_m * 1e5f)) << 32;
      if (auto it = std::find(done_sets.begin(), done_sets.end(), key); it != done_sets.end()) {
        modes[j] = done_modes[std::size_t(it - done_sets.begin())];
        continue;
      }
      pts.clear();
      wts.clear();
      for (std::size_t i = 0; i < pp.pixels.size(); ++i) {
        float p = 0;
        const float* pr = pp.at(i);
        for (int k = 0; k < kNumBodyParts; ++k)
          if (set >> k & 1u) p += pr[k];
        if (p < opt_.min_part_probability) continue;
        const int u = int(pp.pixels[i] % std::uint32_t(pp.width)), v = int(pp.pixels[i] / std::uint32_t(pp.width));
        const float z = 0.001f * float(prepared(u, v));
        pts.push_back(K.back_project(float(u), float(v), z));
        wts.push_back(p * z * z * area);
      }
      std::optional<Mode> m = mean_shift_mode(pts, wts, ms);
      if (m && m->total_weight < opt_.min_area_m2) m.reset();
      done_sets.push_back(key);
      done_modes.push_back(m);
      modes[j] = m;
    }
    return modes;
  }

  /// The surface point of joint j from its modes (before the push-back):
  /// three modes, else the first two, else the one there is.
  [[nodiscard]] std::optional<Eigen::Vector3f> combine(std::size_t j, const std::optional<Mode>& a, const std::optional<Mode>& b,
                                                       const std::optional<Mode>& c) const {
    const auto& cal = model_.joints;
    if (a && b && c) return cal.wa[j] * a->position + cal.wb[j] * b->position + (1 - cal.wa[j] - cal.wb[j]) * c->position;
    if (a && b) return cal.w2[j] * a->position + (1 - cal.w2[j]) * b->position;
    if (a) return a->position;
    if (b) return b->position;
    return std::nullopt;
  }

  /// Joints from part probabilities (see the file comment).
  [[nodiscard]] JointEstimate joints_from(const PartProbabilities& pp, DepthViewMm prepared, const Intrinsics& K) const {
    const auto modes = joint_modes(pp, prepared, K);
    JointEstimate est;
    est.foreground_pixels = pp.pixels.size();
    auto conf = [&](const Mode& m) { return m.total_weight / (m.total_weight + opt_.confidence_area_m2); };
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const auto& a = modes[3 * j];
      const auto& b = modes[3 * j + 1];
      const auto& c3 = modes[3 * j + 2];
      if (a) est.source_a[j] = *a;
      if (b) est.source_b[j] = *b;
      const auto pos = combine(j, a, b, c3);
      if (!pos) continue;
      float cf = 1.f;
      int used = 0;
      for (const auto* m : {&a, &b, &c3})
        if (*m) cf = std::min(cf, conf(**m)), ++used;
      if (used == 1 && kJointSources[j].a != kJointSources[j].b) cf *= opt_.fallback_confidence;
      const Eigen::Vector3f c = *pos;
      if (!(c.z() > 0.05f)) continue;
      est.skeleton.positions[j] = c + model_.joints.zeta_m[j] * c.normalized();
      est.skeleton.confidence[j] = cf;
    }
    return est;
  }

  /// Joints of the person in `mask` (empty mask view: every pixel with
  /// depth is the person). Depth in mm (0 = none), intrinsics of the depth
  /// image. Nothing when the person has fewer than `min_pixels` pixels with
  /// depth (e.g. an all-zero mask or no depth); InputError on size mismatch.
  [[nodiscard]] std::optional<JointEstimate> estimate_joints(DepthViewMm depth_mm, MaskView mask, const Intrinsics& K) const {
    if (K.width != depth_mm.width() || K.height != depth_mm.height())
      throw InputError("body parts: intrinsics " + std::to_string(K.width) + "x" + std::to_string(K.height) + " differ from depth " +
                       std::to_string(depth_mm.width()) + "x" + std::to_string(depth_mm.height()));
    const auto prepared = prepare(depth_mm, mask);
    const auto pp = probabilities(prepared.view());
    if (pp.pixels.size() < std::size_t(opt_.min_pixels)) return std::nullopt;
    auto est = joints_from(pp, prepared.view(), K);
    if (est.skeleton.known_count() == 0) return std::nullopt;
    return est;
  }
  /// The same from metric depth (metres; 0, NaN and infinities are no reading).
  [[nodiscard]] std::optional<JointEstimate> estimate_joints(DepthViewM depth_m, MaskView mask, const Intrinsics& K) const {
    return estimate_joints(to_mm(depth_m).view(), mask, K);
  }

  /// Body orientation (seed 3.5, orientation.hpp) of the person in `mask`.
  /// Invalid (valid = false) when too few torso pixels are seen; throws
  /// InputError when the model has no orientation forest.
  [[nodiscard]] OrientationEstimate estimate_orientation(DepthViewMm depth_mm, MaskView mask = {}) const {
    if (!has_orientation()) throw InputError("body parts: the model has no orientation forest");
    return estimate_orientation_prepared(prepare(depth_mm, mask).view());
  }
  /// The same from depth already passed through prepare() (callers that also
  /// need the prepared image, e.g. for side_descriptor, prepare it once).
  [[nodiscard]] OrientationEstimate estimate_orientation_prepared(DepthViewMm prepared) const {
    if (!has_orientation()) throw InputError("body parts: the model has no orientation forest");
    static constexpr std::array<int, kNumOrientationGroups> kAll = {0, 1, 2, 3, 4, 5, 6};
    const PartSideEvidence sides{&model_.parts, kPartTurnedLeftSign, kOrientationGroupOf, &model_.side};
    if (opt_.orientation_all_groups)
      return forest::estimate_orientation(model_.orientation, prepared, kAll, opt_.orientation, &model_.direction, sides);
    return forest::estimate_orientation(model_.orientation, prepared, kTorsoGroups, opt_.orientation, &model_.direction, sides);
  }

  static DepthImageMm to_mm(DepthViewM depth_m) {
    DepthImageMm out(depth_m.width(), depth_m.height());
    for (int v = 0; v < depth_m.height(); ++v)
      for (int u = 0; u < depth_m.width(); ++u) {
        const float z = depth_m(u, v);
        out(u, v) = std::isfinite(z) && z > 0 && z < 65.f ? std::uint16_t(std::lround(z * 1000.f)) : std::uint16_t(0);
      }
    return out;
  }

 private:
  BodyPartModel model_;
  BodyPartOptions opt_{};
};

// --------------------------------------------------------------------------
// Training

/// Training options (validated once).
struct BodyPartTrainOptions {
  int frames = 1200;                ///< rendered training people (generator indices 0..frames-1)
  int calibration_frames = 150;     ///< held-apart people for the joint calibration (the following indices)
  int pixels_per_frame = 500;       ///< training pixels per person (Shotton: 2000 at VGA)
  bool train_orientation = true;
  /// The orientation forest learns one label per *person* (every pixel of a
  /// person has the same orientation), so its effective sample size is the
  /// number of people, not of pixels: it is trained on its own, larger set of
  /// people (generator indices 0..orientation_frames-1, rendered again; the
  /// renders are cheap) with fewer pixels each.
  int orientation_frames = 15000;
  int orientation_pixels_per_frame = 40;
  /// Also train on every orientation person mirrored left-right (the image
  /// flipped about its vertical centre line is a person at the opposite
  /// orientation, with the torso's left and right quadrants swapped): twice
  /// the people for free, and the forest cannot favour one turning direction.
  bool orientation_mirror = true;
  /// The direction forest (orientation.hpp, `estimate_orientation`'s
  /// `direction`): trained on the orientation people turned at least this far
  /// from the camera, where a profile and its mirror are both in range.
  bool train_direction = true;
  double direction_min_deg = 45;
  /// The direction forest's people: generator indices 0..direction_frames-1
  /// (the first orientation_frames of them are the orientation forest's
  /// people too), those turned at least direction_min_deg, and their mirrors.
  /// It learns one bit per person and keeps improving with more people where
  /// the orientation forest had saturated (docs/forest.md).
  int direction_frames = 40000;
  /// The side model (orientation.hpp's SideModel, train_side_model): fitted
  /// on this many further people, after every forest's training people (the
  /// forests' votes on their own training people would be overconfident).
  /// About 60 % of them are turned far enough to count.
  bool train_side = true;
  int side_frames = 12000;
  double side_l2 = 1e-2;  ///< ridge of the side model's logistic regression
  /// The side model also weighs the person's SideDescriptor (its whole
  /// depth-gradient layout: which way the feet, knees and face point).
  bool side_descriptor = true;
  /// Every side model person also gives its image mirror (orientation
  /// negated): both sides exactly balanced, twice the rows.
  bool side_mirror = true;
  /// The direction forest's pixels are drawn evenly from the part groups
  /// (torso quadrants, head, arms, legs): what points forward (feet, knees,
  /// face) is a small share of a person's pixels.
  bool direction_balanced_groups = true;
  /// The same for the orientation forest's pixels (off: uniform over the person;
  /// on measured better in eval-orientation: 16.6 -> 13.4 degrees, seed rule).
  bool orientation_balanced_groups = true;
  /// Direction features: shorter offsets (a foot is 0.25 m long).
  DepthFeature::Options direction_feature{};
  DepthFeature::Options feature{};  ///< part forest features
  /// Orientation forest features: longer offsets (300 pixel·metres, about 1 m
  /// at QVGA) let torso pixels see the legs and feet, which tell a profile
  /// facing left from one facing right.
  DepthFeature::Options orientation_feature = [] {
    DepthFeature::Options o;
    o.max_offset_pxm = 300.f;
    return o;
  }();
  TrainOptions parts = [] {
    TrainOptions o;
    o.num_trees = 3;
    o.max_depth = 20;
    o.min_samples_split = 20;
    o.min_samples_leaf = 8;
    o.num_features = 100;
    o.num_thresholds = 16;
    return o;
  }();
  TrainOptions orientation = [] {
    TrainOptions o;
    o.num_trees = 3;
    o.max_depth = 20;
    o.min_samples_split = 40;
    o.min_samples_leaf = 10;
    o.num_features = 100;
    o.num_thresholds = 12;
    o.sample_fraction = 0.8;
    return o;
  }();
  /// The orientation forest's settings with 16 thresholds (two classes make
  /// every candidate cheap to score).
  TrainOptions direction = [](TrainOptions o) {
    o.num_thresholds = 16;
    return o;
  }(orientation);
  double class_weight_power = 0.5;  ///< part weights = (inverse frequency)^power (0: none, 1: balanced)
  int threads = 0;                  ///< rendering and training threads (0 = all)
  std::uint64_t seed = 1;           ///< pixel sampling and forest seeds
  void validate() const {
    if (frames < 1) throw ConfigError("BodyPartTrainOptions::frames", ">= 1");
    if (calibration_frames < 0) throw ConfigError("BodyPartTrainOptions::calibration_frames", ">= 0");
    if (pixels_per_frame < 1) throw ConfigError("BodyPartTrainOptions::pixels_per_frame", ">= 1");
    if (!(class_weight_power >= 0 && class_weight_power <= 1)) throw ConfigError("BodyPartTrainOptions::class_weight_power", "in [0, 1]");
    if (threads < 0) throw ConfigError("BodyPartTrainOptions::threads", ">= 0");
    if (orientation_frames < 1) throw ConfigError("BodyPartTrainOptions::orientation_frames", ">= 1");
    if (train_direction && direction_frames < 1) throw ConfigError("BodyPartTrainOptions::direction_frames", ">= 1");
    if (train_side && side_frames < 2) throw ConfigError("BodyPartTrainOptions::side_frames", ">= 2 people");
    if (!(side_l2 >= 0)) throw ConfigError("BodyPartTrainOptions::side_l2", ">= 0");
    if (orientation_pixels_per_frame < 1) throw ConfigError("BodyPartTrainOptions::orientation_pixels_per_frame", ">= 1");
    if (!(direction_min_deg >= 0 && direction_min_deg < OrientationBins::kMaxDeg))
      throw ConfigError("BodyPartTrainOptions::direction_min_deg", "degrees in [0, 120), the orientation range");
    parts.validate();
    orientation.validate();
    direction.validate();
    (void)DepthFeature(feature);
    (void)DepthFeature(orientation_feature);
    (void)DepthFeature(direction_feature);
    if (direction_feature.background_mm != feature.background_mm)
      throw ConfigError("BodyPartTrainOptions::direction_feature.background_mm", "the part forest's background_mm (all read the same prepared images)");
    if (orientation_feature.background_mm != feature.background_mm)
      throw ConfigError("BodyPartTrainOptions::orientation_feature.background_mm", "the part forest's background_mm (both read the same prepared images)");
  }
};

/// Fits the joint calibration (see the file comment) of `model` on the
/// generator's people first .. first + count - 1 (held apart from the
/// training people), through the model's own part probabilities so that the
/// weights absorb the classifier's biases: least squares of
/// |J - m_C - w_a (m_A - m_C) - w_b (m_B - m_C)|^2 (and of the two-mode form),
/// then zeta = the mean offset along the viewing ray.
/// `opt` are the inference options the calibration is for (mean shift).
inline void calibrate_joints(BodyPartModel& model, const BodyPartDataGenerator& gen, std::size_t first, std::size_t count, int threads,
                             const Progress& progress = {}, const BodyPartOptions& opt = {}) {
  if (count == 0) throw ConfigError("calibrate_joints count", ">= 1 people");
  if (threads < 1) threads = int(std::max(1u, std::thread::hardware_concurrency()));
  const BodyPartClassifier clf(model, opt);
  struct Obs {
    std::optional<Mode> a, b, c;
    Eigen::Vector3f j = Eigen::Vector3f::Zero();
  };
  std::vector<std::array<Obs, kJointCount>> obs(count);
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  detail::parallel_for(count, threads, [&](std::size_t i, int) {
    const auto s = gen.sample(first + i);
    const auto prepared = clf.prepare(s.frame.depth_mm.view(), s.frame.mask.view());
    const auto pp = clf.probabilities(prepared.view());
    if (pp.pixels.size() >= std::size_t(clf.options().min_pixels)) {
      const auto modes = clf.joint_modes(pp, prepared.view(), s.frame.intrinsics);
      for (std::size_t j = 0; j < kJointCount; ++j) obs[i][j] = {modes[3 * j], modes[3 * j + 1], modes[3 * j + 2], s.frame.joints_cam.positions[j]};
    }
    const std::size_t d = ++done;
    std::lock_guard lock(progress_mutex);
    report(progress, d, count, "joint calibration");
  });
  JointCalibration cal;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const bool single = kJointSources[j].a == kJointSources[j].b;
    if (single) continue;  // w = 1: the set's own mode
    double num = 0, den = 0;
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
    int n3 = 0;
    for (const auto& o : obs) {
      const auto& x = o[j];
      if (!x.a || !x.b) continue;
      const Eigen::Vector3d d = (x.a->position - x.b->position).cast<double>();
      num += (x.j - x.b->position).cast<double>().dot(d);
      den += d.squaredNorm();
      if (!x.c) continue;
      Eigen::Matrix<double, 3, 2> M;
      M.col(0) = (x.a->position - x.c->position).cast<double>();
      M.col(1) = (x.b->position - x.c->position).cast<double>();
      A += M.transpose() * M;
      rhs += M.transpose() * (x.j - x.c->position).cast<double>();
      ++n3;
    }
    if (den > 1e-9) cal.w2[j] = float(std::clamp(num / den, -3.0, 4.0));
    if (kJointSources[j].c != 0 && n3 >= 3 && std::abs(A.determinant()) > 1e-12) {
      const Eigen::Vector2d w = A.ldlt().solve(rhs);
      cal.wa[j] = float(std::clamp(w.x(), -5.0, 5.0));
      cal.wb[j] = float(std::clamp(w.y(), -5.0, 5.0));
    } else {  // no three-mode data: the two-mode fit
      cal.wa[j] = cal.w2[j];
      cal.wb[j] = 1 - cal.w2[j];
    }
  }
  cal.zeta_m.fill(0.f);
  model.joints = cal;
  const BodyPartClassifier fitted(model, opt);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    double zs = 0;
    int n = 0;
    for (const auto& o : obs) {
      const auto& x = o[j];
      const auto c = fitted.combine(j, x.a, x.b, x.c);
      if (!c || !(c->z() > 0.05f)) continue;
      zs += double((x.j - *c).dot(c->normalized()));
      ++n;
    }
    cal.zeta_m[j] = n > 0 ? float(std::clamp(zs / n, -0.2, 0.3)) : 0.04f;
  }
  model.joints = cal;
}

namespace detail {
/// The person's part of a prepared image: the bounding box of its foreground
/// (the depth feature reads everything outside the image as background, so
/// the crop changes no feature response and keeps thousands of training
/// people in memory).
struct CroppedPerson {
  DepthImageMm depth;
  int u0 = 0, v0 = 0;
};
inline CroppedPerson crop_person(const DepthFeature& f, const DepthImageMm& prepared) {
  int u0 = prepared.width(), v0 = prepared.height(), u1 = -1, v1 = -1;
  for (int v = 0; v < prepared.height(); ++v)
    for (int u = 0; u < prepared.width(); ++u)
      if (f.is_foreground(prepared(u, v))) u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  CroppedPerson c;
  if (u1 < 0) return c;
  c.u0 = u0, c.v0 = v0;
  c.depth = DepthImageMm(u1 - u0 + 1, v1 - v0 + 1);
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) c.depth(u - u0, v - v0) = prepared(u, v);
  return c;
}
/// Keeps `k` of the pixel offsets in `cand`, drawn without replacement, in
/// ascending order (training pixels of one person).
inline void keep_random_subset(std::vector<std::uint32_t>& cand, std::size_t k, Rng& rng) {
  k = std::min(k, cand.size());
  for (std::size_t a = 0; a < k; ++a) std::swap(cand[a], cand[std::size_t(rng.uniform_int(std::int64_t(a), std::int64_t(cand.size()) - 1))]);
  cand.resize(k);
  std::sort(cand.begin(), cand.end());
}
/// Flips an image about its vertical centre line, in place.
template <class T>
void mirror_in_place(Image<T>& img) {
  const int w = img.width();
  for (int v = 0; v < img.height(); ++v)
    for (int u = 0; u < w / 2; ++u) std::swap(img(u, v), img(w - 1 - u, v));
}
/// The image flipped about its vertical centre line (a person at the
/// opposite orientation, left and right swapped).
template <class T>
Image<T> mirrored(const Image<T>& img) {
  Image<T> m = img;
  mirror_in_place(m);
  return m;
}
/// Orientation group of a fine part in the mirrored image (left and right
/// torso quadrants swap; head, arms and legs are groups of both sides).
inline int mirrored_group(int g) { return g <= 3 ? (g ^ 1) : g; }

/// The orientation and direction forests' training pixels: people
/// 0..people-1 of the generator whose orientation passes `keep`,
/// `orientation_pixels_per_frame` pixels each, and their mirror images.
struct OrientationPeople {
  DepthPixelSamples samples;
  std::vector<std::uint16_t> group, bin, turned_left;  ///< per pixel: part group, orientation bin, orientation > 0
};
template <class Keep>
OrientationPeople render_orientation_people(const BodyPartDataGenerator& gen, const BodyPartTrainOptions& opt, std::size_t people, int threads,
                                            Keep&& keep, const DepthFeature& feature, bool balanced_groups, const Progress& progress) {
  const std::size_t copies = opt.orientation_mirror ? 2 : 1;
  struct Person {
    std::vector<DepthImageMm> images;  // the crop, and its mirror
    std::vector<std::uint16_t> u, v, group;
    std::uint16_t bin = 0, mirrored_bin = 0, left = 0;
  };
  std::vector<Person> per(people);
  std::atomic<std::size_t> rendered{0};
  std::mutex progress_mutex;
  parallel_for(people, threads, [&](std::size_t i, int) {
    const auto s = gen.sample(i);
    auto& out = per[i];
    if (keep(s.orientation_deg)) {
      auto crop = crop_person(feature, feature.prepare_depth(s.frame.depth_mm.view(), s.frame.mask.view()));
      const auto& img = crop.depth;
      std::vector<std::uint32_t> cand;
      for (int v = 0; v < img.height(); ++v)
        for (int u = 0; u < img.width(); ++u)
          if (feature.is_foreground(img(u, v)) && s.parts(u + crop.u0, v + crop.v0) != kNotPerson) cand.push_back(std::uint32_t(v * img.width() + u));
      Rng rng(mix_seed(mix_seed(opt.seed, 0x0E), i));
      if (balanced_groups) {
        std::array<std::vector<std::uint32_t>, kNumOrientationGroups> by_group;
        for (auto x : cand) by_group[std::size_t(kOrientationGroupOf[s.parts(int(x % std::uint32_t(img.width())) + crop.u0, int(x / std::uint32_t(img.width())) + crop.v0)])].push_back(x);
        const auto present = std::size_t(std::count_if(by_group.begin(), by_group.end(), [](const auto& g) { return !g.empty(); }));
        cand.clear();
        for (auto& g : by_group) {
          keep_random_subset(g, (std::size_t(opt.orientation_pixels_per_frame) + present - 1) / std::max<std::size_t>(present, 1), rng);
          cand.insert(cand.end(), g.begin(), g.end());
        }
        std::sort(cand.begin(), cand.end());
      } else {
        keep_random_subset(cand, std::size_t(opt.orientation_pixels_per_frame), rng);
      }
      for (auto x : cand) {
        const int u = int(x % std::uint32_t(img.width())), v = int(x / std::uint32_t(img.width()));
        out.u.push_back(std::uint16_t(u));
        out.v.push_back(std::uint16_t(v));
        out.group.push_back(std::uint16_t(kOrientationGroupOf[s.parts(u + crop.u0, v + crop.v0)]));
      }
      out.bin = std::uint16_t(OrientationBins::bin(float(s.orientation_deg)));
      out.mirrored_bin = std::uint16_t(OrientationBins::bin(float(-s.orientation_deg)));
      out.left = s.orientation_deg > 0;
      if (copies == 2) {
        auto m = mirrored(img);
        out.images.push_back(std::move(crop.depth));
        out.images.push_back(std::move(m));
      } else {
        out.images.push_back(std::move(crop.depth));
      }
    }
    const std::size_t done = ++rendered;
    std::lock_guard lock(progress_mutex);
    report(progress, done, people, "rendering orientation people");
  });
  OrientationPeople set{DepthPixelSamples{feature, {}, {}}, {}, {}, {}};
  for (auto& p : per) {
    if (p.u.empty()) continue;
    for (std::size_t c = 0; c < p.images.size(); ++c) {
      const auto image = std::uint32_t(set.samples.images.size());
      const int w = p.images[c].width();
      for (std::size_t k = 0; k < p.u.size(); ++k) {
        set.samples.pixels.push_back({image, std::uint16_t(c == 0 ? p.u[k] : w - 1 - p.u[k]), p.v[k]});
        set.group.push_back(std::uint16_t(c == 0 ? p.group[k] : mirrored_group(p.group[k])));
        set.bin.push_back(c == 0 ? p.bin : p.mirrored_bin);
        set.turned_left.push_back(std::uint16_t(c == 0 ? p.left : !p.left));
      }
      set.samples.images.push_back(std::move(p.images[c]));
    }
    p = Person{};
  }
  if (set.samples.pixels.empty()) throw InputError("train_orientation_forest: the rendered people have no visible pixels");
  return set;
}
}  // namespace detail

/// Trains the orientation forest of seed 3.5 (joint part-group x
/// orientation-bin leaves, see orientation.hpp) on `opt.orientation_frames`
/// rendered people, `opt.orientation_pixels_per_frame` person pixels each,
/// and their mirror images when `opt.orientation_mirror`. Deterministic for
/// the generator's and the options' seeds whatever the thread count.
inline Forest<DepthFeature> train_orientation_forest(const BodyPartDataGenerator& gen, const BodyPartTrainOptions& opt, const Progress& progress = {}) {
  opt.validate();
  const int threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  const auto set = detail::render_orientation_people(gen, opt, std::size_t(opt.orientation_frames), threads, [](double) { return true; },
                                                     DepthFeature(opt.orientation_feature),
                                                     opt.orientation_balanced_groups, progress);
  TrainOptions to = opt.orientation;
  to.threads = threads;
  to.seed = detail::mix_seed(opt.seed, 0xB2);
  return train_forest(set.samples.feature, set.samples, JointHistogramObjective(set.group, kNumOrientationGroups, set.bin, OrientationBins::kCount), to,
                      [&](std::size_t d, std::size_t t, std::string_view st) { report(progress, d, t, std::string("orientation ") + std::string(st)); });
}

/// Trains the direction forest (orientation.hpp): per pixel p(turned right,
/// turned left) of people 0..`opt.direction_frames`-1 turned at least
/// `opt.direction_min_deg` from the camera, with their mirror images (so the
/// two classes are exactly balanced). A profile turned left and one turned
/// right differ only in what points forward (feet, face, knees, arms); a
/// forest that learns nothing but this one question resolves the front / back
/// mirror of the orientation forest's histogram.
inline Forest<DepthFeature> train_direction_forest(const BodyPartDataGenerator& gen, const BodyPartTrainOptions& opt, const Progress& progress = {}) {
  opt.validate();
  const int threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  const double min_deg = opt.direction_min_deg;
  const auto set = detail::render_orientation_people(gen, opt, std::size_t(opt.direction_frames), threads,
                                                     [min_deg](double deg) { return std::abs(deg) >= min_deg; },
                                                     DepthFeature(opt.direction_feature), opt.direction_balanced_groups, progress);
  TrainOptions to = opt.direction;
  to.threads = threads;
  to.seed = detail::mix_seed(opt.seed, 0xC3);
  return train_forest(set.samples.feature, set.samples, ClassHistogramObjective(set.turned_left, 2), to,
                      [&](std::size_t d, std::size_t t, std::string_view st) { report(progress, d, t, std::string("direction ") + std::string(st)); });
}

/// The first generator index after every forest's and the calibration's
/// people: where the side model's people start.
inline std::size_t side_people_first(const BodyPartTrainOptions& opt) {
  return std::size_t(std::max({opt.frames + opt.calibration_frames, opt.orientation_frames, opt.direction_frames}));
}

/// The image mirror (about the vertical centre line) of a depth image and
/// its mask: a person at orientation o becomes one at -o.
inline void mirror_frame(DepthImageMm& depth, Mask& mask) {
  if (mask.width() != depth.width() || mask.height() != depth.height()) throw InputError("mirror_frame: depth and mask sizes differ");
  detail::mirror_in_place(depth);
  detail::mirror_in_place(mask);
}

/// Fits the model's side decision (orientation.hpp's SideModel) on people
/// `first`..`first + count - 1` of `gen`: every person turned at least
/// `opt.orientation.direction_min_deg` whose estimate asks the side question
/// (through `model`'s forests; the features do not depend on its own side
/// model) gives one row of side features and the truth; with `mirror` its
/// image mirror gives a second row (turned the other way), and with
/// `descriptor` the rows end with the person's side_descriptor. InputError
/// when too few people qualify.
inline SideModel train_side_model(const BodyPartModel& model, const BodyPartDataGenerator& gen, std::size_t first, std::size_t count, int threads,
                                  double l2 = 1e-2, const Progress& progress = {}, const BodyPartOptions& opt = {}, bool descriptor = true,
                                  bool mirror = true) {
  if (count == 0) throw ConfigError("train_side_model count", ">= 1 people");
  if (model.orientation.num_trees() == 0) throw InputError("train_side_model: the model has no orientation forest");
  if (threads < 1) threads = int(std::max(1u, std::thread::hardware_concurrency()));
  const BodyPartClassifier clf(model, opt);
  const std::size_t per = mirror ? 2 : 1;
  const auto G = 2 * std::size_t(kNumOrientationGroups);
  std::vector<std::vector<float>> rows(count * per);
  std::vector<int> left(count * per, -1);  // -1: the row does not count
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  detail::parallel_for(count, threads, [&](std::size_t i, int) {
    auto s = gen.sample(first + i);
    if (std::abs(s.orientation_deg) >= double(opt.orientation.direction_min_deg))
      for (std::size_t k = 0; k < per; ++k) {
        if (k == 1) mirror_frame(s.frame.depth_mm, s.frame.mask);
        const auto prepared = clf.prepare(s.frame.depth_mm.view(), s.frame.mask.view());
        auto e = clf.estimate_orientation_prepared(prepared.view());
        // the first 2 x groups features do not depend on the model's own side
        // model; the descriptor after them is the estimate's when its side
        // model reads one, else it is computed here
        if (e.valid && e.direction_used && e.side_features.size() >= G) {
          const bool has_descriptor = e.side_features.size() == G + std::size_t(SideDescriptor::kSize);
          if (!descriptor || !has_descriptor) e.side_features.resize(G);
          if (descriptor && !has_descriptor) {
            const auto d = side_descriptor(prepared.view(), model.parts.feature());
            e.side_features.insert(e.side_features.end(), d.begin(), d.end());
          }
          rows[i * per + k] = std::move(e.side_features);
          left[i * per + k] = (s.orientation_deg > 0) != (k == 1);
        }
      }
    const std::size_t d = ++done;
    std::lock_guard lock(progress_mutex);
    report(progress, d, count, "side model people");
  });
  std::vector<std::vector<float>> x;
  std::vector<int> y;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (left[i] >= 0) x.push_back(std::move(rows[i])), y.push_back(left[i]);
  if (x.size() < 2) throw InputError("train_side_model: " + std::to_string(x.size()) + " of " + std::to_string(count) + " people are profiles the estimate asked about");
  return fit_side_model(x, y, l2, 50, descriptor ? std::uint32_t(SideDescriptor::kSize) : 0u);
}

/// Renders the training people, trains the part and orientation forests and
/// calibrates the joints on held-apart people. Deterministic for the
/// generator's and the options' seeds whatever the thread count.
inline BodyPartModel train_body_part_model(const BodyPartDataGenerator& gen, const BodyPartTrainOptions& opt, const Progress& progress = {}) {
  opt.validate();
  const int threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  const DepthFeature feature(opt.feature);
  DepthPixelSamples samples{feature, {}, {}};
  samples.images.resize(std::size_t(opt.frames));
  std::vector<std::vector<DepthPixelSamples::Pixel>> px(std::size_t(opt.frames));
  std::vector<std::vector<std::uint16_t>> part_of(std::size_t(opt.frames));
  std::atomic<std::size_t> rendered{0};
  std::mutex progress_mutex;
  detail::parallel_for(std::size_t(opt.frames), threads, [&](std::size_t i, int) {
    const auto s = gen.sample(i);
    samples.images[i] = feature.prepare_depth(s.frame.depth_mm.view(), s.frame.mask.view());
    std::vector<std::uint32_t> cand;
    const auto& img = samples.images[i];
    for (int v = 0; v < img.height(); ++v)
      for (int u = 0; u < img.width(); ++u)
        if (feature.is_foreground(img(u, v)) && s.parts(u, v) != kNotPerson) cand.push_back(std::uint32_t(v * img.width() + u));
    Rng rng(detail::mix_seed(opt.seed, i));
    detail::keep_random_subset(cand, std::size_t(opt.pixels_per_frame), rng);
    for (auto c : cand) {
      const int u = int(c % std::uint32_t(img.width())), v = int(c / std::uint32_t(img.width()));
      px[i].push_back({std::uint32_t(i), std::uint16_t(u), std::uint16_t(v)});
      part_of[i].push_back(s.parts(u, v));
    }
    const std::size_t done = ++rendered;
    std::lock_guard lock(progress_mutex);
    report(progress, done, std::size_t(opt.frames), "rendering training people");
  });
  std::vector<std::uint16_t> labels;
  for (std::size_t i = 0; i < px.size(); ++i) {
    samples.pixels.insert(samples.pixels.end(), px[i].begin(), px[i].end());
    labels.insert(labels.end(), part_of[i].begin(), part_of[i].end());
  }
  if (samples.pixels.empty()) throw InputError("train_body_part_model: the rendered people have no visible pixels");
  auto w = ClassHistogramObjective::balanced_weights(labels, kNumBodyParts);
  for (auto& x : w) x = std::pow(x, opt.class_weight_power);
  BodyPartModel model;
  {
    TrainOptions to = opt.parts;
    to.threads = threads;
    to.seed = detail::mix_seed(opt.seed, 0xA1);
    model.parts = train_forest(feature, samples, ClassHistogramObjective(labels, kNumBodyParts, w), to,
                               [&](std::size_t d, std::size_t t, std::string_view st) { report(progress, d, t, std::string("part ") + std::string(st)); });
  }
  samples.images.clear();
  samples.images.shrink_to_fit();
  if (opt.train_orientation) model.orientation = train_orientation_forest(gen, opt, progress);
  if (opt.train_orientation && opt.train_direction) model.direction = train_direction_forest(gen, opt, progress);

  if (opt.calibration_frames > 0) calibrate_joints(model, gen, std::size_t(opt.frames), std::size_t(opt.calibration_frames), threads, progress);
  if (opt.train_orientation && opt.train_side)
    model.side = train_side_model(model, gen, side_people_first(opt), std::size_t(opt.side_frames), threads, opt.side_l2, progress, {},
                                  opt.side_descriptor, opt.side_mirror);
  report(progress, 1, 1, "body-part model trained");
  return model;
}

}  // namespace hamon::forest
