// hamon-demo: the whole system on one stream (seed 3.7, 4.4, 5.4, 6.2.1, 7.2).
//
//   hamon-demo                       # the embedded apartment scene, generated on the fly
//   hamon-demo --frames DIR          # depth (+ colour) frames as written by hamon-render / hamon-frames
//   hamon-demo --oni FILE.oni        # an OpenNI2 recording   (--device URI: a live sensor)
//
// Per frame: human detection (pipeline::DetectionLoop: motion-based, then
// single-image), identification of the person by body shape and clothing
// colour against the enrolled user (identify::BodyReidentifier; anyone else
// raises the stranger signal), the body-part forest's skeleton to initialise
// the articulated tracker, tracking with failure detection and
// re-initialisation (pipeline::TrackingLoop), action recognition on the
// tracked skeletons (action::ActionStream: object-started segments, motion
// rules, a sliding window) with object events from the table-top monitor
// (monitor workspace + key-frame tracker, when built with PCL).
//
// The embedded scene: the user walks into the living room, sits at the
// table, drinks from the cup, takes a pill, stands up and goes to the
// cupboard; later a stranger walks in. Nothing in the loop reads the
// ground truth; it is used only for the scores in the summary.
//
// Outputs (in --out): contact_sheet.png (a tile every 2 s: depth, mask,
// skeleton, name, action), frames.jsonl (one record per frame),
// summary.json, and the summary on the terminal.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>

#include <hamon/action/action_stream.hpp>
#include <hamon/action/eigen_joints_classifier.hpp>
#include <hamon/body.hpp>
#include <hamon/forest/body_parts.hpp>
#include <hamon/identify/anthropometrics.hpp>
#include <hamon/identify/body_colour.hpp>
#include <hamon/identify/body_reidentifier.hpp>
#include <hamon/io/image_sequence.hpp>
#include <hamon/io/json_lines.hpp>
#include <hamon/io/pictures.hpp>
#include <hamon/pipeline/detection_loop.hpp>
#include <hamon/pipeline/tracking_loop.hpp>
#include <hamon/render.hpp>
#include <hamon/render/seated.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#if defined(HAMON_HAVE_PCL)
#include <hamon/monitor/keyframe_tracker.hpp>
#include <hamon/monitor/to_action_event.hpp>
#include <hamon/monitor/workspace.hpp>
#endif
#if defined(HAMON_HAVE_OPENNI2)
#include <hamon/io/openni2_source.hpp>
#endif

namespace fs = std::filesystem;
using namespace hamon;
constexpr double kPi = 3.14159265358979;

namespace {

// ------------------------------------------------------------ the scene --
struct Script {
  body::Motion user, stranger;
  double user_start_s = 2.0;      // the room is empty before (the motion detector learns it)
  double stranger_start_s = 0;
  double drink_from = 0, drink_to = 0, pill_from = 0, pill_to = 0;
  double duration = 0;
  render::SceneObject chair;
};

body::MotionBody user_body(const body::BodyRig<body::Human10>& rig) { return body::MotionBody::of(rig, 1.0); }

Script make_script(const body::BodyRig<body::Human10>& user_rig, const body::BodyRig<body::Human10>& stranger_rig) {
  namespace mo = body::motions;
  Script s;
  const auto mb = user_body(user_rig);
  body::MotionSequence q;
  double t = 0;
  auto add = [&](const body::Motion& m, double blend = 0.3) {
    q.then(m, blend);
    const double start = t;
    t += m.duration;
    return start;
  };
  add(mo::walk(mb, 2.6, 0.7), 0);                          // in from the right, to the chair
  add(mo::turn_around(mb, 1.2, kPi / 2));                  // face the robot
  add(mo::sit_down(mb, 2.5));
  add(mo::sit_idle(mb, 1.5));
  s.drink_from = add(mo::drink(mb, 5.0, true));            // the cup from the side table
  s.drink_to = t;
  add(mo::sit_idle(mb, 1.0));
  s.pill_from = add(mo::drink(mb, 4.0, true));             // the pill: hand to mouth after the pill box
  s.pill_to = t;
  const double seated_at = s.drink_from + 1.0;
  add(mo::stand_up(mb, 2.5));
  add(mo::turn_around(mb, 1.5, kPi));                      // towards the cupboard
  add(mo::walk(mb, 2.5, 0.65));
  add(mo::reach_forward(mb, 4.0, 1.2));                    // opens the cupboard
  add(mo::stand(mb, 2.0));
  const body::Motion whole = body::placed(q.motion(), 2.9, -1.2, 0.0);
  s.user = {whole.duration, [whole](double tt) { return whole(tt); }};
  s.chair = render::chair_under(mb, whole(seated_at));
  const double user_end = s.user_start_s + whole.duration;
  s.stranger_start_s = user_end - 6.0;
  const auto smb = body::MotionBody::of(stranger_rig, 1.06);
  body::MotionSequence sq;
  sq.then(mo::walk(smb, 4.0, 0.7)).then(mo::stand(smb, 3.0));
  s.stranger = body::placed(sq.motion(), 3.6, -2.0, 0.0);
  s.duration = user_end + 1.5;
  // shift into the sequence's clock
  s.drink_from += s.user_start_s, s.drink_to += s.user_start_s, s.pill_from += s.user_start_s, s.pill_to += s.user_start_s;
  return s;
}

// The living room: a side table (cup, pill box) by the user's chair, the
// dining table behind, the cupboard ahead. The cup is a moving object.
constexpr float kSideX = 2.9f, kSideY = 1.3f, kSideH = 0.6f;
render::Scene room_without_cup() {
  render::Scene s = render::make_room(6.0f, 5.0f, 2.6f, 2.0f, 0.0f);
  s.add(render::make_table(0.5f, 0.5f, kSideH).place(kSideX, kSideY));
  s.add(render::make_table(1.2f, 0.8f, 0.75f).place(3.9f, 2.15f));
  s.add(render::make_cupboard(0.5f, 1.0f, 1.9f).place(5.1f, 1.2f));
  s.add(render::make_bed(2.0f, 0.9f).place(3.5f, -1.9f));
  return s;
}

// ------------------------------------------------------------ actions --
// eigenJoints + NBNN trained on the procedural motions of other body shapes,
// world frame (z up), at the demo's frame rate.
action::EigenJointsClassifier<> train_actions(const body::BodyRig<body::Human10>& rig, double fps) {
  namespace mo = body::motions;
  std::vector<action::JointSequence> train;
  auto sample = [&](const body::MotionBody& mb, const body::Motion& m, int label) {
    std::vector<Skeleton> frames;
    for (double t = 0; t <= m.duration; t += 1.0 / fps) {
      Skeleton s;
      const auto j = mb.joints(m(t));
      for (std::size_t k = 0; k < kJointCount; ++k) s.positions[k] = j[k].cast<float>(), s.confidence[k] = 1;
      frames.push_back(s);
    }
    auto seq = action::from_skeletons(frames);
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

action::ActionStreamOptions stream_options(double fps) {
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

// ------------------------------------------------------------ pictures --
ColorImage tile(const Frame& f, const pipeline::TrackingFrame& out, const std::string& who, const std::string& action) {
  ColorImage img = io::depth_colormap(f.depth_mm.view(), 500, 6000);
  if (out.mask) io::overlay_mask(img.view(), out.mask->view(), {255, 255, 255}, 0.35f);
  if (out.skeleton) io::draw_skeleton(img.view(), *out.skeleton, f.intrinsics, {40, 255, 40}, 2);
  cv::Mat m = io::mat_of(img.view());
  char line[96];
  std::snprintf(line, sizeof line, "t=%5.1fs %s", f.timestamp_s, who.c_str());
  cv::putText(m, line, {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  if (!action.empty()) cv::putText(m, action, {4, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(255, 255, 0), 1, cv::LINE_AA);
  return img;
}

ColorImage contact_sheet(const std::vector<ColorImage>& tiles, int columns) {
  if (tiles.empty()) return {};
  const int w = tiles[0].width(), h = tiles[0].height();
  const int rows = int((tiles.size() + std::size_t(columns) - 1) / std::size_t(columns));
  ColorImage sheet(w * columns, h * rows, Rgb8{0, 0, 0});
  for (std::size_t k = 0; k < tiles.size(); ++k) {
    const int ox = int(k % std::size_t(columns)) * w, oy = int(k / std::size_t(columns)) * h;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) sheet(ox + u, oy + v) = tiles[k](u, v);
  }
  return sheet;
}

Skeleton to_world(const Skeleton& s, const Transformf& world_T_camera) {
  Skeleton w = s;
  for (auto& p : w.positions) p = world_T_camera * p;
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hamon-demo: detection, identification, tracking, actions and object events on one stream"};
  std::string out_dir = "hamon-demo-out", frames_dir, oni, device;
  std::string model_path = HAMON_MODEL_DIR "/body_parts.hbp";
  double fps = 15, camera_height = 1.3, tilt_deg = 15;
  std::uint64_t seed = 1;
  app.add_option("-o,--out", out_dir, "output folder");
  app.add_option("--frames", frames_dir, "run on depth (+colour) frames in this folder instead of the embedded scene");
  app.add_option("--oni", oni, "run on an OpenNI2 recording");
  app.add_option("--device", device, "run on a live OpenNI2 device (URI; \"\" = the first)");
  app.add_option("--model", model_path, "body-part forest (hamon-train-parts)");
  app.add_option("--fps", fps, "frame rate of the embedded scene")->check(CLI::Range(5.0, 30.0));
  app.add_option("--camera-height", camera_height, "camera height for real input, metres");
  app.add_option("--tilt-deg", tilt_deg, "camera tilt down for real input, degrees");
  app.add_option("--seed", seed, "seed of the embedded scene's sensor noise");
  CLI11_PARSE(app, argc, argv);

  try {
    const auto t_start = std::chrono::steady_clock::now();
    fs::create_directories(out_dir);
    std::printf("hamon-demo: loading the body-part forest %s\n", model_path.c_str());
    const auto parts = forest::BodyPartClassifier::load(model_path);
    static const body::Human10 human;
    auto user_rig = std::make_shared<const body::BodyRig<body::Human10>>(human, body::RigOptions{0.1f});
    auto stranger_rig = std::make_shared<const body::BodyRig<body::Human10>>(human, body::RigOptions{0.25f});
    std::printf("hamon-demo: building the tracker's body model and training the action classifier\n");
    const track::TrackerModel<body::Human10> model(user_rig, {}, fs::path(out_dir) / "sdf-cache");
    const auto actions = train_actions(*user_rig, fps);

    // ---- the input ----
    const bool embedded = frames_dir.empty() && oni.empty() && device.empty();
    render::CameraPlacement cam;
    cam.tilt_rad = 0.25;
    cam.yaw_rad = 0.25;
    std::unique_ptr<render::SyntheticSequence> seq;
    std::unique_ptr<io::ImageSequenceSource> image_source;
    Script script;
    Transformf world_T_camera;
    if (embedded) {
      script = make_script(*user_rig, *stranger_rig);
      render::SequenceOptions so;
      so.camera = cam;
      so.fps = fps;
      so.frames = int(script.duration * fps);
      so.seed = seed;
      so.scene = room_without_cup();
      so.scene.add(script.chair);
      render::Outfit user_clothes;
      user_clothes.top = {200, 40, 40}, user_clothes.sleeve = {200, 40, 40}, user_clothes.bottom = {40, 40, 120};
      render::Outfit stranger_clothes;
      stranger_clothes.top = {40, 160, 60}, stranger_clothes.sleeve = {40, 160, 60}, stranger_clothes.bottom = {90, 70, 40};
      const auto& sc = script;
      auto urig = user_rig;
      const auto umb = user_body(*user_rig);
      // the cup: on the table, in the right hand while drinking
      so.moving_objects = [sc, umb](double t) {
        render::Scene s;
        auto in_hand = [&](render::SceneObject o, float dz) {
          const auto j = umb.joints(sc.user(t - sc.user_start_s));
          const Eigen::Vector3d h = j[index(Joint::right_hand)];
          return o.place(float(h.x()), float(h.y()), 0.0f, float(h.z()) - dz);
        };
        // a pill organiser: wider and lower than the cup
        const auto pills = render::make_cylinder(0.05f, 0.06f, {220, 60, 50}, render::label_of(render::SceneClass::pillbox), 16);
        const bool cup_held = t >= sc.drink_from + 0.6 && t <= sc.drink_to - 0.6;
        const bool pills_held = t >= sc.pill_from + 0.5 && t <= sc.pill_from + 1.6;
        s.add(cup_held ? in_hand(render::make_cup(), 0.05f) : render::make_cup().place(kSideX + 0.05f, kSideY - 0.16f, 0.0f, kSideH));
        s.add(pills_held ? in_hand(pills, 0.03f) : pills.place(kSideX - 0.14f, kSideY + 0.14f, 0.0f, kSideH));
        return s;
      };
      render::PersonSpec other;
      auto srig = stranger_rig;
      other.motion = [sc, srig](double t) {
        if (t < sc.stranger_start_s) return body::pose_body(*srig, sc.stranger(0), Transformd(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-20, 0, 0)));
        return body::pose_body(*srig, sc.stranger(t - sc.stranger_start_s));
      };
      other.outfit = stranger_clothes;
      so.second_person = other;
      render::PersonSpec user;
      user.motion = [sc, urig](double t) {
        if (t < sc.user_start_s) return body::pose_body(*urig, sc.user(0), Transformd(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-20, 0, 0)));
        return body::pose_body(*urig, sc.user(t - sc.user_start_s));
      };
      user.outfit = user_clothes;
      seq = std::make_unique<render::SyntheticSequence>(user, so);
      world_T_camera = cam.world_T_camera().cast<float>();
      std::printf("hamon-demo: embedded scene, %zu frames at %.0f fps (%.0f s): the user walks in, sits at the table, drinks, "
                  "takes a pill, goes to the cupboard; a stranger walks in at %.0f s\n",
                  seq->size(), fps, script.duration, script.stranger_start_s);
    } else {
      render::CameraPlacement real;
      real.height_m = camera_height;
      real.tilt_rad = tilt_deg * kPi / 180;
      world_T_camera = real.world_T_camera().cast<float>();
      if (!frames_dir.empty()) image_source = std::make_unique<io::ImageSequenceSource>(frames_dir);
    }
#if defined(HAMON_HAVE_OPENNI2)
    std::unique_ptr<io::OpenNI2Source> ni;
    if (!oni.empty() || !device.empty()) ni = std::make_unique<io::OpenNI2Source>(oni.empty() ? device : oni);
#else
    if (!oni.empty() || !device.empty()) throw ConfigError("--oni/--device", "a build with OpenNI2 (libopenni2-dev)");
#endif

    // ---- identification: the user is enrolled from one frame before the stream ----
    identify::BodyReidentifier reid;
    identify::BodySignature user_signature;
    bool enrolled = false;
    double last_identity_rms = -1;
    if (embedded) {
      render::SequenceOptions eo;
      eo.camera = cam;
      eo.frames = 1;
      eo.scene = room_without_cup();
      const auto umb = user_body(*user_rig);
      const body::Motion pose = body::placed(body::motions::stand(umb, 1), 2.6, 0.2, kPi / 2 + 0.3);
      render::PersonSpec p;
      auto urig = user_rig;
      p.motion = [urig, pose](double t) { return body::pose_body(*urig, pose(t)); };
      p.outfit = render::Outfit{};
      p.outfit->top = {200, 40, 40}, p.outfit->sleeve = {200, 40, 40}, p.outfit->bottom = {40, 40, 120};
      const auto f = render::SyntheticSequence(p, eo).frame(0);
      const auto est = parts.estimate_joints(f.depth_mm.view(), f.mask.view(), f.intrinsics);
      if (!est) throw InputError("hamon-demo: no skeleton in the enrolment frame");
      user_signature = {identify::anthropometrics(est->skeleton), identify::body_colour(f.color.view(), f.mask.view(), est->skeleton, f.intrinsics)};
      reid.enrol("user", user_signature);
      enrolled = true;
      std::printf("hamon-demo: enrolled \"user\" from one frame (body shape and clothing colour)\n");
    }

    // ---- the loops ----
    pipeline::DetectionLoopOptions dopt;
    dopt.camera_needs_target = false;  // no laser in this demo
    pipeline::DetectionLoop<> detection(pipeline::LegPipeline(detect::LegClassifier{}), dopt);
    std::optional<pipeline::DetectionOutput> last_detection;
    std::optional<Frame> current;
    auto detector = [&](const Frame& f) -> std::optional<Mask> {
      pipeline::DetectionInput in;
      in.camera = pipeline::CameraInput{f.depth_mm.view(), f.intrinsics, world_T_camera, f.timestamp_s};
      last_detection = detection(in);
      if (!last_detection->found() || !last_detection->person) return std::nullopt;
      return last_detection->person->mask;
    };
    auto skeletons = [&](const Frame& f, MaskView mask, const track::Observation&) -> std::optional<Skeleton> {
      const auto est = parts.estimate_joints(f.depth_mm.view(), mask, f.intrinsics);
      if (!est) return std::nullopt;
      return est->skeleton;
    };
    std::map<std::string, int> identity_frames;
    auto identifier = [&](const Frame& f, MaskView mask) -> pipeline::Identity {
      if (!enrolled) return {"unknown", true};  // real input: nobody enrolled, everybody is tracked
      // a person cut by the image border is not judged yet
      const int W = mask.width(), H = mask.height();
      for (int u = 0; u < W; ++u)
        if (mask(u, 0) || mask(u, H - 1)) return {"", false, false};
      for (int v = 0; v < H; ++v)
        if (mask(0, v) || mask(1, v) || mask(W - 1, v) || mask(W - 2, v)) return {"", false, false};
      const auto est = parts.estimate_joints(f.depth_mm.view(), mask, f.intrinsics);
      if (!est || !f.color) return {"", false, false};
      const identify::BodySignature sig{identify::anthropometrics(est->skeleton),
                                        identify::body_colour(f.color->view(), mask, est->skeleton, f.intrinsics)};
      if (!sig.colour && !sig.anthropometrics) return {"", false, false};
      // the SVM names the nearest enrolled person; the open-set gate (as in
      // pipeline::IdentificationLoop) decides whether they are that person:
      // the RMS feature distance to the enrolment, in noise units
      const auto m = reid(sig);
      const auto a = identify::body_features(sig, reid.options()), b = identify::body_features(user_signature, reid.options());
      if (!m.known() || !a || !b || a->size() != b->size()) return {"", false, false};
      last_identity_rms = (*a - *b).norm() / std::sqrt(float(a->size()));
      if (last_identity_rms <= 4.0) return {"user", true};
      return {"stranger", false};
    };
    action::ActionStream stream(actions, stream_options(fps));
    std::vector<action::StreamDetection> detected_actions;
    auto sink = [&](const Skeleton& s, double t) {
      for (auto& d : stream.push(to_world(s, world_T_camera), t)) detected_actions.push_back(d);
    };
    pipeline::TrackingLoop loop(model, detector, skeletons, identifier, sink);

#if defined(HAMON_HAVE_PCL)
    // the table-top monitor (seed 7.2): the table's surface from the semantic map
    monitor::LargeObject table{"side_table", "Side table", "living", Eigen::Isometry3d::Identity(), {0.5, 0.5, kSideH}, {}, {}};
    table.world_T_object.translation() << kSideX - 0.25, kSideY - 0.25, 0;
    table.surface = monitor::SupportingSurface{{0.25, 0.25, kSideH}, {0.5, 0.5}};
    Eigen::Isometry3d camera_T_world = Eigen::Isometry3d::Identity();
    {
      const Transformf inv = world_T_camera.inverse();
      camera_T_world.linear() = inv.rotation.toRotationMatrix().cast<double>();
      camera_T_world.translation() = inv.translation.cast<double>();
    }
    const auto surface = monitor::surface_in_cloud(table, camera_T_world);
    // QVGA at 3 m: a 50 cm table top is a few hundred pixels and the
    // sensor's steps are 1-2 cm, so the thresholds are looser than at VGA
    monitor::WorkspaceOptions wopt;
    wopt.min_plane_points = 100;
    wopt.plane_threshold_m = 0.02f;
    wopt.min_height_m = 0.02f;
    wopt.min_cluster_points = 10;
    wopt.cluster_tolerance_m = 0.03f;
    wopt.cluster_voxel_m = 0.0f;
    monitor::Workspace workspace;
    monitor::KeyFrameOptions kopt;
    kopt.missing_time_s = 0.8;
    monitor::KeyFrameTracker keyframes(kopt);
    // a size recogniser: 10 cm tall and narrow is a cup, lower is the pill organiser
    auto recognise = [](const auto&, const monitor::ObjectCluster& c) -> std::string {
      const auto& e = c.shape.extent_m;
      if (e.z() > 0.08f && e.x() < 0.14f) return "cup";
      if (e.z() <= 0.08f && e.x() < 0.16f) return "pillbox";
      return "unknown";
    };
    std::vector<monitor::WorkspaceEvent> object_events;
#endif

    // ---- run ----
    io::JsonLinesWriter log(fs::path(out_dir) / "frames.jsonl");
    std::vector<ColorImage> tiles;
    double next_tile_s = 0, next_report_s = 1.0, next_monitor_s = 0;
    std::int64_t stranger_alerts = 0, user_frames = 0, falls = 0;
    double err_sum = 0;
    std::int64_t err_n = 0;
    double first_stranger_s = -1;
    std::string current_action;
    double current_action_until = -1;
    std::size_t index = 0;
    const bool debug = std::getenv("HAMON_DEMO_DEBUG") != nullptr;
    auto on_frame = [&](const pipeline::TrackingFrame& out) {
      const Frame& f = *current;
      if (out.outcome == pipeline::FrameOutcome::stranger) {
        ++stranger_alerts;
        if (first_stranger_s < 0) first_stranger_s = f.timestamp_s;
      }
      if (out.outcome == pipeline::FrameOutcome::tracked) ++user_frames;
      if (last_detection && last_detection->person && last_detection->person->fallen()) ++falls;
#if defined(HAMON_HAVE_PCL)
      if (f.timestamp_s >= next_monitor_s) {  // the table at 5 Hz
        next_monitor_s = f.timestamp_s + 0.2;
        Cloudf pts(3, Eigen::Index(f.depth_mm.size()));
        const auto& K = f.intrinsics;
        for (int v = 0; v < f.depth_mm.height(); ++v)
          for (int u = 0; u < f.depth_mm.width(); ++u) {
            const float z = 0.001f * float(f.depth_mm(u, v));
            pts.col(Eigen::Index(v) * f.depth_mm.width() + u) =
                z > 0 ? Eigen::Vector3f(float((u - K.cx) / K.fx) * z, float((v - K.cy) / K.fy) * z, z)
                      : Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
          }
        const Mask person = out.mask ? *out.mask : Mask(f.depth_mm.width(), f.depth_mm.height(), 0);
        if (workspace.status != monitor::WorkspaceStatus::ok) workspace = monitor::find_workspace(pts, person.view(), wopt, surface);
        if (debug) std::printf("    workspace %s\n", monitor::to_string(workspace.status));
        if (workspace.status == monitor::WorkspaceStatus::ok) {
          std::vector<monitor::ClusterShape> shapes;
          for (const auto& c : monitor::find_clusters(pts, person.view(), workspace, wopt, recognise)) shapes.push_back(c.shape);
          if (debug)
            for (const auto& c : shapes)
              std::printf("    t=%.1f cluster %s extent %.2f %.2f %.2f points %d\n", f.timestamp_s, c.label.c_str(), c.extent_m.x(),
                          c.extent_m.y(), c.extent_m.z(), c.points);
          for (const auto& e : keyframes.update(f.timestamp_s, shapes)) {
            object_events.push_back(e);
            if (const auto ae = monitor::to_action_event(e)) stream.push_event(*ae);
          }
        }
      }
#endif
      for (const auto& d : detected_actions)
        if (d.end_s >= f.timestamp_s - 3.0) current_action = d.action, current_action_until = d.end_s + 1.5;
      if (f.timestamp_s > current_action_until) current_action.clear();
      std::string who = out.identity ? out.identity->name : (out.outcome == pipeline::FrameOutcome::tracked ? "user" : "");
      if (out.outcome == pipeline::FrameOutcome::stranger) who = "STRANGER";
      if (out.outcome == pipeline::FrameOutcome::no_person) who = "nobody";
      if (out.outcome == pipeline::FrameOutcome::identifying) who = "someone";
      if (seq && out.skeleton) {
        const auto gt = seq->frame(index).joints_cam;
        double e = 0;
        for (std::size_t j = 0; j < kJointCount; ++j) e += (out.skeleton->positions[j] - gt.positions[j]).norm() / kJointCount;
        err_sum += e, ++err_n;
      }
      if (f.timestamp_s >= next_tile_s) {
        tiles.push_back(tile(f, out, who + " (" + pipeline::to_string(out.outcome) + ")", current_action));
        next_tile_s += 2.0;
      }
      nlohmann::json rec;
      rec["frame"] = f.index;
      rec["time_s"] = f.timestamp_s;
      rec["outcome"] = pipeline::to_string(out.outcome);
      rec["tracker"] = track::to_string(out.track_status);
      rec["overlap"] = out.overlap;
      if (out.identity) rec["identity"] = out.identity->name, rec["identity_rms"] = last_identity_rms;
      if (out.skeleton) rec["joints_cam"] = io::to_json(*out.skeleton);
      if (!current_action.empty()) rec["action"] = current_action;
      log.write(rec);
      if (f.timestamp_s >= next_report_s) {
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        std::printf("  t=%5.1f s  %-9s %-14s tracked %lld frames, %zu actions, %.1f s elapsed\n", f.timestamp_s,
                    who.c_str(), pipeline::to_string(out.outcome), static_cast<long long>(user_frames),
                    detected_actions.size(), wall);
        std::fflush(stdout);
        next_report_s += 1.0;
      }
      ++index;
    };
    struct Source {
      render::SyntheticSequence* seq = nullptr;
      io::ImageSequenceSource* images = nullptr;
#if defined(HAMON_HAVE_OPENNI2)
      io::OpenNI2Source* ni = nullptr;
#endif
      std::optional<Frame>* current = nullptr;
      std::optional<Frame> next() {
        std::optional<Frame> f;
        if (seq) {
          if (auto s = seq->next()) f = s->to_frame();
        } else if (images) {
          f = images->next();
#if defined(HAMON_HAVE_OPENNI2)
        } else if (ni) {
          Frame fr;
          for (int tries = 0; tries < 30; ++tries) {
            const auto st = ni->next(fr);
            if (st == FrameStatus::ok) {
              f = std::move(fr);
              break;
            }
            if (st == FrameStatus::end_of_stream) break;
          }
#endif
        }
        *current = f;
        return f;
      }
    } source;
    source.seq = seq.get();
    source.images = image_source.get();
#if defined(HAMON_HAVE_OPENNI2)
    source.ni = ni.get();
#endif
    source.current = &current;
    const auto t_loop = std::chrono::steady_clock::now();
    const auto summary = loop.run(source, on_frame);
    for (auto& d : stream.finish()) detected_actions.push_back(d);
    const double loop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_loop).count();

    // ---- summary ----
    const double video_s = summary.frames / std::max(1.0, fps);
    const double proc_fps = summary.frames / std::max(1e-9, loop_s);
    std::printf("\nhamon-demo summary (%s, %lld frames)\n", embedded ? "embedded scene" : "real input",
                static_cast<long long>(summary.frames));
    std::printf("  people: user tracked in %lld frames (%lld initialisations), nobody in %lld, stranger alerts %lld%s\n",
                static_cast<long long>(summary.tracked), static_cast<long long>(summary.initialisations),
                static_cast<long long>(summary.no_person), static_cast<long long>(stranger_alerts),
                first_stranger_s >= 0 ? (" (first at " + std::to_string(int(first_stranger_s)) + " s)").c_str() : "");
    std::printf("  actions:\n");
    nlohmann::json js;
    js["frames"] = summary.frames;
    js["tracked"] = summary.tracked;
    js["stranger_alerts"] = stranger_alerts;
    js["first_stranger_s"] = first_stranger_s;
    for (const auto& d : detected_actions) {
      std::printf("    %5.1f-%5.1f s  %-14s (%s)\n", d.start_s, d.end_s, d.action.c_str(), std::string(action::to_string(d.trigger)).c_str());
      js["actions"].push_back({{"action", d.action}, {"start_s", d.start_s}, {"end_s", d.end_s}, {"trigger", std::string(action::to_string(d.trigger))}});
    }
#if defined(HAMON_HAVE_PCL)
    std::printf("  object events:\n");
    for (const auto& e : object_events) {
      std::printf("    %5.1f s  %-10s %s (object %d)\n", e.time_s, monitor::to_string(e.kind), e.label.c_str(), e.object_id);
      js["object_events"].push_back({{"time_s", e.time_s}, {"kind", monitor::to_string(e.kind)}, {"label", e.label}});
    }
#else
    std::printf("  object events: not available (a build without PCL)\n");
#endif
    std::printf("  falls: %lld frames with a fallen person\n", static_cast<long long>(falls));
    if (embedded) {
      std::printf("  ground truth (for scoring only): drink %.1f-%.1f s, pill %.1f-%.1f s, stranger from %.1f s; mean joint error while tracked %.3f m\n",
                  script.drink_from, script.drink_to, script.pill_from, script.pill_to, script.stranger_start_s,
                  err_n ? err_sum / double(err_n) : 0.0);
      js["joint_err_m"] = err_n ? err_sum / double(err_n) : 0.0;
    }
    std::printf("  speed: %.1f frames per second on one thread (%.1f s of video in %.1f s)\n", proc_fps, video_s, loop_s);
    js["fps"] = proc_fps;
    js["end"] = pipeline::to_string(summary.end);
    std::ofstream(fs::path(out_dir) / "summary.json") << js.dump(2) << '\n';
    const auto sheet = contact_sheet(tiles, 5);
    if (!sheet.empty()) io::write_image(fs::path(out_dir) / "contact_sheet.png", sheet);
    std::printf("wrote %s/contact_sheet.png, frames.jsonl, summary.json\n", out_dir.c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "hamon-demo: %s\n", e.what());
    return 1;
  }
  return 0;
}
