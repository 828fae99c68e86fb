#pragma once
/// \file
/// Procedural motions for the seed's use cases (RAMCIP: a person walking in,
/// sitting, drinking, reaching, bending, falling; leg crossing for the
/// tracker's leg-collision term of 5.3.1.3). Every motion starts at the floor
/// origin facing +y and returns poses with the soles (or the lying body) on
/// z = 0; place it with `placed()` and chain with `MotionSequence`.
/// Authoring is by world bone directions (LimbAim) and two-bone IK; all
/// motions are deterministic functions of time.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "hamon/body/motion.hpp"

namespace hamon::body::motions {

namespace detail {
using V = Eigen::Vector3d;
using Q = Eigen::Quaterniond;
inline constexpr double pi = std::numbers::pi;
inline V dir(double x, double y, double z) { return V(x, y, z).normalized(); }
inline Q rx(double a) { return Q(Eigen::AngleAxisd(a, V::UnitX())); }
inline Q rz(double a) { return Q(Eigen::AngleAxisd(a, V::UnitZ())); }
inline double smooth(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3 - 2 * u);
}
/// Normalised lerp of directions.
inline V mix(const V& a, const V& b, double w) {
  const V m = (1 - w) * a + w * b;
  return m.norm() > 1e-9 ? V(m.normalized()) : b;
}
/// Ramp 0 -> 1 over `rise` seconds, hold, back to 0 over the last `rise` seconds.
inline double envelope(double t, double duration, double rise) {
  return smooth(t / rise) * smooth((duration - t) / rise);
}
inline double side_x(int s) { return s == 0 ? -1.0 : 1.0; }  // left is -x

/// Relaxed standing: arms hanging slightly away from the body, elbows a little bent.
inline LimbAim standing() {
  LimbAim a;
  for (int s = 0; s < 2; ++s) {
    const double x = side_x(s);
    a.upper_arm[std::size_t(s)] = dir(0.14 * x, 0.0, -1);
    a.forearm[std::size_t(s)] = dir(0.10 * x, 0.16, -1);
    a.thigh[std::size_t(s)] = dir(0.02 * x, 0, -1);
    a.shin[std::size_t(s)] = dir(0.02 * x, -0.01, -1);
  }
  return a;
}
/// Seated (u = 1) or standing (u = 0) and everything between.
inline LimbAim sitting(double u) {
  LimbAim a = standing();
  const double hip = u * pi / 2, shin = 0.35 * std::sin(pi * u);
  const double lean = 0.55 * std::sin(pi * u) + 0.05 * u;
  a.torso = rx(-lean);
  for (int s = 0; s < 2; ++s) {
    const double x = side_x(s);
    a.thigh[std::size_t(s)] = dir(0.06 * x, std::sin(hip), -std::cos(hip));
    a.shin[std::size_t(s)] = dir(0.03 * x, std::sin(shin), -std::cos(shin));
    a.upper_arm[std::size_t(s)] = mix(a.upper_arm[std::size_t(s)], dir(0.12 * x, 0.3, -1), u);
    a.forearm[std::size_t(s)] = mix(a.forearm[std::size_t(s)], dir(0.0, 1, -0.45), u);
  }
  return a;
}
/// The pose of an aim with the feet planted at the origin and the body on the floor.
inline HumanPose finish(const MotionBody& mb, const LimbAim& a, const Eigen::Vector2d& feet = Eigen::Vector2d::Zero()) {
  HumanPose p = pose_from_aim(a, V(0, 0, 1), mb.scale);
  p = plant(mb, p, feet);
  return ground(mb, p);
}
/// A LimbAim with every direction (and the torso) turned by R.
inline LimbAim rotated(LimbAim a, const Q& R) {
  a.torso = R * a.torso;
  a.head = R * a.head;
  for (std::size_t s = 0; s < 2; ++s) {
    a.upper_arm[s] = R * a.upper_arm[s];
    a.forearm[s] = R * a.forearm[s];
    a.thigh[s] = R * a.thigh[s];
    a.shin[s] = R * a.shin[s];
    if (a.foot[s].norm() > 0) a.foot[s] = R * a.foot[s];  // zero: follows the torso
  }
  return a;
}
/// Right arm directions placing the palm at `target` (world), elbow towards `pole`.
inline void reach(const MotionBody& mb, LimbAim& a, int side, const V& target, const V& pole) {
  const HumanPose p = pose_from_aim(a, V(0, 0, 1), mb.scale);
  const auto fk = mb.tree.forward(p);
  const std::size_t ua = side == 0 ? 2 : 4;
  const V shoulder = fk.origin[ua];
  const double la = mb.scale * mb.tree.offsets()[ua + 1].norm();
  const double lb = mb.scale * mb.joint_local[index(side == 0 ? Joint::left_hand : Joint::right_hand)].norm();
  // target given relative to the pose with root at (0, 0, 1)
  const auto [u, f] = two_bone_ik(shoulder, target, la, lb, pole);
  a.upper_arm[std::size_t(side)] = u;
  a.forearm[std::size_t(side)] = f;
}
}  // namespace detail

/// Quiet standing with breathing sway (duration in seconds).
[[nodiscard]] inline Motion stand(const MotionBody& mb, double duration = 5) {
  using namespace detail;
  return {duration, [mb](double t) {
            LimbAim a = standing();
            a.torso = rz(0.02 * std::sin(2 * pi * t / 7)) * rx(0.015 * std::sin(2 * pi * t / 4));
            a.head = dir(0.02 * std::sin(2 * pi * t / 5), 0.02, 1);
            return finish(mb, a);
          }};
}

/// Walking straight ahead (+y) at `speed` m/s: sinusoidal hip swing, knee
/// flexion in swing, counter-swinging arms, torso counter-rotation.
[[nodiscard]] inline Motion walk(const MotionBody& mb, double duration = 6, double speed = 1.1) {
  using namespace detail;
  if (!(speed > 0 && speed < 3)) throw ConfigError("motions::walk speed", "m/s in (0, 3)");
  const double fc = 0.9 * std::sqrt(speed / 1.1);  // gait cycles per second
  const double amp = std::min(0.5, 0.36 * speed / 1.1);
  return {duration, [mb, fc, amp, speed](double t) {
            const double phi = 2 * pi * fc * t;
            LimbAim a = standing();
            a.torso = rz(0.07 * std::sin(phi)) * rx(-0.04);
            for (int s = 0; s < 2; ++s) {
              const double ph = phi + (s == 0 ? 0 : pi), x = side_x(s);
              const double hip = amp * std::sin(ph);
              const double knee = 0.08 + 1.0 * std::pow(std::max(0.0, std::cos(ph - 0.3)), 2);
              a.thigh[std::size_t(s)] = dir(0.02 * x, std::sin(hip), -std::cos(hip));
              a.shin[std::size_t(s)] = dir(0.02 * x, std::sin(hip - knee), -std::cos(hip - knee));
              const double arm = -0.6 * amp * std::sin(ph);
              a.upper_arm[std::size_t(s)] = dir(0.12 * x, std::sin(arm), -std::cos(arm));
              a.forearm[std::size_t(s)] = dir(0.08 * x, std::sin(arm + 0.35), -std::cos(arm + 0.35));
            }
            HumanPose p = pose_from_aim(a, V(0, speed * t, 1), mb.scale);
            return ground(mb, p);
          }};
}

/// Turning on the spot by `angle` radians (default: about-turn) with small steps.
[[nodiscard]] inline Motion turn_around(const MotionBody& mb, double duration = 2, double angle = detail::pi) {
  using namespace detail;
  return {duration, [mb, duration, angle](double t) {
            const double u = t / duration, yaw = angle * smooth(u);
            LimbAim a = standing();
            for (int s = 0; s < 2; ++s) {
              const double lift = 0.3 * std::max(0.0, std::sin(2 * pi * (1.5 * u) + (s == 0 ? 0 : pi))) * std::sin(pi * u);
              a.thigh[std::size_t(s)] = dir(0.02 * side_x(s), std::sin(lift), -std::cos(lift));
              a.shin[std::size_t(s)] = dir(0.02 * side_x(s), std::sin(-lift), -std::cos(lift));
            }
            return finish(mb, rotated(a, rz(yaw)));
          }};
}

/// Sitting down onto a seat behind the person (feet stay in place).
[[nodiscard]] inline Motion sit_down(const MotionBody& mb, double duration = 2.5) {
  using namespace detail;
  return {duration, [mb, duration](double t) { return finish(mb, sitting(smooth(t / duration))); }};
}
/// Standing up from a seat (the reverse of sit_down).
[[nodiscard]] inline Motion stand_up(const MotionBody& mb, double duration = 2.5) {
  using namespace detail;
  return {duration, [mb, duration](double t) { return finish(mb, sitting(1 - smooth(t / duration))); }};
}
/// Height (metres) of the seat top for the seated pose: 9 cm (times g) below the hip joints.
[[nodiscard]] inline double seat_height(const MotionBody& mb) {
  const auto j = mb.joints(detail::finish(mb, detail::sitting(1)));
  return 0.5 * (j[index(Joint::left_hip)].z() + j[index(Joint::right_hip)].z()) - 0.09 * mb.scale;
}
/// Sitting still: looking around, shifting the arms, breathing.
[[nodiscard]] inline Motion sit_idle(const MotionBody& mb, double duration = 6) {
  using namespace detail;
  return {duration, [mb](double t) {
            LimbAim a = sitting(1);
            a.torso = rz(0.05 * std::sin(2 * pi * t / 9)) * a.torso * rx(0.02 * std::sin(2 * pi * t / 4));
            a.head = a.torso * dir(0.35 * std::sin(2 * pi * t / 6), 0.05, 1);
            a.forearm[1] = mix(a.forearm[1], dir(-0.5, 0.8, -0.2), 0.5 + 0.5 * std::sin(2 * pi * t / 7));
            return finish(mb, a);
          }};
}

/// Waving with the right hand, raised over the shoulder, standing or seated.
[[nodiscard]] inline Motion wave(const MotionBody& mb, double duration = 4, bool seated = false) {
  using namespace detail;
  return {duration, [mb, duration, seated](double t) {
            LimbAim a = seated ? sitting(1) : standing();
            const double r = envelope(t, duration, 0.7), b = 0.45 * std::sin(2 * pi * 1.6 * t);
            a.upper_arm[1] = mix(a.upper_arm[1], dir(0.75, 0.2, 0.6), r);
            a.forearm[1] = mix(a.forearm[1], dir(std::sin(b), 0.15, std::cos(b)), r);
            a.head = mix(a.head, dir(0.1, 0.1, 1), r);
            return finish(mb, a);
          }};
}

/// Drinking: the right hand brings a cup to the mouth, holds, and lowers it.
[[nodiscard]] inline Motion drink(const MotionBody& mb, double duration = 5, bool seated = false) {
  using namespace detail;
  return {duration, [mb, duration, seated](double t) {
            LimbAim a = seated ? sitting(1) : standing();
            const double r = envelope(t, duration, 1.2);
            // joints with the arms at rest, root at (0, 0, 1) as in detail::reach
            const HumanPose p0 = pose_from_aim(a, V(0, 0, 1), mb.scale);
            const auto j = mb.joints(p0);
            const V fwd = a.torso * V::UnitY(), up = a.torso * V::UnitZ();
            const V mouth = j[index(Joint::head)] + mb.scale * (0.10 * fwd - 0.06 * up + 0.02 * (a.torso * V::UnitX()));
            const V target = (1 - r) * j[index(Joint::right_hand)] + r * mouth;
            reach(mb, a, 1, target, a.torso * dir(1, -0.2, -1));
            a.head = a.torso * dir(0, -0.12 * r, 1);
            return finish(mb, a);
          }};
}

/// Reaching forward with the right hand (e.g. for an object on a shelf or table).
[[nodiscard]] inline Motion reach_forward(const MotionBody& mb, double duration = 4, double height = 1.1) {
  using namespace detail;
  return {duration, [mb, duration, height](double t) {
            LimbAim a = standing();
            const double r = envelope(t, duration, 1.0);
            a.torso = rx(-0.25 * r);
            const HumanPose p0 = finish(mb, a);
            // target in the frame of the pose with root at (0, 0, 1)
            const auto fk = mb.tree.forward(p0);
            const double dz = 1 - p0.translation.z();
            const V shoulder = fk.origin[4] + V(0, 0, dz) - V(p0.translation.x(), p0.translation.y(), 0);
            const double arm = mb.scale * (mb.tree.offsets()[5].norm() + mb.joint_local[index(Joint::right_hand)].norm());
            const V far(shoulder.x(), shoulder.y() + 0.97 * arm, height * mb.scale + dz);
            const V rest = shoulder + arm * V(0.1, 0.1, -1).normalized();
            reach(mb, a, 1, (1 - r) * rest + r * far, dir(1, 0, -1));
            return finish(mb, a);
          }};
}

/// Bending forward from the hips (to pick something up), knees slightly bent.
[[nodiscard]] inline Motion bend(const MotionBody& mb, double duration = 4, double depth_rad = 1.2) {
  using namespace detail;
  return {duration, [mb, duration, depth_rad](double t) {
            LimbAim a = standing();
            const double r = envelope(t, duration, 1.2);
            a.torso = rx(-depth_rad * r);
            a.head = a.torso * dir(0, 0.3 * r, 1);
            for (int s = 0; s < 2; ++s) {
              const double x = side_x(s);
              a.thigh[std::size_t(s)] = dir(0.02 * x, 0.2 * r, -1);
              a.shin[std::size_t(s)] = dir(0.02 * x, -0.12 * r, -1);
              a.upper_arm[std::size_t(s)] = mix(a.upper_arm[std::size_t(s)], dir(0.1 * x, 0.15, -1), r);
              a.forearm[std::size_t(s)] = mix(a.forearm[std::size_t(s)], dir(0.05 * x, 0.2, -1), r);
            }
            HumanPose p = finish(mb, a);
            p.translation.y() -= 0.15 * mb.scale * r;  // hips go back to keep the balance
            return p;
          }};
}

/// Falling to the floor (forwards, or backwards) after `onset` seconds of
/// standing, toppling about the feet in `fall_s` seconds with the knees
/// buckling and the arms bracing, then lying still (breathing).
[[nodiscard]] inline Motion fall_and_lie(const MotionBody& mb, double duration = 5, bool backwards = false,
                                         double onset = 0.5, double fall_s = 1.0) {
  using namespace detail;
  return {duration, [mb, backwards, onset, fall_s](double t) {
            const double s = std::clamp((t - onset) / fall_s, 0.0, 1.0);
            const double theta = 0.5 * pi * s * s, sign = backwards ? 1.0 : -1.0;
            LimbAim local = standing();
            const double buckle = 0.7 * std::sin(pi * s);
            for (int k = 0; k < 2; ++k) {
              const double x = side_x(k);
              local.thigh[std::size_t(k)] = dir(0.03 * x, 0.5 * buckle, -1);
              local.shin[std::size_t(k)] = dir(0.03 * x, -0.5 * buckle, -1);
              // brace with the arms while falling, then lie with them flat on the floor
              const V brace = backwards ? dir(0.5 * x, -0.5, -0.7) : dir(0.35 * x, 0.9, 0.3);
              const V flat = backwards ? dir(0.25 * x, 0.0, -1) : dir(0.45 * x, 0.0, 0.9);
              const double b1 = smooth(s / 0.6), b2 = smooth((s - 0.6) / 0.4);
              local.upper_arm[std::size_t(k)] = mix(mix(local.upper_arm[std::size_t(k)], brace, b1), flat, b2);
              local.forearm[std::size_t(k)] = mix(mix(local.forearm[std::size_t(k)], brace, b1), flat, b2);
            }
            local.torso = rx(0.01 * std::sin(2 * pi * t / 3.5) * s);  // breathing once down
            LimbAim a = rotated(local, rx(sign * theta));
            return finish(mb, a);
          }};
}

/// Seated, crossing the left leg over the right knee (and holding it): the
/// leg-collision case of the tracker (seed 5.3.1.3).
[[nodiscard]] inline Motion leg_crossing(const MotionBody& mb, double duration = 5) {
  using namespace detail;
  return {duration, [mb](double t) {
            LimbAim a = sitting(1);
            const double r = smooth(t / 1.5);
            a.thigh[0] = mix(a.thigh[0], dir(0.3, 0.9, 0.25), r);
            a.shin[0] = mix(a.shin[0], dir(0.3, 0.05, -1), r);
            a.foot[0] = mix(V::UnitY(), dir(0.3, 1, 0.2), r);
            // the pelvis stays on the seat (planting the mean of the feet would slide it)
            const HumanPose seated = finish(mb, sitting(1));
            return ground(mb, pose_from_aim(a, seated.translation, mb.scale));
          }};
}

}  // namespace hamon::body::motions
