#pragma once
/// \file
/// Large articulated objects (seed 7 and 8.7.2): a cupboard or fridge as a box
/// body with hinged doors, registered to the scene from its map pose, and the
/// state of each door (open with its angle, closed, or occluded) from the
/// observed points. Self-contained (Eigen only): a point-to-box Gauss-Newton
/// registration and, per door, a 1-D search over the hinge angle refined by
/// Gauss-Newton on point-to-door-plane distances. The generic kinematics / SDF
/// / BFGS modules could replace both later; this model has one joint per door.
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "hamon/core/assert.hpp"
#include "hamon/core/error.hpp"

namespace hamon::monitor {

/// A door hinged on the body (all vectors in the body frame, metres).
struct HingedDoor {
  std::string name = "door";
  Eigen::Vector3d hinge_origin = Eigen::Vector3d::Zero();  ///< lower end of the hinge axis
  Eigen::Vector3d hinge_axis = Eigen::Vector3d::UnitZ();   ///< unit; the door opens by a positive rotation about it
  Eigen::Vector3d closed_dir = Eigen::Vector3d::UnitX();   ///< unit, from the hinge across the closed door
  double width_m = 0.5;                                    ///< hinge to free edge
  double height_m = 1.0;                                   ///< along the hinge axis
  double thickness_m = 0.02;  ///< the door slab spans [0, thickness] along normal(angle); either face may be seen
  double max_angle_deg = 110;                              ///< fully open

  void validate(const std::string& where = "HingedDoor") const {
    if (!(thickness_m >= 0)) throw ConfigError(where + ".thickness_m", ">= 0 (metres)");
    if (!(width_m > 0) || !(height_m > 0)) throw ConfigError(where + ".width_m/height_m", "sizes > 0 (metres)");
    if (!(max_angle_deg > 0 && max_angle_deg <= 180)) throw ConfigError(where + ".max_angle_deg", "in (0, 180]");
    if (std::abs(hinge_axis.norm() - 1) > 1e-6 || std::abs(closed_dir.norm() - 1) > 1e-6 ||
        std::abs(hinge_axis.dot(closed_dir)) > 1e-6)
      throw ConfigError(where + ".hinge_axis/closed_dir", "orthogonal unit vectors");
  }
  /// Unit normal of the door plane at hinge angle `angle_rad`.
  [[nodiscard]] Eigen::Vector3d normal(double angle_rad) const {
    return Eigen::AngleAxisd(angle_rad, hinge_axis) * closed_dir.cross(hinge_axis);
  }
  /// In-plane direction from the hinge to the free edge at `angle_rad`.
  [[nodiscard]] Eigen::Vector3d across(double angle_rad) const {
    return Eigen::AngleAxisd(angle_rad, hinge_axis) * closed_dir;
  }
};

/// A box body (from its origin corner to `size_m` along the body axes) with doors.
struct ArticulatedObject {
  std::string name = "cupboard";
  Eigen::Vector3d size_m = Eigen::Vector3d(0.8, 0.5, 1.8);
  std::vector<HingedDoor> doors;

  void validate() const {
    if (!(size_m.array() > 0).all()) throw ConfigError("ArticulatedObject::size_m", "a box with sizes > 0 (metres)");
    for (std::size_t i = 0; i < doors.size(); ++i) doors[i].validate("ArticulatedObject::doors[" + std::to_string(i) + "]");
  }
};

/// Options of register_articulated() and estimate_doors().
struct ArticulatedOptions {
  double register_band_m = 0.06;   ///< points within this of the body surface drive the registration
  int register_iterations = 10;    ///< Gauss-Newton iterations of the body pose
  double door_band_m = 0.025;      ///< a point supports a door angle within this of the door plane
  double angle_step_deg = 2.0;     ///< coarse hinge-angle search step
  double hinge_skip = 0.2;         ///< fraction of the width next to the hinge ignored (every angle passes there)
  int min_points = 40;             ///< fewer supporting points: the door is occluded
  double open_threshold_deg = 8;   ///< refined angles above this are "open"
  int refine_iterations = 6;       ///< Gauss-Newton iterations of the hinge angle

  void validate() const {
    if (!(register_band_m > 0)) throw ConfigError("ArticulatedOptions::register_band_m", "> 0 (metres)");
    if (register_iterations < 0) throw ConfigError("ArticulatedOptions::register_iterations", ">= 0");
    if (!(door_band_m > 0)) throw ConfigError("ArticulatedOptions::door_band_m", "> 0 (metres)");
    if (!(angle_step_deg > 0 && angle_step_deg <= 30)) throw ConfigError("ArticulatedOptions::angle_step_deg", "in (0, 30]");
    if (!(hinge_skip >= 0 && hinge_skip < 0.9)) throw ConfigError("ArticulatedOptions::hinge_skip", "in [0, 0.9)");
    if (min_points < 1) throw ConfigError("ArticulatedOptions::min_points", ">= 1");
    if (!(open_threshold_deg >= 0)) throw ConfigError("ArticulatedOptions::open_threshold_deg", ">= 0");
    if (refine_iterations < 0) throw ConfigError("ArticulatedOptions::refine_iterations", ">= 0");
  }
};

enum class DoorState { closed, open, occluded };

inline const char* to_string(DoorState s) {
  switch (s) {
    case DoorState::closed: return "closed";
    case DoorState::open: return "open";
    case DoorState::occluded: return "occluded";
  }
  return "?";
}

/// The state of one door.
struct DoorEstimate {
  DoorState state = DoorState::occluded;
  double angle_deg = 0;    ///< refined hinge angle (0 = closed); meaningless when occluded
  int support_points = 0;  ///< points on the door plane at that angle
  double rms_m = 0;        ///< RMS point-to-plane distance of the support
};

/// Result of register_articulated().
struct Registration {
  Eigen::Isometry3d cloud_T_body = Eigen::Isometry3d::Identity();
  int used_points = 0;  ///< points within the band at the last iteration
  double rms_m = 0;
};

namespace detail {
/// Closest point on the surface of the box [0, size] and the outward face normal.
inline void closest_on_box(const Eigen::Vector3d& q, const Eigen::Vector3d& size, Eigen::Vector3d& c, Eigen::Vector3d& n) {
  c = q.cwiseMax(Eigen::Vector3d::Zero()).cwiseMin(size);
  if ((c - q).squaredNorm() > 0) {  // outside: the clamped point; normal along the largest offset
    Eigen::Index a;
    (q - c).cwiseAbs().maxCoeff(&a);
    n = Eigen::Vector3d::Unit(a) * (q[a] > c[a] ? 1.0 : -1.0);
    return;
  }
  // inside: the nearest face
  double best = 1e300;
  for (int a = 0; a < 3; ++a) {
    if (q[a] < best) best = q[a], n = -Eigen::Vector3d::Unit(a), c = q, c[a] = 0;
    if (size[a] - q[a] < best) best = size[a] - q[a], n = Eigen::Vector3d::Unit(a), c = q, c[a] = size[a];
  }
}
}  // namespace detail

/// Refines the body pose from its map pose `cloud_T_body_init` (the map pose
/// expressed in the cloud frame) by point-to-plane Gauss-Newton of the points
/// near the box surface (3xN, metres; NaN columns are skipped).
template <class Derived>
Registration register_articulated(const ArticulatedObject& obj, const Eigen::Isometry3d& cloud_T_body_init,
                                  const Eigen::DenseBase<Derived>& points, const ArticulatedOptions& opt = {}) {
  obj.validate();
  opt.validate();
  Registration out;
  out.cloud_T_body = cloud_T_body_init;
  for (int it = 0; it < opt.register_iterations; ++it) {
    // The band shrinks (down to a third) so that the floor, open doors and
    // the inner walls near the box surface stop pulling once the pose is close.
    const double band = opt.register_band_m * std::max(1.0 / 3.0, std::pow(0.7, it));
    const Eigen::Isometry3d body_T_cloud = out.cloud_T_body.inverse();
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    double sse = 0;
    int used = 0;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      const Eigen::Vector3d p = points.derived().col(i).template cast<double>();
      if (!p.allFinite()) continue;
      const Eigen::Vector3d q = body_T_cloud * p;
      Eigen::Vector3d c, n;
      detail::closest_on_box(q, obj.size_m, c, n);
      const double r = n.dot(q - c);
      if (std::abs(r) > band || (q - c).norm() > band) continue;
      if (n.z() < -0.5) continue;  // the bottom face stands on the floor: floor points are no evidence
      // q' = q + w x q + t moves the points into the box frame; dr/d[w,t] = [q x n, n]
      Eigen::Matrix<double, 6, 1> J;
      J << q.cross(n), n;
      H += J * J.transpose();
      g += J * r;
      sse += r * r;
      ++used;
    }
    out.used_points = used;
    out.rms_m = used ? std::sqrt(sse / used) : 0;
    if (used < 6) break;
    const Eigen::Matrix<double, 6, 1> d = -(H + 1e-6 * Eigen::Matrix<double, 6, 6>::Identity()).ldlt().solve(g);
    Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
    const double angle = d.head<3>().norm();
    if (angle > 0) delta.linear() = Eigen::AngleAxisd(angle, d.head<3>() / angle).toRotationMatrix();
    delta.translation() = d.tail<3>();
    // body_T_cloud <- delta * body_T_cloud
    out.cloud_T_body = (delta * body_T_cloud).inverse();
    if (d.norm() < 1e-6) break;
  }
  return out;
}

/// The state of every door of `obj`, posed at `cloud_T_body`, from the
/// observed points (3xN, metres, cloud frame; NaN columns are skipped).
template <class Derived>
std::vector<DoorEstimate> estimate_doors(const ArticulatedObject& obj, const Eigen::Isometry3d& cloud_T_body,
                                         const Eigen::DenseBase<Derived>& points, const ArticulatedOptions& opt = {}) {
  obj.validate();
  opt.validate();
  const Eigen::Isometry3d body_T_cloud = cloud_T_body.inverse();
  std::vector<DoorEstimate> out;
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  for (const HingedDoor& door : obj.doors) {
    // Points near the door's swept volume, relative to the hinge, in the body
    // frame; `far` also keeps the points behind it, for the free-space test.
    std::vector<Eigen::Vector3d> q, far;
    const double reach = door.width_m + opt.door_band_m;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      const Eigen::Vector3d p = points.derived().col(i).template cast<double>();
      if (!p.allFinite()) continue;
      const Eigen::Vector3d r = body_T_cloud * p - door.hinge_origin;
      const double t = r.dot(door.hinge_axis);
      if (t < -opt.door_band_m || t > door.height_m + opt.door_band_m) continue;
      const double radial = (r - t * door.hinge_axis).norm();
      if (radial <= reach) q.push_back(r);
      if (radial <= 3 * door.width_m) far.push_back(r);
    }
    // The camera (cloud origin) relative to the hinge, in the body frame.
    const Eigen::Vector3d cam = body_T_cloud.translation() - door.hinge_origin;
    // Distance of a point to the door slab: its outer (0) or inner (thickness) face.
    const double th = door.thickness_m;
    auto slab = [th](double x) { return x < 0.5 * th ? x : x - th; };
    // Points seen through the door at angle `a` (their ray crosses the door
    // rectangle well before reaching them) rule that angle out: an open door
    // shows the inside of the body through the closed door's plane.
    auto violations = [&](double a) {
      const Eigen::Vector3d n = door.normal(a), u = door.across(a);
      const double nc = n.dot(cam);
      int v = 0;
      for (const auto& x : far) {
        const double nx = n.dot(x);
        if ((nc > 0) == (nx > 0) || std::abs(nx) < 2 * opt.door_band_m + th) continue;  // same side, or on the door
        const double lambda = nc / (nc - nx);
        const Eigen::Vector3d hit = cam + lambda * (x - cam);
        const double s = u.dot(hit), t = door.hinge_axis.dot(hit);
        v += s > opt.hinge_skip * door.width_m && s < door.width_m && t > 0 && t < door.height_m;
      }
      return v;
    };
    auto support = [&](double a, std::vector<int>* idx) {
      const Eigen::Vector3d n = door.normal(a), u = door.across(a);
      double score = 0;
      for (std::size_t i = 0; i < q.size(); ++i) {
        const double d = slab(n.dot(q[i])), s = u.dot(q[i]);
        if (std::abs(d) >= opt.door_band_m || s < opt.hinge_skip * door.width_m || s > reach) continue;
        score += 1.0 - (d / opt.door_band_m) * (d / opt.door_band_m);  // soft count: prefers the centred angle
        if (idx) idx->push_back(int(i));
      }
      return score;
    };
    double best_a = 0, best_s = -std::numeric_limits<double>::infinity();
    for (double a = 0; a <= door.max_angle_deg * kDeg + 1e-9; a += opt.angle_step_deg * kDeg) {
      const double s = support(a, nullptr) - violations(a);
      if (s > best_s) best_s = s, best_a = a;
    }
    DoorEstimate e;
    std::vector<int> idx;
    support(best_a, &idx);
    // Gauss-Newton on sum (n(a) . q)^2 over the support of the coarse angle.
    double a = best_a;
    for (int it = 0; it < opt.refine_iterations && !idx.empty(); ++it) {
      const Eigen::Vector3d n = door.normal(a), dn = door.hinge_axis.cross(n);
      double h = 0, g = 0;
      for (int i : idx) {
        const double r = slab(n.dot(q[std::size_t(i)])), j = dn.dot(q[std::size_t(i)]);
        h += j * j;
        g += j * r;
      }
      if (h <= 0) break;
      const double step = std::clamp(-g / h, -opt.angle_step_deg * kDeg, opt.angle_step_deg * kDeg);
      a = std::clamp(a + step, 0.0, door.max_angle_deg * kDeg);
      if (std::abs(step) < 1e-5) break;
    }
    idx.clear();
    support(a, &idx);
    double sse = 0;
    for (int i : idx) sse += std::pow(slab(door.normal(a).dot(q[std::size_t(i)])), 2);
    e.support_points = int(idx.size());
    e.rms_m = idx.empty() ? 0 : std::sqrt(sse / double(idx.size()));
    e.angle_deg = a / kDeg;
    e.state = e.support_points < opt.min_points ? DoorState::occluded
              : e.angle_deg > opt.open_threshold_deg ? DoorState::open
                                                     : DoorState::closed;
    out.push_back(e);
  }
  return out;
}

}  // namespace hamon::monitor
