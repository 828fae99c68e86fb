#pragma once
/// \file
/// A tiny ray caster of boxes, cylinders and rectangles into organised point
/// clouds with per-pixel primitive labels, for tests and evaluation of the
/// monitoring pipeline (seed 7) on known geometry. It is no renderer of
/// people: a person or a hand is a primitive whose label is the human mask.
/// World frame: z up; camera frame: x right, y down, z forward (metres).
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <vector>

#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/core/random.hpp"

namespace hamon::monitor {

/// One solid: a box [-size/2, size/2], a z-axis cylinder (radius size.x, from
/// z = 0 to size.z) or a rectangle in its local z = 0 plane (size.x by size.y).
struct Primitive {
  enum class Kind { box, cylinder, rectangle };
  Kind kind = Kind::box;
  Eigen::Isometry3d world_T_local = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size_m = Eigen::Vector3d::Ones();
  int label = 0;  ///< written to the label image; >= 0
  Rgb8 color{200, 200, 200};

  static Primitive box(const Eigen::Vector3d& center, const Eigen::Vector3d& size, int label, Rgb8 c = {200, 200, 200},
                       double yaw_rad = 0) {
    Primitive p;
    p.world_T_local.translation() = center;
    p.world_T_local.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.size_m = size;
    p.label = label;
    p.color = c;
    return p;
  }
  static Primitive cylinder(const Eigen::Vector3d& base_center, double radius, double height, int label,
                            Rgb8 c = {200, 200, 200}) {
    Primitive p;
    p.kind = Kind::cylinder;
    p.world_T_local.translation() = base_center;
    p.size_m = {radius, radius, height};
    p.label = label;
    p.color = c;
    return p;
  }
};

/// A camera looking from `eye` at `target` (world, z up).
inline Eigen::Isometry3d camera_look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d world_T_camera = Eigen::Isometry3d::Identity();
  world_T_camera.linear().col(0) = x;
  world_T_camera.linear().col(1) = y;
  world_T_camera.linear().col(2) = z;
  world_T_camera.translation() = eye;
  return world_T_camera;
}

/// An organised cloud: point (u, v) is column v * width + u of `points`
/// (camera frame, NaN where no surface was hit), with labels and colours.
struct PrimitiveFrame {
  int width = 0, height = 0;
  Eigen::Matrix<float, 3, Eigen::Dynamic> points;
  Image<std::int32_t> labels;  ///< primitive label, -1 where nothing was hit
  ColorImage rgb;

  /// Pixels whose label is `label` (e.g. the person's) as a Mask.
  [[nodiscard]] Mask mask_of(int label) const {
    Mask m(width, height, 0);
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) m(u, v) = labels(u, v) == label ? 255 : 0;
    return m;
  }
};

namespace detail {
/// Ray (o + t d, local frame) against a primitive; returns t of the nearest hit > 0.
inline double intersect(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  switch (p.kind) {
    case Primitive::Kind::box: {
      const Eigen::Vector3d h = 0.5 * p.size_m;
      double t0 = -inf, t1 = inf;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12) {
          if (o[a] < -h[a] || o[a] > h[a]) return inf;
          continue;
        }
        double ta = (-h[a] - o[a]) / d[a], tb = (h[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (t0 > t1 || t1 <= 0) return inf;
      return t0 > 0 ? t0 : inf;  // a camera inside a box sees nothing of it
    }
    case Primitive::Kind::cylinder: {
      const double r = p.size_m.x(), hz = p.size_m.z();
      double best = inf;
      const double a = d.x() * d.x() + d.y() * d.y();
      if (a > 1e-12) {
        const double b = 2 * (o.x() * d.x() + o.y() * d.y()), c = o.x() * o.x() + o.y() * o.y() - r * r;
        const double disc = b * b - 4 * a * c;
        if (disc >= 0) {
          const double t = (-b - std::sqrt(disc)) / (2 * a);
          const double z = o.z() + t * d.z();
          if (t > 0 && z >= 0 && z <= hz) best = t;
        }
      }
      for (double zc : {0.0, hz}) {  // caps
        if (std::abs(d.z()) < 1e-12) continue;
        const double t = (zc - o.z()) / d.z();
        const Eigen::Vector3d q = o + t * d;
        if (t > 0 && q.x() * q.x() + q.y() * q.y() <= r * r) best = std::min(best, t);
      }
      return best;
    }
    case Primitive::Kind::rectangle: {
      if (std::abs(d.z()) < 1e-12) return inf;
      const double t = -o.z() / d.z();
      const Eigen::Vector3d q = o + t * d;
      return t > 0 && std::abs(q.x()) <= 0.5 * p.size_m.x() && std::abs(q.y()) <= 0.5 * p.size_m.y() ? t : inf;
    }
  }
  return inf;
}
}  // namespace detail

/// Casts one ray per pixel of `K` from the camera at `world_T_camera` into
/// `scene`; depth noise is Gaussian with sigma `noise_a_m + noise_b * z^2`
/// (a Kinect-like model) drawn from `seed`.
inline PrimitiveFrame render_primitives(const std::vector<Primitive>& scene, const Intrinsics& K,
                                        const Eigen::Isometry3d& world_T_camera, double noise_a_m = 0.0,
                                        double noise_b = 0.0, std::uint64_t seed = 1) {
  PrimitiveFrame f;
  f.width = K.width;
  f.height = K.height;
  f.points.setConstant(3, Eigen::Index(K.width) * K.height, std::numeric_limits<float>::quiet_NaN());
  f.labels = Image<std::int32_t>(K.width, K.height, -1);
  f.rgb = ColorImage(K.width, K.height, Rgb8{0, 0, 0});
  std::vector<Eigen::Isometry3d> local_T_camera;
  for (const auto& p : scene) local_T_camera.push_back(p.world_T_local.inverse() * world_T_camera);
  Rng rng(seed);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d dc((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);  // z = 1: t is the depth
      double best = std::numeric_limits<double>::infinity();
      int hit = -1;
      for (std::size_t i = 0; i < scene.size(); ++i) {
        const auto& T = local_T_camera[i];
        const double t = detail::intersect(scene[i], T.translation(), T.linear() * dc);
        if (t < best) best = t, hit = int(i);
      }
      if (hit < 0) continue;
      double z = best;
      if (noise_a_m > 0 || noise_b > 0) z += rng.normal(0, noise_a_m + noise_b * z * z);
      const auto col = Eigen::Index(v) * K.width + u;
      f.points.col(col) = (dc * z).cast<float>();
      f.labels(u, v) = scene[std::size_t(hit)].label;
      f.rgb(u, v) = scene[std::size_t(hit)].color;
    }
  return f;
}

}  // namespace hamon::monitor
