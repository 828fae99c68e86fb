#pragma once
/// \file
/// `SyntheticSequence`: a deterministic generator of RGB-D frames with full
/// ground truth (depth as the sensor reports it and ideal, part labels,
/// person index, subject mask, colour, 15 joints in the camera frame, camera
/// pose, floor plane) from a motion (any callable `double t -> PosedBody`),
/// a camera placement, a scene (static and moving objects, occluders) and
/// optionally a second person. Used by tests, benchmarks, forest training
/// (seed 5.2) and tracker evaluation (seed 5.3) in place of the NiTE/Kinect
/// recordings the seed used.
///
/// Determinism: frame i depends only on the options and i (time
/// t_i = start_time_s + i / fps, sensor seed mixed from `seed` and i), so
/// `frame(i)` equals the i-th `next()` and frames can be made in any order
/// or in parallel, provided the motions are pure functions of t.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hamon/core/assert.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/frame.hpp"
#include "hamon/render/appearance.hpp"
#include "hamon/render/camera_placement.hpp"
#include "hamon/render/renderer.hpp"
#include "hamon/render/scene.hpp"
#include "hamon/render/sensor_model.hpp"
#include "hamon/render/stick_figure.hpp"

namespace hamon::render {

/// A body motion: the posed body at time t (seconds).
using Motion = std::function<PosedBody(double t)>;
/// Scene objects at time t (moving objects, occluders), added to the static scene.
using SceneMotion = std::function<Scene(double t)>;
/// A moving camera: world_T_camera at time t.
using CameraMotion = std::function<Transformd(double t)>;

/// One person of a sequence: motion and clothing.
struct PersonSpec {
  Motion motion;
  std::optional<Outfit> outfit;  ///< empty: Outfit::random from the sequence seed
  /// Clothing role per body part; the default is the 10-part order of the
  /// seed (torso, head, l/r upper arm and forearm, l/r thigh and shin), as
  /// StickFigure::roles(). A body with another part order must set it.
  std::vector<ClothingRole> part_roles = StickFigure::roles();
};

/// Options of a synthetic sequence.
struct SequenceOptions {
  RenderOptions render;          ///< intrinsics (default Kinect QVGA), lighting, clipping
  SensorOptions sensor;          ///< the Kinect/Xtion model
  bool sensor_noise = true;      ///< false: depth_mm is the ideal depth
  CameraPlacement camera;        ///< a fixed camera (robot head, 1.3 m, tilted down)
  CameraMotion camera_motion;    ///< when set, overrides `camera`
  double fps = 30.0;
  int frames = 90;
  double start_time_s = 0.0;     ///< time of frame 0, seconds
  std::uint64_t seed = 1;        ///< sensor noise and default outfits
  Scene scene = make_living_room();  ///< static objects (world frame)
  SceneMotion moving_objects;    ///< optional moving objects / occluders
  std::optional<PersonSpec> second_person;  ///< optional other person (labels as parts, person index 2)
  /// Optional lighting change over time: the lighting gain at t (replaces
  /// render.lighting.gain; must stay positive), e.g. lights dimmed in the evening.
  std::function<double(double t)> lighting_gain_at;

  void validate() const {
    render.validate();
    sensor.validate();
    camera.validate();
    if (!(fps > 0) || !std::isfinite(fps)) throw ConfigError("SequenceOptions::fps", "a positive frame rate");
    if (frames < 0) throw ConfigError("SequenceOptions::frames", "a count >= 0");
    if (!std::isfinite(start_time_s)) throw ConfigError("SequenceOptions::start_time_s", "finite seconds");
    for (const auto& o : scene.objects) o.validate();
    if (second_person && !second_person->motion) throw ConfigError("SequenceOptions::second_person.motion", "a callable");
  }
};

/// One generated frame with its ground truth.
struct SyntheticFrame {
  std::int64_t index = 0;
  double timestamp_s = 0;
  Intrinsics intrinsics;
  DepthImageMm depth_mm;        ///< what the sensor reports (ideal depth when sensor_noise is off)
  DepthImageMm depth_clean_mm;  ///< ideal rendered depth
  LabelImage labels;            ///< parts 1..P, scene 128..254, 0 background (labels.hpp)
  Image<std::uint8_t> person;   ///< 0 none, 1 subject, 2 second person
  Mask mask;                    ///< subject silhouette (255)
  ColorImage color;             ///< registered colour, shaded, with sensor colour noise
  Skeleton joints_cam;          ///< subject's 15 joints, camera frame, metres
  std::optional<Skeleton> second_joints_cam;
  Transformd world_T_camera;
  Eigen::Vector4f floor_plane_cam = Eigen::Vector4f::Zero();  ///< (n, d): n . p + d = 0, n up, d = camera height

  /// As a plain RGB-D `Frame` (what a real source gives).
  [[nodiscard]] Frame to_frame() const {
    Frame f;
    f.depth_mm = depth_mm;
    f.color = color;
    f.intrinsics = intrinsics;
    f.timestamp_s = timestamp_s;
    f.index = index;
    f.origin = "synthetic:render";
    return f;
  }
};

class SyntheticSequence {
 public:
  /// The subject with its own outfit and part roles. Throws ConfigError for
  /// bad options or an empty motion.
  SyntheticSequence(PersonSpec subject, SequenceOptions opt)
      : opt_(std::move(opt)), subject_(std::move(subject)), renderer_((opt_.validate(), opt_.render)), sensor_(opt_.sensor) {
    if (!subject_.motion) throw ConfigError("SyntheticSequence motion", "a callable double -> PosedBody");
    subject_palette_ = PartPalette::from_outfit(subject_.part_roles, subject_.outfit.value_or(Outfit::random(mix(opt_.seed, 0x5eed))));
    if (opt_.second_person)
      second_palette_ = PartPalette::from_outfit(opt_.second_person->part_roles,
                                                 opt_.second_person->outfit.value_or(Outfit::random(mix(opt_.seed, 0x5eed2))));
  }
  /// The subject follows `motion`, dressed by the seed, with the default part roles.
  explicit SyntheticSequence(Motion motion, SequenceOptions opt = {}) : SyntheticSequence(spec(std::move(motion)), std::move(opt)) {}

  [[nodiscard]] std::size_t size() const noexcept { return std::size_t(opt_.frames); }
  [[nodiscard]] const SequenceOptions& options() const noexcept { return opt_; }
  [[nodiscard]] double time_of(std::size_t i) const { return opt_.start_time_s + double(i) / opt_.fps; }

  /// Frame `i` (< size()).
  [[nodiscard]] SyntheticFrame frame(std::size_t i) const {
    HAMON_ASSERT(i < size(), "frame " << i << " of a sequence of " << size());
    const double t = time_of(i);
    RenderScene rs;
    rs.persons.push_back({subject_.motion(t), subject_palette_});
    if (opt_.second_person) rs.persons.push_back({opt_.second_person->motion(t), second_palette_});
    rs.scene = opt_.scene;
    if (opt_.moving_objects) rs.scene.add(opt_.moving_objects(t));
    const Transformd T = opt_.camera_motion ? opt_.camera_motion(t) : opt_.camera.world_T_camera();
    RenderResult r;
    if (opt_.lighting_gain_at) {
      RenderOptions ro = opt_.render;
      ro.lighting.gain = float(opt_.lighting_gain_at(t));
      Renderer(ro).render(rs, T, r);  // validates the gain
    } else {
      renderer_.render(rs, T, r);
    }

    SyntheticFrame f;
    f.index = std::int64_t(i);
    f.timestamp_s = t;
    f.intrinsics = r.intrinsics;
    f.depth_clean_mm = r.depth_mm;
    f.depth_mm = opt_.sensor_noise ? sensor_.apply(r.depth_m, r.normals, r.intrinsics, mix(opt_.seed, 2 * i + 1)) : r.depth_mm;
    f.labels = std::move(r.labels);
    f.person = std::move(r.person);
    f.mask = std::move(r.mask);
    f.color = std::move(r.color);
    if (opt_.sensor_noise) sensor_.apply_color(f.color, mix(opt_.seed, 2 * i + 2));
    f.joints_cam = r.joints_cam.at(0);
    if (r.joints_cam.size() > 1) f.second_joints_cam = r.joints_cam[1];
    f.world_T_camera = T;
    f.floor_plane_cam = r.floor_plane_cam;
    return f;
  }

  /// The next frame in order, or nothing after the last.
  [[nodiscard]] std::optional<SyntheticFrame> next() {
    if (next_ >= size()) return std::nullopt;
    return frame(next_++);
  }
  /// Makes next() start again at frame 0.
  void reset() noexcept { next_ = 0; }

 private:
  static PersonSpec spec(Motion m) {
    PersonSpec p;
    p.motion = std::move(m);
    return p;
  }
  // SplitMix64 finaliser: decorrelates per-frame seeds.
  static std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
    std::uint64_t z = a * 0x9E3779B97F4A7C15ull + b + 0x632BE59BD9B4E019ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  SequenceOptions opt_;
  PersonSpec subject_;
  PartPalette subject_palette_, second_palette_;
  Renderer renderer_;
  SensorModel sensor_;
  std::size_t next_ = 0;
};

}  // namespace hamon::render
