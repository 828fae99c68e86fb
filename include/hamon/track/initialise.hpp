#pragma once
/// \file
/// Tracker initialisation from a skeleton (seed 5.3.1.4): first the global
/// rigid pose from the chest joints (neck, torso, shoulders; hips too when
/// known) by a least-squares rigid fit, then every part by BFGS on the sum
/// of squared distances between the template's joints and the skeleton's.
/// Any skeleton source may supply the skeleton (the body-part forest, a
/// ground-truth skeleton, another tracker); joints with confidence 0 or
/// non-finite positions are ignored, the others are weighted by confidence.
///
/// The same joint fit serves the leg-crossing fix (targets with knees or
/// ankles swapped) with the non-leg parts frozen.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <array>
#include <optional>

#include "hamon/core/skeleton.hpp"
#include "hamon/optim/bfgs.hpp"
#include "hamon/track/model.hpp"

namespace hamon::track {

/// Options of the joint fit.
struct JointFitOptions {
  int max_iterations = 80;          ///< BFGS iterations, >= 1
  bool estimate_scale = false;      ///< fit g too (body height from the skeleton)
  double min_scale = 0.7, max_scale = 1.3;  ///< clamp of an estimated g
  bool clamp_to_limits = true;      ///< project the result onto the rig's joint limits
  void validate() const {
    if (max_iterations < 1) throw ConfigError("JointFitOptions::max_iterations", ">= 1");
    if (!(min_scale > 0 && max_scale >= min_scale)) throw ConfigError("JointFitOptions scale range", "0 < min <= max");
  }
};

/// Result of a joint fit.
template <class Pose>
struct JointFit {
  Pose pose;
  double rms_m = 0;  ///< weighted RMS joint distance after the fit (m)
  int used_joints = 0;
  optim::BfgsStatus status = optim::BfgsStatus::numerical_problem;
};

namespace detail {

/// Rigid transform (R, t) minimising sum w |R a + t - b|^2 (Kabsch/Umeyama, no scale).
inline std::optional<RigidTransform<double>> rigid_fit(const std::vector<Eigen::Vector3d>& a,
                                                       const std::vector<Eigen::Vector3d>& b,
                                                       const std::vector<double>& w) {
  double sw = 0;
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) sw += w[i], ca += w[i] * a[i], cb += w[i] * b[i];
  if (a.size() < 3 || !(sw > 0)) return std::nullopt;
  ca /= sw;
  cb /= sw;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) H += w[i] * (a[i] - ca) * (b[i] - cb).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (svd.singularValues()(1) < 1e-9 * std::max(1.0, svd.singularValues()(0))) return std::nullopt;  // collinear
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  return RigidTransform<double>(Eigen::Quaterniond(R), cb - R * ca);
}

}  // namespace detail

/// Fits `start` to the skeleton's joints by BFGS (only the parts in `free`
/// move; the root translation moves when the root is free). Returns nothing
/// when fewer than 3 joints are usable.
template <class B>
[[nodiscard]] std::optional<JointFit<typename TrackerModel<B>::Pose>> fit_joints(
    const TrackerModel<B>& model, const Skeleton& target, const typename TrackerModel<B>::Pose& start,
    const JointFitOptions& opt = {}, std::optional<std::array<bool, TrackerModel<B>::part_count>> free = std::nullopt) {
  using M = TrackerModel<B>;
  using Pose = typename M::Pose;
  using Tangent = typename Pose::Tangent;
  opt.validate();
  const auto& rig = model.rig();
  std::array<double, kJointCount> w{};
  int used = 0;
  for (std::size_t j = 0; j < kJointCount; ++j)
    if (target.confidence[j] > 0 && target.positions[j].allFinite()) w[j] = std::min(1.0, double(target.confidence[j])), ++used;
  if (used < 3) return std::nullopt;
  std::array<bool, M::part_count> is_free;
  if (free) is_free = *free;
  else is_free.fill(true);

  auto f = [&](const Pose& p, Tangent& g) {
    const auto fk = model.tree().forward(p);
    g.setZero();
    double e = 0;
    for (std::size_t j = 0; j < kJointCount; ++j) {
      if (w[j] == 0) continue;
      const auto& a = rig.anchor(Joint(j));
      const Eigen::Vector3d local = a.local.template cast<double>();
      const Eigen::Vector3d r = fk.point(a.part, local) - target.positions[j].template cast<double>();
      e += 0.5 * w[j] * r.squaredNorm();
      model.tree().accumulate_gradient(fk, a.part, local, Eigen::Vector3d(w[j] * r), g);
    }
    for (std::size_t i = 0; i < M::part_count; ++i)
      if (!is_free[i]) g.template segment<3>(Pose::rotation_index(i)).setZero();
    if (!is_free[0]) g.template head<3>().setZero();
    if (!opt.estimate_scale) g(Pose::scale_index) = 0;
    return e;
  };
  optim::BfgsOptions<double> bo;
  bo.max_iterations = opt.max_iterations;
  bo.gradient_tolerance = 1e-7;
  bo.first_step_length = 0.05;
  bo.max_step_length = 0.5;
  const optim::Bfgs<double, Pose::tangent_dim> solver(bo);
  const auto res = solver.minimize(f, start, [](const Pose& p, const Tangent& d) { return p.retract(d); });
  JointFit<Pose> out;
  out.pose = res.x;
  if (opt.estimate_scale) out.pose.scale = std::clamp(out.pose.scale, opt.min_scale, opt.max_scale);
  if (opt.clamp_to_limits) out.pose = rig.limits().clamp(out.pose);
  Tangent g;
  double sw = 0;
  for (double x : w) sw += x;
  out.rms_m = std::sqrt(2 * f(out.pose, g) / sw);
  out.used_joints = used;
  out.status = res.status;
  return out;
}

/// The two-step initialisation of seed 5.3.1.4 from a skeleton (camera
/// frame, metres): the rest pose at scale g is moved rigidly onto the chest
/// (and hip) joints, then fitted joint by joint. Nothing when the skeleton
/// has fewer than 3 usable chest/hip joints or fewer than 3 joints in all.
template <class B>
[[nodiscard]] std::optional<JointFit<typename TrackerModel<B>::Pose>> initialise_from_skeleton(
    const TrackerModel<B>& model, const Skeleton& skeleton, double g = 1.0, const JointFitOptions& opt = {}) {
  using Pose = typename TrackerModel<B>::Pose;
  Pose rest = model.rig().template rest_pose<double>();
  rest.scale = g;
  rest.translation *= g;  // the rest origin scales with the body (soles stay at z = 0)
  const auto fk = model.tree().forward(rest);
  std::vector<Eigen::Vector3d> a, b;
  std::vector<double> w;
  for (Joint j : {Joint::neck, Joint::torso, Joint::left_shoulder, Joint::right_shoulder, Joint::left_hip,
                  Joint::right_hip}) {
    if (!skeleton.known(j)) continue;
    const auto& an = model.rig().anchor(j);
    a.push_back(fk.point(an.part, an.local.template cast<double>()));
    b.push_back(skeleton[j].template cast<double>());
    w.push_back(std::min(1.0, double(skeleton.confidence_of(j))));
  }
  const auto T = detail::rigid_fit(a, b, w);
  if (!T) return std::nullopt;
  Pose start = rest;
  start.translation = T->rotation * rest.translation + T->translation;
  start.rotations[0] = (T->rotation * rest.rotations[0]).normalized();
  return fit_joints(model, skeleton, start, opt);
}

}  // namespace hamon::track
