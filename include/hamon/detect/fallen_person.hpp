#pragma once
/// \file
/// Fallen-person detection (seed 3.3.1): a human-sized blob lying on the
/// floor, confirmed either by a caller's hook (the seed uses person
/// identification, then a poselets detector) or by hamon's shape test: a body
/// lying on the floor has an uneven, rounded top surface (head, chest, hips,
/// legs at different heights), whereas a box, a bag or a rolled carpet of the
/// same size is flat-topped or uniform.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <functional>
#include <vector>

#include "hamon/core/linalg.hpp"
#include "hamon/detect/human_blob.hpp"
#include "hamon/detect/person.hpp"

namespace hamon::detect {

struct FallenShapeOptions {
  int bins = 8;                         ///< along the body's major axis
  float min_profile_range_m = 0.06f;    ///< max - min of the per-bin top heights
  float min_top_residual_m = 0.012f;    ///< RMS of the top surface about its best plane
  float max_top_m = 0.65f;
};

struct FallenShapeScore {
  bool ok = false;
  float profile_range_m = 0;
  float top_residual_m = 0;
};

/// The shape test on a lying blob's points.
inline FallenShapeScore fallen_shape(DepthViewMm depth_mm, const Intrinsics& K, MaskView mask, const GroundPlane& ground,
                                     const FallenShapeOptions& opt = {}) {
  const Transformf g_T_c = ground.ground_T_camera();
  const Eigen::Matrix3f R = g_T_c.rotation.toRotationMatrix();
  std::vector<Eigen::Vector3f> pts;
  for (int v = 0; v < depth_mm.height(); ++v)
    for (int u = 0; u < depth_mm.width(); ++u)
      if (mask(u, v) && depth_mm(u, v))
        pts.push_back(R * K.back_project<float>(float(u), float(v), 0.001f * depth_mm(u, v)) + g_T_c.translation);
  FallenShapeScore s;
  if (pts.size() < 30) return s;
  Eigen::Vector2f c = Eigen::Vector2f::Zero();
  for (const auto& p : pts) c += p.head<2>();
  c /= float(pts.size());
  Eigen::Matrix2f cov = Eigen::Matrix2f::Zero();
  for (const auto& p : pts) cov += (p.head<2>() - c) * (p.head<2>() - c).transpose();
  const auto es = symmetric_eigen2(cov);
  const Eigen::Vector2f axis = es.vectors.col(1);
  float lo = 1e9f, hi = -1e9f;
  for (const auto& p : pts) {
    const float a = (p.head<2>() - c).dot(axis);
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  auto bin_of = [&](const Eigen::Vector3f& p) {
    return std::size_t(std::clamp(int(((p.head<2>() - c).dot(axis) - lo) / std::max(1e-6f, hi - lo) * float(opt.bins)),
                                  0, opt.bins - 1));
  };
  std::vector<float> top(std::size_t(opt.bins), -1e9f);
  for (const auto& p : pts) top[bin_of(p)] = std::max(top[bin_of(p)], p.z());
  float tmin = 1e9f, tmax = -1e9f;
  for (float t : top)
    if (t > -1e8f) {
      tmin = std::min(tmin, t);
      tmax = std::max(tmax, t);
    }
  s.profile_range_m = tmax - tmin;
  // The upper surface: points within 5 cm of their bin's top; RMS about their plane.
  std::vector<Eigen::Vector3f> upper;
  for (const auto& p : pts)
    if (p.z() > top[bin_of(p)] - 0.05f) upper.push_back(p);
  Eigen::Vector3f m = Eigen::Vector3f::Zero();
  for (const auto& p : upper) m += p;
  m /= float(upper.size());
  Eigen::Matrix3f C = Eigen::Matrix3f::Zero();
  for (const auto& p : upper) C += (p - m) * (p - m).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> e3(C / float(upper.size()));
  s.top_residual_m = std::sqrt(std::max(0.0f, e3.eigenvalues()(0)));
  s.ok = tmax <= opt.max_top_m && s.profile_range_m >= opt.min_profile_range_m && s.top_residual_m >= opt.min_top_residual_m;
  return s;
}

/// A reported fall.
struct Fall {
  Eigen::Vector3f position_ground = Eigen::Vector3f::Zero();  ///< blob centroid, ground frame
  Eigen::Vector3f position_camera = Eigen::Vector3f::Zero();
  float length_m = 0;
  bool confirmed_by_hook = false;  ///< true when the caller's hook confirmed it
  FallenShapeScore shape;
};

/// Turns the lying blobs of any detector's result into falls. `confirm`
/// (e.g. a face/body identification) may accept a blob the shape test
/// rejects; it is called only for lying blobs.
class FallenPersonDetector {
 public:
  using Confirm = std::function<bool(const PersonDetection&)>;
  explicit FallenPersonDetector(FallenShapeOptions opt = {}, Confirm confirm = {}) : opt_(opt), confirm_(std::move(confirm)) {}

  [[nodiscard]] std::vector<Fall> operator()(const DetectResult& detections, DepthViewMm depth_mm, const Intrinsics& K,
                                             const GroundPlane& ground) const {
    std::vector<Fall> falls;
    const Transformf c_T_g = ground.ground_T_camera().inverse();
    for (const auto& p : detections.people) {
      if (p.kind != BlobKind::lying) continue;
      Fall f;
      f.shape = fallen_shape(depth_mm, K, p.mask.view(), ground, opt_);
      f.confirmed_by_hook = confirm_ && confirm_(p);
      if (!f.shape.ok && !f.confirmed_by_hook) continue;
      f.position_ground = p.geometry.centroid;
      f.position_camera = c_T_g * p.geometry.centroid;
      f.length_m = p.geometry.major_m;
      falls.push_back(f);
    }
    return falls;
  }

 private:
  FallenShapeOptions opt_;
  Confirm confirm_;
};

}  // namespace hamon::detect
