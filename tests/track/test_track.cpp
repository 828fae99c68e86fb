// track: the articulated SDF tracker's energy (gradient checks of every
// term), outliers, reciprocal term, visibility, leg-crossing fix,
// initialisation, failure detection, bad input, SDF cache, and both body
// templates through the same interface. Frames are rendered by `render`.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <hamon/body.hpp>
#include <hamon/body/makehuman.hpp>
#include <hamon/render.hpp>
#include <hamon/track.hpp>
#include <memory>

#include "test_support.hpp"

using namespace hamon;
using track::Observation;
using Model = track::TrackerModel<body::Human10>;
using Pose = Model::Pose;

namespace {

struct Scene {
  std::shared_ptr<const body::BodyRig<body::Human10>> rig;
  std::unique_ptr<Model> model;
  body::MotionBody mb;
};

// One rig and model for the whole file (building the SDFs takes about a second).
Scene& scene() {
  static Scene s = [] {
    Scene sc;
    static const body::Human10 human;
    sc.rig = std::make_shared<const body::BodyRig<body::Human10>>(human, body::RigOptions{0.05f});
    sc.model = std::make_unique<Model>(sc.rig);
    sc.mb = body::MotionBody::of(*sc.rig, 1.0);
    return sc;
  }();
  return s;
}

render::CameraPlacement camera() {
  render::CameraPlacement c;
  c.tilt_rad = 0.25;
  return c;
}

// A rendered sequence of `motion` (world frame) with optional sensor noise.
render::SyntheticSequence sequence(const body::Motion& m, int frames, bool noise = false) {
  render::SequenceOptions so;
  so.camera = camera();
  so.frames = frames;
  so.sensor_noise = noise;
  so.seed = 3;
  auto rig = scene().rig;
  return render::SyntheticSequence([rig, m](double t) { return body::pose_body(*rig, m(t)); }, so);
}

// The ground-truth pose of motion m at time t in the camera frame.
Pose pose_in_camera(const body::Motion& m, double t) {
  const Transformd cw = camera().world_T_camera().inverse();
  Pose p = m(t);
  p.translation = cw * p.translation;
  p.rotations[0] = cw.rotation * p.rotations[0];
  return p;
}

double joint_error(const Skeleton& a, const Skeleton& b) {
  double e = 0;
  for (std::size_t j = 0; j < kJointCount; ++j) e += (a.positions[j] - b.positions[j]).norm();
  return e / double(kJointCount);
}

body::Motion standing() { return body::placed(body::motions::stand(scene().mb, 4), 2.6, 0.0, 1.5708 + 0.3); }

Observation observe(const render::SyntheticFrame& f) {
  return Observation::from_depth(f.depth_mm.view(), f.mask.view(), f.intrinsics);
}

// A pose moved off `p`: translation and every part's rotation.
Pose perturbed(const Pose& p, double t_m, double r_rad, std::uint64_t seed) {
  Rng rng(seed);
  Pose::Tangent d = Pose::Tangent::Zero();
  for (int k = 0; k < 3; ++k) d(k) = rng.uniform(-t_m, t_m);
  for (int k = 3; k < Pose::scale_index; ++k) d(k) = rng.uniform(-r_rad, r_rad);
  return p.retract(d);
}

}  // namespace

TEST_CASE("energy gradient matches central differences for the data and reciprocal terms, with scale") {
  auto& sc = scene();
  const auto m = standing();
  const auto f = sequence(m, 1).frame(0);
  const Observation obs = observe(f);
  REQUIRE(obs.usable());
  const Pose gt = pose_in_camera(m, 0);
  for (double lambda : {0.0, 0.5}) {
    track::EnergyOptions eo;
    eo.reciprocal_weight = lambda;
    eo.optimise_scale = true;
    eo.reciprocal_tolerance_px = 0;
    const track::ArticulatedEnergy<body::Human10> E(*sc.model, obs, eo);
    for (std::uint64_t seed : {1u, 2u}) {
      const Pose p = perturbed(gt, 0.04, 0.12, seed);
      Pose::Tangent g;
      const double e0 = E(p, g);
      CHECK(e0 > 0);
      if (lambda > 0) CHECK(E.stats().reciprocal > 0);
      const double h = 1e-4;
      int bad = 0;
      for (int k = 0; k < Pose::tangent_dim; ++k) {
        Pose::Tangent d = Pose::Tangent::Zero();
        d(k) = h;
        const double num = (E.value(p.retract(d)) - E.value(p.retract(-d))) / (2 * h);
        // assignments switch between parts at a few points; allow a small slack
        if (std::abs(num - g(k)) > 0.02 * std::abs(num) + 1e-3 * g.cwiseAbs().maxCoeff()) {
          ++bad;
          MESSAGE("lambda " << lambda << " component " << k << ": analytic " << g(k) << " numeric " << num);
        }
      }
      CHECK(bad <= 1);
    }
  }
}

TEST_CASE("the energy is least near the true pose and BFGS tracking recovers it") {
  auto& sc = scene();
  const auto m = standing();
  const auto f = sequence(m, 1, true).frame(0);
  const Observation obs = observe(f);
  const Pose gt = pose_in_camera(m, 0);
  const track::ArticulatedEnergy<body::Human10> E(*sc.model, obs);
  const Pose off = perturbed(gt, 0.05, 0.15, 9);
  CHECK(E.value(gt) < E.value(off));

  track::Tracker<body::Human10> tr(*sc.model);
  tr.set_pose(off);
  const double before = joint_error(tr.skeleton(off), f.joints_cam);
  track::TrackResult<10> r;
  for (int k = 0; k < 3; ++k) r = tr.track(obs);  // the same frame three times
  CHECK(r.status == track::TrackStatus::tracking);
  const double after = joint_error(r.skeleton, f.joints_cam);
  MESSAGE("joint error " << before << " m -> " << after << " m");
  CHECK(after < 0.5 * before);
  CHECK(after < 0.04);
  CHECK(r.overlap > 0.8);
}

TEST_CASE("outlier removal drops points beyond D_thresh") {
  auto& sc = scene();
  const auto m = standing();
  Observation obs = observe(sequence(m, 1).frame(0));
  const Pose gt = pose_in_camera(m, 0);
  const Eigen::Index n = obs.points.cols();
  Eigen::Matrix3Xf pts(3, n + 50);
  pts.leftCols(n) = obs.points;
  for (int k = 0; k < 50; ++k) pts.col(n + k) = obs.points.col(k) + Eigen::Vector3f(0.0f, -1.2f, 0.0f);  // 1.2 m above
  obs.points = pts;
  track::EnergyOptions with, without;
  with.reciprocal_weight = without.reciprocal_weight = 0;
  without.outlier_distance_m = std::numeric_limits<double>::infinity();
  const track::ArticulatedEnergy<body::Human10> A(*sc.model, obs, with), B(*sc.model, obs, without);
  const double ea = A.value(gt), eb = B.value(gt);
  CHECK(A.stats().outliers >= 50);
  CHECK(B.stats().outliers == 0);
  CHECK(eb > 10 * ea);
  track::EnergyOptions too_much;
  too_much.reciprocal_weight = 2.0;
  CHECK_THROWS_AS(track::ArticulatedEnergy<body::Human10>(*sc.model, obs, too_much), ConfigError);
}

TEST_CASE("the reciprocal term penalises template parts outside the silhouette, not occluded ones") {
  auto& sc = scene();
  const auto m = standing();
  const Observation obs = observe(sequence(m, 1).frame(0));
  const Pose gt = pose_in_camera(m, 0);
  track::EnergyOptions eo;
  eo.reciprocal_weight = 1;
  const track::ArticulatedEnergy<body::Human10> E(*sc.model, obs, eo);
  (void)E.value(gt);
  const double at_truth = E.stats().reciprocal;
  Pose side = gt;
  side.translation.x() += 0.15;
  (void)E.value(side);
  CHECK(E.stats().reciprocal > 20 * std::max(at_truth, 1e-9));
  // a wall of depth in front of everything: every sample is occluded
  Observation walled = obs;
  for (auto& z : walled.depth_m.pixels()) z = 0.5f;
  walled.silhouette.fill(0);
  walled.silhouette(0, 0) = 255;
  walled.silhouette_field = sdf::DistanceField2D<float>(sdf::signed_distance_transform(walled.silhouette.view()));
  const track::ArticulatedEnergy<body::Human10> W(*sc.model, walled, eo);
  (void)W.value(side);
  CHECK(W.stats().reciprocal_active == 0);
}

TEST_CASE("visibility freezes parts outside the image and keeps free-space parts free") {
  auto& sc = scene();
  // the person stands at the right image edge: the left half of the body is in view
  const auto m = body::placed(body::motions::stand(sc.mb, 4), 2.4, -1.45, 1.5708);
  const auto f = sequence(m, 1).frame(0);
  const Observation obs = observe(f);
  REQUIRE(obs.usable());
  track::Tracker<body::Human10> tr(*sc.model);
  const Pose gt = pose_in_camera(m, 0);
  const auto vis = tr.visibility(gt, obs);
  int visible = 0;
  for (bool v : vis) visible += v;
  CHECK(visible >= 2);
  CHECK(visible <= 8);
  // frozen parts keep their rotation through a frame of tracking
  tr.set_pose(gt);
  const auto r = tr.track(obs);
  for (std::size_t i = 1; i < 10; ++i)
    if (!r.visible[i]) CHECK(tr.pose()->rotations[i].angularDistance(gt.rotations[i]) < 1e-9);

  // a limb moved off the silhouette onto far background is free space: still visible
  const auto f2 = sequence(standing(), 1).frame(0);
  const Observation o2 = observe(f2);
  Pose raised = pose_in_camera(standing(), 0);
  raised.rotations[index(body::Part10::right_upper_arm)] =
      raised.rotations[index(body::Part10::right_upper_arm)] * Eigen::Quaterniond(Eigen::AngleAxisd(-1.4, Eigen::Vector3d::UnitY()));
  CHECK(tr.visibility(raised, o2)[index(body::Part10::right_forearm)]);
}

TEST_CASE("leg collision energy: crossed legs collide, standing legs do not, and the fix keeps a real crossing") {
  auto& sc = scene();
  const Pose gt = pose_in_camera(standing(), 0);
  const double c_stand = track::leg_collision(*sc.model, sc.model->tree().forward(gt), 200.0);
  // push the left leg into the right one
  Pose crossed = gt;
  crossed.rotations[index(body::Part10::left_thigh)] =
      crossed.rotations[index(body::Part10::left_thigh)] * Eigen::Quaterniond(Eigen::AngleAxisd(-0.35, Eigen::Vector3d::UnitY()));
  const double c_cross = track::leg_collision(*sc.model, sc.model->tree().forward(crossed), 200.0);
  MESSAGE("collision standing " << c_stand << ", crossed " << c_cross);
  CHECK(c_stand < 1.0);
  CHECK(c_cross > 3.0);

  // the leg-crossing motion: tracked with the fix on, error stays small
  const auto m = body::placed(body::motions::leg_crossing(sc.mb, 5), 2.6, 0.0, 1.5708 + 0.2);
  auto seq = sequence(m, 40);
  track::Tracker<body::Human10> tr(*sc.model);
  tr.set_pose(pose_in_camera(m, 0));
  double worst = 0;
  for (std::size_t i = 0; i < seq.size(); i += 2) {
    const auto f = seq.frame(i);
    const auto r = tr.track(observe(f));
    worst = std::max(worst, joint_error(r.skeleton, f.joints_cam));
  }
  CHECK(worst < 0.06);
}

TEST_CASE("initialisation from a noisy skeleton, with the body scale estimated") {
  auto& sc = scene();
  static const body::Human10 human;
  auto tall = std::make_shared<const body::BodyRig<body::Human10>>(human, body::RigOptions{0.05f});
  const auto mb = body::MotionBody::of(*tall, 1.1);
  const auto m = body::placed(body::motions::wave(mb, 4), 2.7, 0.0, 1.5708);
  Pose gt = pose_in_camera(m, 2.0);
  REQUIRE(gt.scale == doctest::Approx(1.1));
  const Skeleton truth = sc.rig->joints(sc.model->tree().forward(gt));
  Skeleton noisy = truth;
  Rng rng(5);
  for (auto& p : noisy.positions) p += Eigen::Vector3f(float(rng.normal(0, 0.03)), float(rng.normal(0, 0.03)), float(rng.normal(0, 0.03)));
  track::JointFitOptions jo;
  jo.estimate_scale = true;
  const auto fit = track::initialise_from_skeleton(*sc.model, noisy, 1.0, jo);
  REQUIRE(fit);
  CHECK(fit->pose.scale == doctest::Approx(1.1).epsilon(0.04));
  const double err = joint_error(sc.rig->joints(sc.model->tree().forward(fit->pose)), truth);
  // 3 cm of noise per axis leaves the noisy joints 5.5 cm from the truth. The
  // body's fixed bone lengths remove part of it, so the fit must be closer to
  // the truth than its input. GCC and clang builds land on different minima of
  // the same energy (4.3 and 5.1 cm), so no tighter absolute bound.
  const double noise = joint_error(noisy, truth);
  MESSAGE("init joint error " << err << " m (noisy input " << noise << " m), rms " << fit->rms_m);
  CHECK(err < noise);
  // too few joints: no initialisation
  Skeleton sparse;
  sparse.positions[0] = truth.positions[0];
  sparse.confidence[0] = 1;
  CHECK_FALSE(track::initialise_from_skeleton(*sc.model, sparse));
  track::Tracker<body::Human10> tr(*sc.model);
  CHECK_FALSE(tr.initialise(sparse));
  CHECK_FALSE(tr.initialised());
}

TEST_CASE("failure detection reports a lost pose and re-initialises from a skeleton source") {
  auto& sc = scene();
  const auto m = standing();
  const auto f = sequence(m, 1).frame(0);
  const Observation obs = observe(f);
  const Pose gt = pose_in_camera(m, 0);
  // one short BFGS step per frame: a pose far off cannot be pulled back in one frame
  track::TrackerOptions slow;
  slow.max_iterations = 1;
  slow.max_step = 0.05;
  track::Tracker<body::Human10> tr(*sc.model, slow);
  CHECK(tr.overlap(gt, obs) > 0.8);
  Pose away = gt;
  away.translation.x() += 0.7;  // beside the person
  CHECK(tr.overlap(away, obs) < 0.3);
  tr.set_pose(away);
  const auto lost = tr.track(obs);
  CHECK(lost.status == track::TrackStatus::lost);
  CHECK(lost.overlap < 0.75);
  tr.set_pose(away);
  int calls = 0;
  const auto again = tr.track(obs, [&](const Observation&) -> std::optional<Skeleton> {
    ++calls;
    return f.joints_cam;
  });
  CHECK(calls == 1);
  CHECK(again.status == track::TrackStatus::reinitialised);
  CHECK(joint_error(again.skeleton, f.joints_cam) < 0.04);
  // an uninitialised tracker asks the source too
  track::Tracker<body::Human10> fresh(*sc.model);
  CHECK(fresh.track(obs).status == track::TrackStatus::not_initialised);
  CHECK(fresh.track(obs, [&](const Observation&) { return std::optional<Skeleton>(f.joints_cam); }).ok());
  CHECK(fresh.track(obs, [&](const Observation&) { return std::optional<Skeleton>(); }).ok());  // already tracking
}

TEST_CASE("bad input gives a status: empty silhouette, NaN depth, a person leaving the image, wrong sizes") {
  auto& sc = scene();
  const auto m = standing();
  const auto f = sequence(m, 1).frame(0);
  track::Tracker<body::Human10> tr(*sc.model);
  tr.set_pose(pose_in_camera(m, 0));
  // empty silhouette
  const Mask none(f.mask.width(), f.mask.height(), 0);
  const Observation empty = Observation::from_depth(f.depth_mm.view(), none.view(), f.intrinsics);
  CHECK_FALSE(empty.usable());
  CHECK(tr.track(empty).status == track::TrackStatus::no_observation);
  // all-NaN metric depth
  Image<float> nan_depth(f.depth_mm.width(), f.depth_mm.height(), std::numeric_limits<float>::quiet_NaN());
  const Observation nan_obs = Observation::from_depth(DepthViewM(nan_depth.view()), f.mask.view(), f.intrinsics);
  CHECK_FALSE(nan_obs.usable());
  CHECK(tr.track(nan_obs).status == track::TrackStatus::no_observation);
  // zero depth
  const DepthImageMm zeros(f.depth_mm.width(), f.depth_mm.height(), 0);
  CHECK(tr.track(Observation::from_depth(zeros.view(), f.mask.view(), f.intrinsics)).status ==
        track::TrackStatus::no_observation);
  // a handful of pixels: too few points
  Mask few(f.mask.width(), f.mask.height(), 0);
  for (int u = 0; u < 6; ++u) few(160 + u, 100) = 255;
  CHECK_FALSE(Observation::from_depth(f.depth_mm.view(), few.view(), f.intrinsics).usable());
  // wrong sizes
  const Mask small(10, 10, 255);
  CHECK_THROWS_AS((void)Observation::from_depth(f.depth_mm.view(), small.view(), f.intrinsics), InputError);
  CHECK_THROWS_AS((void)Observation::from_depth(f.depth_mm.view(), f.mask.view(), Intrinsics::kinect_vga()), InputError);
  // the person walks out of view: tracking ends in no_observation or lost, never a crash
  const auto out = body::placed(body::motions::walk(sc.mb, 4, 1.2), 2.6, 0.6, 0.0);
  auto seq = sequence(out, 60);
  track::Tracker<body::Human10> walker(*sc.model);
  walker.set_pose(pose_in_camera(out, 0));
  track::TrackStatus last = track::TrackStatus::tracking;
  for (std::size_t i = 0; i < seq.size(); i += 3) {
    const auto fr = seq.frame(i);
    const auto r = walker.track(observe(fr));
    last = r.status;
    for (const auto& p : r.skeleton.positions) CHECK(p.allFinite());
  }
  CHECK((last == track::TrackStatus::no_observation || last == track::TrackStatus::lost));
  track::TrackerOptions no_iterations;
  no_iterations.max_iterations = 0;
  CHECK_THROWS_AS(track::Tracker<body::Human10>(*sc.model, no_iterations), ConfigError);
}

TEST_CASE("a pose that explains too few points is lost, also with failure detection off") {
  auto& sc = scene();
  const auto m = standing();
  const auto f = sequence(m, 1).frame(0);
  const Observation obs = observe(f);
  track::TrackerOptions o;
  o.failure_detection = false;
  o.energy.reciprocal_weight = 0;  // with it, the silhouette pulls a pose 1.5 m off back onto the person
  track::Tracker<body::Human10> tr(*sc.model, o);
  auto far = pose_in_camera(m, 0);
  tr.set_pose(far);
  const auto near = tr.track(obs);  // the right pose: tracking
  CHECK(near.status == track::TrackStatus::tracking);
  CHECK(double(near.stats.inliers) > 0.8 * double(obs.points.cols()));
  far.translation.x() += 1.5;  // 1.5 m to the side of the person: every point is an outlier
  tr.set_pose(far);
  const auto lost = tr.track(obs);
  CHECK(lost.status == track::TrackStatus::lost);
  CHECK(lost.stats.inliers == 0);
  // a skeleton source re-initialises it on the person
  const auto again = tr.track(obs, [&](const Observation&) { return std::optional<Skeleton>(f.joints_cam); });
  CHECK(again.status == track::TrackStatus::reinitialised);
  CHECK(joint_error(again.skeleton, f.joints_cam) < 0.05);
  // 0 turns the check off: the far pose is reported as tracking
  o.min_explained_fraction = 0;
  track::Tracker<body::Human10> blind(*sc.model, o);
  blind.set_pose(far);
  CHECK(blind.track(obs).status == track::TrackStatus::tracking);
  o.min_explained_fraction = 1.5;
  CHECK_THROWS_AS(track::Tracker<body::Human10>(*sc.model, o), ConfigError);
}

TEST_CASE("part SDFs are cached on disk and a damaged cache entry is rebuilt") {
  auto& sc = scene();
  const auto dir = test::temp_dir("track-sdf-cache");
  track::ModelOptions mo;
  mo.sdf.voxel_size = 0.01;  // coarse: fast
  const Model a(sc.rig, mo, dir);
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.path().extension() == ".sdf";
  CHECK(files == 10);
  const Model b(sc.rig, mo, dir);
  CHECK(b.sdf(3).values() == a.sdf(3).values());
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::ofstream(e.path(), std::ios::binary | std::ios::trunc) << "garbage";
  }
  const Model c(sc.rig, mo, dir);
  CHECK(c.sdf(3).values() == a.sdf(3).values());
}

TEST_CASE("the MakeHuman template is tracked through the same interface") {
  HAMON_REQUIRE_DATA(dir, "makehuman");
  const auto mh = body::MakeHuman10::load(dir);
  auto rig = std::make_shared<const body::BodyRig<body::MakeHuman10>>(mh);
  const track::TrackerModel<body::MakeHuman10> model(rig);
  const auto mb = body::MotionBody::of(*rig, 1.0);
  const auto m = body::placed(body::motions::walk(mb, 3, 0.8), 2.9, -0.6, 0.0);
  render::SequenceOptions so;
  so.camera = camera();
  so.frames = 20;
  so.sensor_noise = true;
  render::SyntheticSequence seq([rig, m](double t) { return body::pose_body(*rig, m(t)); }, so);
  track::Tracker<body::MakeHuman10> tr(model);
  REQUIRE(tr.initialise(seq.frame(0).joints_cam));
  double err = 0;
  int n = 0;
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const auto f = seq.frame(i);
    const auto r = tr.track(observe(f));
    CHECK(r.ok());
    err += joint_error(r.skeleton, f.joints_cam), ++n;
  }
  MESSAGE("MakeHuman mean joint error " << err / n << " m");
  CHECK(err / n < 0.05);
}

TEST_CASE("body width s and scale g are estimated from the first frames") {
  static const body::Human10 human;
  auto wide = std::make_shared<const body::BodyRig<body::Human10>>(human, body::RigOptions{0.3f});
  const auto mb = body::MotionBody::of(*wide, 1.05);
  const auto m = body::placed(body::motions::wave(mb, 4), 2.6, 0.0, 1.5708 + 0.2);
  render::SequenceOptions so;
  so.camera = camera();
  so.frames = 6;
  render::SyntheticSequence seq([wide, m](double t) { return body::pose_body(*wide, m(t)); }, so);
  std::vector<Observation> frames;
  for (std::size_t i = 0; i < seq.size(); ++i) frames.push_back(observe(seq.frame(i)));
  track::ShapeOptions opt;
  opt.widths = {-0.1, 0.1, 0.3, 0.5};
  const auto est = track::estimate_shape(human, frames, seq.frame(0).joints_cam, opt);
  for (const auto& [s, e] : est.scores) MESSAGE("s = " << s << ": mean energy " << e);
  CHECK(est.width == doctest::Approx(0.3));
  CHECK(est.scale == doctest::Approx(1.05).epsilon(0.03));
  // no usable joints: a clear error
  CHECK_THROWS_AS((void)track::estimate_shape(human, frames, Skeleton{}, opt), InputError);
}

TEST_CASE("with optimise_scale the tracker learns the body's size g from the depth data and keeps it") {
  auto& sc = scene();
  // the person is 10 % smaller than the template at g = 1
  const auto small = body::MotionBody::of(*sc.rig, 0.9);
  const auto m = body::placed(body::motions::walk(small, 4, 0.6), 2.6, -0.4, 0.3);
  const auto seq = sequence(m, 20, true);
  Pose start = pose_in_camera(m, 0);
  REQUIRE(start.scale == doctest::Approx(0.9));
  start.scale = 1.0;  // the tracker does not know the size
  // mean joint error over the second half (the lost frames' poses count too)
  int lost = 0;
  const auto run = [&](track::TrackerOptions opt, double& err) {
    track::Tracker<body::Human10> tr(*sc.model, opt);
    tr.set_pose(start);
    err = 0;
    lost = 0;
    int n = 0;
    for (std::size_t i = 0; i < seq.size(); ++i) {
      const auto r = tr.track(observe(seq.frame(i)));
      lost += !r.ok();
      if (i >= seq.size() / 2) err += joint_error(r.skeleton, seq.frame(i).joints_cam), ++n;
    }
    err /= n;
    return tr.scale_estimate();
  };
  double fixed_err = 0, learned_err = 0, clamped_err = 0;
  track::TrackerOptions opt;
  const auto fixed = run(opt, fixed_err);
  const int fixed_lost = lost;
  CHECK(fixed.g == 1.0);
  CHECK(fixed.frames == 0);
  opt.energy.optimise_scale = true;
  opt.scale_learning_frames = 10;
  const auto learned = run(opt, learned_err);
  MESSAGE("learned g " << learned.g << " over " << learned.frames << " frames; joint error (second half) " << fixed_err
                       << " m with g = 1 (" << fixed_lost << " frames lost), " << learned_err << " m learned (" << lost
                       << " lost)");
  CHECK(lost == 0);
  CHECK(learned.g == doctest::Approx(0.9).epsilon(0.03));
  CHECK(learned.frames == 10);
  CHECK(learned_err < 0.8 * fixed_err);
  // the range of init clamps every frame's g
  opt.init.min_scale = 0.97;
  const auto clamped = run(opt, clamped_err);
  CHECK(clamped.g >= 0.97 - 1e-9);
  CHECK(clamped.g < 0.99);

  // a re-initialisation keeps the learned g instead of one skeleton's estimate
  opt.init.min_scale = 0.7;
  opt.init.estimate_scale = true;
  track::Tracker<body::Human10> tr(*sc.model, opt);
  Skeleton tall_guess = seq.frame(10).joints_cam;
  for (auto& p : tall_guess.positions) p = seq.frame(10).joints_cam.positions[0] + 1.15f * (p - seq.frame(10).joints_cam.positions[0]);
  REQUIRE(tr.initialise(tall_guess));
  CHECK(tr.scale() > 0.95);  // nothing learned yet: the skeleton's size
  tr.set_scale_estimate(learned);
  tr.reset();
  REQUIRE(tr.initialise(tall_guess));
  CHECK(tr.scale() == doctest::Approx(learned.g));
  CHECK(tr.scale_estimate().frames == learned.frames);
  // half of the body out of the image: those frames do not teach g
  const auto edge = body::placed(body::motions::stand(small, 4), 2.4, -1.45, 1.5708);
  const auto cut = sequence(edge, 3);
  const auto learned_at_edge = [&](bool whole_only) {
    track::TrackerOptions o = opt;
    o.scale_from_whole_body = whole_only;
    track::Tracker<body::Human10> t(*sc.model, o);
    Pose p = pose_in_camera(edge, 0);
    p.scale = 1.0;
    t.set_pose(p);
    for (std::size_t i = 0; i < cut.size(); ++i) (void)t.track(observe(cut.frame(i)));
    return t.scale_estimate();
  };
  const auto whole_only = learned_at_edge(true), any_frame = learned_at_edge(false);
  CHECK(whole_only.frames == 0);
  CHECK(whole_only.g == 1.0);
  CHECK(any_frame.frames > 0);
  CHECK_THROWS_AS(tr.set_scale_estimate({std::nan(""), 3}), ConfigError);
  CHECK_THROWS_AS(tr.set_scale_estimate({1.0, -1}), ConfigError);
}
