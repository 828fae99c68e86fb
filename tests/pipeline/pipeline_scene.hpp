#pragma once
// Rendered people for the pipeline tests: a Human10 body of scale g and
// width s doing a procedural motion somewhere in the living room, seen by
// the robot camera at the world origin, and a 2D laser scan of the same
// moment (the shins as circles, the room's walls as a rectangle).
#include <cmath>
#include <memory>

#include <hamon/body.hpp>
#include <hamon/detect/leg_detector.hpp>
#include <hamon/render.hpp>

namespace hamon::test {

struct Actor {
  std::shared_ptr<body::BodyRig<body::Human10>> rig;
  body::MotionBody mb;
};

inline const body::Human10& human10() {
  static const body::Human10 h;
  return h;
}

inline Actor make_actor(double g, double s) {
  auto rig = std::make_shared<body::BodyRig<body::Human10>>(human10(), body::RigOptions{float(s)});
  return {rig, body::MotionBody::of(*rig, g)};
}

inline render::Motion as_render(const Actor& a, body::Motion m) {
  auto rig = a.rig;
  return [rig, m](double t) { return body::pose_body(*rig, m(t)); };
}

inline render::SequenceOptions robot_view(int frames, double fps, std::uint64_t seed, double tilt = 0.2) {
  render::SequenceOptions so;
  so.frames = frames;
  so.fps = fps;
  so.seed = seed;
  so.camera.tilt_rad = tilt;
  return so;
}

// Ray from the origin along (c, s) against a circle: distance or infinity.
inline double ray_circle(double c, double s, const Eigen::Vector2d& centre, double r) {
  const double b = c * centre.x() + s * centre.y(), q = centre.squaredNorm() - r * r, disc = b * b - q;
  if (disc < 0) return INFINITY;
  const double t = b - std::sqrt(disc);
  return t > 0 ? t : INFINITY;
}

// A 360-degree scan from the world origin (laser frame = world frame) of
// shin circles (radius 6 cm) and the walls of the room [x0, x1] x [y0, y1].
inline detect::Scan2D laser_scan(const std::vector<Eigen::Vector2d>& shins, double t, Rng& rng, double x0 = -2.0,
                                 double x1 = 6.0, double y0 = -3.0, double y1 = 3.0) {
  detect::Scan2D sc;
  sc.stamp_s = t;
  sc.angle_min = -M_PI;
  sc.angle_increment = M_PI / 360;
  sc.range_min = 0.05;
  sc.range_max = 20;
  for (int i = 0; i < 720; ++i) {
    const double a = sc.angle_min + i * sc.angle_increment, c = std::cos(a), s = std::sin(a);
    double r = INFINITY;
    if (c > 1e-9) r = std::min(r, x1 / c);
    if (c < -1e-9) r = std::min(r, x0 / c);
    if (s > 1e-9) r = std::min(r, y1 / s);
    if (s < -1e-9) r = std::min(r, y0 / s);
    for (const auto& p : shins) r = std::min(r, ray_circle(c, s, p, 0.06));
    sc.ranges.push_back(float(r + rng.normal(0, 0.005)));
  }
  return sc;
}

// Shin centres (world x, y at 30 cm above the floor) of a rendered frame.
inline std::vector<Eigen::Vector2d> shins_of(const render::SyntheticFrame& f) {
  std::vector<Eigen::Vector2d> out;
  for (auto [knee, foot] : {std::pair{Joint::left_knee, Joint::left_foot}, std::pair{Joint::right_knee, Joint::right_foot}}) {
    const Eigen::Vector3d k = f.world_T_camera * f.joints_cam[knee].cast<double>();
    const Eigen::Vector3d a = f.world_T_camera * f.joints_cam[foot].cast<double>();
    const double w = std::clamp((0.3 - a.z()) / std::max(1e-3, k.z() - a.z()), 0.0, 1.0);
    out.push_back((a + w * (k - a)).head<2>());
  }
  return out;
}

// A small leg classifier trained on synthetic scans: clusters within 8 cm of
// a shin are legs, the walls' clusters are not.
inline detect::LegClassifier synthetic_leg_classifier(std::uint64_t seed = 5) {
  Rng rng(seed);
  std::vector<detect::LegFeatureRow> rows;
  std::vector<std::uint8_t> labels;
  for (int k = 0; k < 60; ++k) {
    const Eigen::Vector2d c(rng.uniform(1.0, 5.0), rng.uniform(-2.0, 2.0));
    const double a = rng.uniform(0, 2 * M_PI), sep = rng.uniform(0.12, 0.4);
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    const std::vector<Eigen::Vector2d> shins = {c + 0.5 * sep * d, c - 0.5 * sep * d};
    // rooms of different sizes so that wall clusters vary
    const auto sc = laser_scan(shins, k * 0.1, rng, rng.uniform(-3, -1), rng.uniform(5.5, 7), rng.uniform(-4, -2.5), rng.uniform(2.5, 4));
    const auto clusters = detect::segment_scan(sc);
    const auto features = detect::leg_features(clusters);
    for (std::size_t k = 0; k < clusters.size(); ++k) {
      bool leg = false;
      for (const auto& s : shins) leg = leg || (clusters[k].centroid() - s).norm() < 0.08;
      rows.push_back(features[k]);
      labels.push_back(leg ? 1 : 0);
    }
  }
  auto opt = detect::LegClassifier::default_options();
  opt.num_trees = 8;
  opt.max_depth = 10;
  return detect::LegClassifier::train(rows, labels, opt);
}

// Mask accuracy of the seed (8.3): |overlap| / max(|gt|, |found|).
inline double mask_accuracy(const Mask& gt, const Mask& found) {
  std::size_t o = 0, g = 0, r = 0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    o += gt.pixels()[i] && found.pixels()[i];
    g += gt.pixels()[i] != 0;
    r += found.pixels()[i] != 0;
  }
  return std::max(g, r) ? double(o) / double(std::max(g, r)) : 0.0;
}

}  // namespace hamon::test
