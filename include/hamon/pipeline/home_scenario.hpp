#pragma once
/// \file
/// `HomeScenario`: a scripted day-in-the-life scene of the seed's use cases
/// (8.2.3: drinking, pill intake, the cupboard) rendered on the fly with full
/// ground truth, for the demo and the integrated evaluation (seed 3.7, 4.4,
/// 5.4, 6.2.1, 7.2).
///
/// The enrolled user walks into the living room, turns to the robot, sits
/// down on a chair beside a side table, drinks from the cup and takes a pill
/// (in either order), stands up, walks to the cupboard, opens its door and
/// leaves the room with the door left open; then, optionally, a stranger
/// walks in. The
/// furniture the user touches is laid out from the script (the chair under
/// the seated pose, the cupboard's door where the reaching hand ends), so
/// every body shape reaches what it should. Everything is a deterministic
/// function of the options.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "hamon/action/action_stream.hpp"
#include "hamon/action/eigen_joints_classifier.hpp"
#include "hamon/action/joint_sequence.hpp"
#include "hamon/body/body_rig.hpp"
#include "hamon/body/human10.hpp"
#include "hamon/body/motion.hpp"
#include "hamon/body/procedural_motion.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/pose.hpp"
#include "hamon/monitor/semantic_map.hpp"
#include "hamon/monitor/workspace_event.hpp"
#include "hamon/render/camera_placement.hpp"
#include "hamon/render/labels.hpp"
#include "hamon/render/scene.hpp"
#include "hamon/render/seated.hpp"
#include "hamon/render/synthetic_sequence.hpp"

namespace hamon::pipeline {

/// Options of a HomeScenario (metres, seconds, radians).
struct HomeScenarioOptions {
  double fps = 15;                 ///< frame rate of the stream
  std::uint64_t seed = 1;          ///< sensor noise
  bool sensor_noise = true;        ///< the Kinect model on depth and colour
  float user_width = 0.1f;         ///< the user's body width factor s (seed Figure 8)
  double user_scale = 1.0;         ///< the user's size g
  render::Outfit user_outfit = outfit({200, 40, 40}, {40, 40, 120});
  bool stranger = true;            ///< a stranger walks in after the user's script
  float stranger_width = 0.25f;
  double stranger_scale = 1.06;
  render::Outfit stranger_outfit = outfit({40, 160, 60}, {90, 70, 40});
  bool pill_first = false;         ///< take the pill before drinking
  double drink_s = 5.0;            ///< duration of the drinking motion
  double pill_s = 4.0;             ///< duration of the pill intake (hand to mouth after the pill box)
  double camera_yaw_rad = 0.05;    ///< the robot's heading (camera at the world origin, 1.3 m)
  double camera_tilt_rad = 0.15;   ///< pitch down (a standing person 3 m away is in view head to feet)
  double empty_room_s = 2.0;       ///< the room is empty first (motion-based removal learns it)

  void validate() const {
    if (!(fps >= 5 && fps <= 60)) throw ConfigError("HomeScenarioOptions::fps", "frames per second in [5, 60]");
    if (!(user_width > -0.5f && user_width < 1.0f) || !(stranger_width > -0.5f && stranger_width < 1.0f))
      throw ConfigError("HomeScenarioOptions::user_width/stranger_width", "a width factor in (-0.5, 1)");
    if (!(user_scale > 0.7 && user_scale < 1.3) || !(stranger_scale > 0.7 && stranger_scale < 1.3))
      throw ConfigError("HomeScenarioOptions::user_scale/stranger_scale", "a size g in (0.7, 1.3)");
    if (!(drink_s >= 3 && drink_s <= 20) || !(pill_s >= 3 && pill_s <= 20))
      throw ConfigError("HomeScenarioOptions::drink_s/pill_s", "seconds in [3, 20]");
    if (!(std::abs(camera_tilt_rad) < 1.0) || !std::isfinite(camera_yaw_rad))
      throw ConfigError("HomeScenarioOptions::camera_yaw_rad/camera_tilt_rad", "finite radians, |tilt| < 1");
    if (!(empty_room_s >= 0.5 && empty_room_s <= 30)) throw ConfigError("HomeScenarioOptions::empty_room_s", "seconds in [0.5, 30]");
  }

  static render::Outfit outfit(Rgb8 top, Rgb8 bottom) {
    render::Outfit o;
    o.top = o.sleeve = top;
    o.bottom = bottom;
    return o;
  }
};

/// An action of the script with its interval (seconds of the stream). The
/// names are those ActionStream reports: "stand_to_sit", "drink",
/// "take_pill", "sit_to_stand", "open_cupboard".
struct ScriptedAction {
  std::string name;
  double start_s = 0, end_s = 0;
};

/// An object event of the script (what the monitor should report).
struct ScriptedObjectEvent {
  monitor::EventKind kind = monitor::EventKind::picked_up;
  std::string object;  ///< "cup", "pillbox", "cupboard"
  double time_s = 0;
};

/// Ground truth of a scenario.
struct HomeScenarioTruth {
  std::vector<ScriptedAction> actions;
  std::vector<ScriptedObjectEvent> events;
  double user_from_s = 0, user_to_s = 0;  ///< the user is in the scene (and has left after)
  double stranger_from_s = -1;            ///< the stranger walks in (-1: no stranger)
  double duration_s = 0;
};

class HomeScenario {
 public:
  using Rig = body::BodyRig<body::Human10>;

  explicit HomeScenario(HomeScenarioOptions opt = {}) : opt_((opt.validate(), opt)) {
    user_rig_ = std::make_shared<const Rig>(human(), body::RigOptions{opt_.user_width});
    stranger_rig_ = std::make_shared<const Rig>(human(), body::RigOptions{opt_.stranger_width});
    script();
  }

  /// The body template every rig of the scenario uses.
  static const body::Human10& human() {
    static const body::Human10 h;
    return h;
  }
  [[nodiscard]] const HomeScenarioOptions& options() const noexcept { return opt_; }
  [[nodiscard]] const std::shared_ptr<const Rig>& user_rig() const noexcept { return user_rig_; }
  [[nodiscard]] const std::shared_ptr<const Rig>& stranger_rig() const noexcept { return stranger_rig_; }
  [[nodiscard]] const HomeScenarioTruth& truth() const noexcept { return truth_; }
  [[nodiscard]] Transformd world_T_camera() const { return camera().world_T_camera(); }
  [[nodiscard]] std::size_t frames() const { return std::size_t(std::floor(truth_.duration_s * opt_.fps)); }

  /// The side table (with its supporting surface, for the table-top monitor)
  /// and the cupboard (with its hinged door), as the semantic map knows them.
  [[nodiscard]] const monitor::LargeObject& side_table() const noexcept { return table_; }
  [[nodiscard]] const monitor::LargeObject& cupboard() const noexcept { return cupboard_; }

  /// The static room: floor and walls, the side table, the dining table, the
  /// chair and the cupboard's body (its door and the small objects move).
  [[nodiscard]] render::Scene room() const {
    render::Scene s = render::make_room(6.0f, 5.0f, 2.6f, 2.0f, 0.0f);
    s.add(render::make_table(float(kTable.x()), float(kTable.y()), float(kTable.z()))
              .place(float(table_xy_.x()), float(table_xy_.y())));
    s.add(render::make_table(1.2f, 0.8f, 0.75f).place(3.9f, 2.15f));
    s.add(chair_);
    s.add(render::make_cupboard(float(kCupboard.x()), float(kCupboard.y()), float(kCupboard.z()))
              .place(float(cupboard_xy_.x()), float(cupboard_xy_.y()), float(cupboard_yaw_)));
    return s;
  }

  /// The stream: the user (and the stranger), the cup, the pill box and the
  /// cupboard door moving as the script says.
  [[nodiscard]] render::SyntheticSequence sequence() const {
    render::SequenceOptions so;
    so.camera = camera();
    so.fps = opt_.fps;
    so.frames = int(frames());
    so.seed = opt_.seed;
    so.sensor_noise = opt_.sensor_noise;
    so.scene = room();
    const Layout lay = layout();
    so.moving_objects = [lay](double t) { return lay.objects_at(t); };
    if (opt_.stranger) {
      render::PersonSpec other;
      const auto rig = stranger_rig_;
      const auto m = stranger_;
      const double from = truth_.stranger_from_s;
      other.motion = [rig, m, from](double t) { return away_or(*rig, m, t - from, t < from); };
      other.outfit = opt_.stranger_outfit;
      so.second_person = other;
    }
    render::PersonSpec user;
    const auto rig = user_rig_;
    const auto m = user_;
    const double from = truth_.user_from_s, to = truth_.user_to_s;
    user.motion = [rig, m, from, to](double t) { return away_or(*rig, m, t - from, t < from || t > to); };
    user.outfit = opt_.user_outfit;
    return render::SyntheticSequence(user, so);
  }

  /// One frame of the user standing alone in the room (no sensor noise on
  /// the pose): what an enrolment at the door would see.
  [[nodiscard]] render::SyntheticFrame enrolment_frame() const {
    render::SequenceOptions eo;
    eo.camera = camera();
    eo.frames = 1;
    eo.seed = opt_.seed ^ 0xe1u;
    eo.scene = room();
    const auto mb = body::MotionBody::of(*user_rig_, opt_.user_scale);
    const body::Motion pose = body::placed(body::motions::stand(mb, 1), 2.6, 0.2, std::numbers::pi / 2 + 0.3);
    render::PersonSpec p;
    const auto rig = user_rig_;
    p.motion = [rig, pose](double t) { return body::pose_body(*rig, pose(t)); };
    p.outfit = opt_.user_outfit;
    return render::SyntheticSequence(p, eo).frame(0);
  }

 private:
  static constexpr double kPi = std::numbers::pi;
  inline static const Eigen::Vector3d kTable{0.5, 0.5, 0.6};       // side table: size x, y, height
  inline static const Eigen::Vector3d kCupboard{0.5, 1.0, 1.9};    // depth (its x), width, height
  static constexpr double kDoorThickness = 0.02, kDoorWidth = 0.5, kDoorHeight = 1.75, kDoorBottom = 0.08;

  // What the moving objects need, copied into the sequence's callable.
  struct Layout {
    body::MotionBody mb;
    body::Motion user;
    double user_from = 0;
    Eigen::Vector2d table_xy = Eigen::Vector2d::Zero();
    double cup_from = 0, cup_to = 0, pill_from = 0, pill_to = 0;
    Eigen::Vector2d hinge_xy = Eigen::Vector2d::Zero();
    double cupboard_yaw = 0, door_from = 0, door_to = 0;

    render::Scene objects_at(double t) const {
      render::Scene s;
      const float h = float(kTable.z());
      auto in_hand = [&](render::SceneObject o, float dz) {
        const auto j = mb.joints(user(t - user_from));
        const Eigen::Vector3d p = j[index(Joint::right_hand)];
        return o.place(float(p.x()), float(p.y()), 0.0f, float(p.z()) - dz);
      };
      // a pill organiser: wider and lower than the cup
      const auto pills = render::make_cylinder(0.05f, 0.06f, {220, 60, 50}, render::label_of(render::SceneClass::pillbox), 16);
      const bool cup_held = t >= cup_from && t < cup_to, pills_held = t >= pill_from && t < pill_to;
      s.add(cup_held ? in_hand(render::make_cup(), 0.05f)
                     : render::make_cup().place(float(table_xy.x()) + 0.05f, float(table_xy.y()) - 0.16f, 0.0f, h));
      s.add(pills_held ? in_hand(pills, 0.03f)
                       : pills.place(float(table_xy.x()) - 0.14f, float(table_xy.y()) + 0.14f, 0.0f, h));
      // the door: a slab hinged on the cupboard's front, swinging towards the user
      const double a = std::clamp((t - door_from) / std::max(1e-6, door_to - door_from), 0.0, 1.0);
      const double open = 0.5 * kPi * (a * a * (3 - 2 * a));
      auto door = render::make_box({float(kDoorThickness), float(kDoorWidth), float(kDoorHeight)}, {170, 150, 120},
                                   render::label_of(render::SceneClass::cupboard));
      door.mesh.vertices.row(0).array() += float(kDoorThickness / 2);  // the hinge edge at the local origin
      door.mesh.vertices.row(1).array() += float(kDoorWidth / 2);
      s.add(door.place(float(hinge_xy.x()), float(hinge_xy.y()), float(cupboard_yaw + open), float(kDoorBottom)));
      return s;
    }
  };

  [[nodiscard]] render::CameraPlacement camera() const {
    render::CameraPlacement c;
    c.yaw_rad = opt_.camera_yaw_rad;
    c.tilt_rad = opt_.camera_tilt_rad;
    return c;
  }

  [[nodiscard]] Layout layout() const {
    Layout l;
    l.mb = body::MotionBody::of(*user_rig_, opt_.user_scale);
    l.user = user_;
    l.user_from = truth_.user_from_s;
    l.table_xy = table_xy_;
    l.cup_from = cup_from_, l.cup_to = cup_to_, l.pill_from = pill_from_, l.pill_to = pill_to_;
    l.hinge_xy = hinge_xy_;
    l.cupboard_yaw = cupboard_yaw_;
    l.door_from = door_from_, l.door_to = door_to_;
    return l;
  }

  // Before its entry (or after leaving) a person stands far outside the room.
  static PosedBody away_or(const Rig& rig, const body::Motion& m, double t, bool away) {
    if (away) return body::pose_body(rig, m(0), Transformd(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-20, 0, 0)));
    return body::pose_body(rig, m(t));
  }

  void script() {
    namespace mo = body::motions;
    const auto mb = body::MotionBody::of(*user_rig_, opt_.user_scale);
    const double t0 = opt_.empty_room_s;
    body::MotionSequence q;
    double t = 0;
    auto add = [&](const body::Motion& m, double blend = 0.3) {
      q.then(m, blend);
      const double start = t;
      t += m.duration;
      return start;
    };
    add(mo::walk(mb, 2.6, 0.7), 0);          // in from the right, to the chair
    add(mo::turn_around(mb, 1.2, kPi / 2));  // face the robot
    const double sit_from = add(mo::sit_down(mb, 2.5));
    const double sit_to = t;
    add(mo::sit_idle(mb, 1.5));
    double drink_from = 0, pill_from = 0;
    if (opt_.pill_first) {
      pill_from = add(mo::drink(mb, opt_.pill_s, true));  // the pill: hand to mouth after the pill box
      add(mo::sit_idle(mb, 1.0));
      drink_from = add(mo::drink(mb, opt_.drink_s, true));
      add(mo::sit_idle(mb, 1.0));
    } else {
      drink_from = add(mo::drink(mb, opt_.drink_s, true));
      add(mo::sit_idle(mb, 1.0));
      pill_from = add(mo::drink(mb, opt_.pill_s, true));
      add(mo::sit_idle(mb, 0.5));
    }
    const double seated_at = sit_to + 0.5;
    const double up_from = add(mo::stand_up(mb, 2.5));
    const double up_to = t;
    // towards the cupboard, whose front the camera sees obliquely: both the
    // closed door and the open one show their faces to it
    add(mo::turn_around(mb, 1.5, 0.6 * kPi));
    add(mo::walk(mb, 1.3, 0.65));
    const double reach_from = add(mo::reach_forward(mb, 4.0, 1.2));  // opens the cupboard
    add(mo::stand(mb, 1.0));
    add(mo::turn_around(mb, 1.2, -kPi / 2));  // and leaves the room, the door left open
    add(mo::walk(mb, 3.5, 0.9));
    const body::Motion whole = body::placed(q.motion(), 2.9, -1.2, 0.0);
    user_ = whole;

    // the chair under the seated pose, the side table beside it
    chair_ = render::chair_under(mb, whole(seated_at));
    table_xy_ = {2.9, 1.3};
    // the cupboard's door where the reaching hand ends (the hand's peak)
    {
      const double peak = reach_from + 2.0;
      const auto p = whole(peak);
      const double h = body::heading(p);
      const Eigen::Vector2d fwd(-std::sin(h), std::cos(h)), left(-fwd.y(), fwd.x());
      const Eigen::Vector2d hand = mb.joints(p)[index(Joint::right_hand)].head<2>();
      // the front face 3 cm beyond the hand, the door's free edge at the hand
      const Eigen::Vector2d front = hand + 0.03 * fwd;
      cupboard_yaw_ = std::atan2(fwd.y(), fwd.x());  // the cupboard's x axis points away from the user
      const Eigen::Vector2d centre = front + 0.5 * kCupboard.x() * fwd + (kDoorWidth - 0.06) * left - 0.5 * kCupboard.y() * left;
      cupboard_xy_ = centre;
      // the hinge: outside the front face, at the door's far edge (to the user's right)
      hinge_xy_ = centre - (0.5 * kCupboard.x() + kDoorThickness) * fwd - 0.5 * kCupboard.y() * left;
      door_from_ = t0 + reach_from + 1.2;
      door_to_ = t0 + reach_from + 2.6;
    }
    cup_from_ = t0 + drink_from + 0.6, cup_to_ = t0 + drink_from + opt_.drink_s - 0.6;
    pill_from_ = t0 + pill_from + 0.5, pill_to_ = t0 + pill_from + 1.6;

    // the semantic map's view of the furniture
    table_ = monitor::LargeObject{"side_table", "side table", "living", Eigen::Isometry3d::Identity(), kTable, {}, {}};
    table_.world_T_object.translation() << table_xy_.x() - 0.5 * kTable.x(), table_xy_.y() - 0.5 * kTable.y(), 0;
    table_.surface = monitor::SupportingSurface{{0.5 * kTable.x(), 0.5 * kTable.y(), kTable.z()}, {kTable.x(), kTable.y()}};
    cupboard_ = monitor::LargeObject{"cupboard", "cupboard", "living", Eigen::Isometry3d::Identity(), kCupboard, {}, {}};
    {
      // body frame: origin at the box corner (front, right, floor), x into the box, y to the user's left
      const Eigen::Vector2d fwd(std::cos(cupboard_yaw_), std::sin(cupboard_yaw_)), left(-fwd.y(), fwd.x());
      const Eigen::Vector2d corner = cupboard_xy_ - 0.5 * kCupboard.x() * fwd - 0.5 * kCupboard.y() * left;
      cupboard_.world_T_object.linear() = Eigen::AngleAxisd(cupboard_yaw_, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      cupboard_.world_T_object.translation() << corner.x(), corner.y(), 0;
      monitor::HingedDoor d;
      d.name = "cupboard";
      d.hinge_origin = {-kDoorThickness, 0, kDoorBottom};
      d.hinge_axis = Eigen::Vector3d::UnitZ();
      d.closed_dir = Eigen::Vector3d::UnitY();
      d.width_m = kDoorWidth;
      d.height_m = kDoorHeight;
      d.thickness_m = kDoorThickness;
      cupboard_.doors.push_back(d);
    }

    // the stranger, after the user's script
    truth_.user_from_s = t0;
    truth_.user_to_s = t0 + whole.duration;
    double end = truth_.user_to_s + 1.5;
    if (opt_.stranger) {
      const auto smb = body::MotionBody::of(*stranger_rig_, opt_.stranger_scale);
      body::MotionSequence sq;
      // in from the left, then facing the robot
      sq.then(mo::walk(smb, 2.6, 0.7)).then(mo::turn_around(smb, 1.0, -kPi / 2)).then(mo::stand(smb, 3.0));
      stranger_ = body::placed(sq.motion(), 3.45, 2.1, kPi);  // behind the side table and the chair: head to feet in view
      truth_.stranger_from_s = truth_.user_to_s + 1.0;
      end = std::max(end, truth_.stranger_from_s + stranger_.duration);
    }
    truth_.duration_s = end;

    auto act = [&](std::string n, double a, double b) { truth_.actions.push_back({std::move(n), t0 + a, t0 + b}); };
    act("stand_to_sit", sit_from, sit_to);
    act("drink", drink_from, drink_from + opt_.drink_s);
    act("take_pill", pill_from, pill_from + opt_.pill_s);
    act("sit_to_stand", up_from, up_to);
    act("open_cupboard", reach_from, reach_from + 4.0);
    std::sort(truth_.actions.begin(), truth_.actions.end(), [](const auto& a, const auto& b) { return a.start_s < b.start_s; });
    using K = monitor::EventKind;
    truth_.events = {{K::picked_up, "cup", cup_from_},      {K::put_back, "cup", cup_to_},
                     {K::picked_up, "pillbox", pill_from_}, {K::put_back, "pillbox", pill_to_},
                     {K::door_opened, "cupboard", door_from_}};
    std::sort(truth_.events.begin(), truth_.events.end(), [](const auto& a, const auto& b) { return a.time_s < b.time_s; });
  }

  HomeScenarioOptions opt_;
  std::shared_ptr<const Rig> user_rig_, stranger_rig_;
  body::Motion user_, stranger_;
  render::SceneObject chair_;
  Eigen::Vector2d table_xy_ = Eigen::Vector2d::Zero(), cupboard_xy_ = Eigen::Vector2d::Zero(), hinge_xy_ = Eigen::Vector2d::Zero();
  double cupboard_yaw_ = 0;
  double cup_from_ = 0, cup_to_ = 0, pill_from_ = 0, pill_to_ = 0, door_from_ = 0, door_to_ = 0;
  monitor::LargeObject table_, cupboard_;
  HomeScenarioTruth truth_;
};

/// The action classifier of the home scenes: eigenJoints + NBNN trained on
/// the procedural motions (drink, reach, wave) of three sizes g and three
/// headings of `rig`, in the world frame (z up) at `fps`. The scenes' people
/// are other shapes and sizes (their own width s and g).
[[nodiscard]] inline action::EigenJointsClassifier<> home_action_classifier(const body::BodyRig<body::Human10>& rig, double fps) {
  if (!(fps >= 5 && fps <= 60)) throw ConfigError("home_action_classifier fps", "frames per second in [5, 60]");
  namespace mo = body::motions;
  std::vector<action::JointSequence> train;
  auto sample = [&](const body::MotionBody& mb, const body::Motion& m, int label) {
    auto seq = action::from_skeletons(body::sample_skeletons(mb, m, fps));
    seq.label = label;
    seq.name = "procedural";
    train.push_back(std::move(seq));
  };
  for (double g : {0.92, 1.0, 1.08})
    for (double yaw : {-0.6, 0.0, 0.6}) {
      const auto mb = body::MotionBody::of(rig, g);
      sample(mb, body::placed(mo::drink(mb, 3.5 + g, true), 0, 0, yaw), 0);
      sample(mb, body::placed(mo::reach_forward(mb, 3.0 + g), 0, 0, yaw), 1);
      sample(mb, body::placed(mo::wave(mb, 3.0 + g), 0, 0, yaw), 2);
    }
  action::EigenJointsClassifierOptions o;
  o.layout = action::JointLayout::nite15();
  o.layout.up = {0.f, 0.f, 1.f};  // world frame
  o.features.sampling = action::TemporalSampling::uniform;
  o.features.frames = 20;
  return action::EigenJointsClassifier<>::fit(train, 3, o);
}

/// The stream segmentation of the home scenes (seed 6.2.1): a cup picked up
/// starts "drink", a pill box "take_pill" (both need the hand at the face),
/// the cupboard opened "open_cupboard"; sit/stand from the motion rules.
[[nodiscard]] inline action::ActionStreamOptions home_stream_options(double fps) {
  action::ActionStreamOptions o;
  o.layout = action::JointLayout::nite15();
  o.layout.up = {0.f, 0.f, 1.f};  // the skeletons are turned into the world frame (z up)
  o.class_names = {"drink", "reach", "wave"};
  o.train_fps = fps;
  o.object_rules = {{action::ObjectKind::cup, action::ObjectEventType::picked_up, {0}, "drink", true},
                    {action::ObjectKind::pillbox, action::ObjectEventType::picked_up, {0}, "take_pill", true},
                    {action::ObjectKind::cupboard, action::ObjectEventType::opened, {1}, "open_cupboard", false}};
  return o;
}

}  // namespace hamon::pipeline
