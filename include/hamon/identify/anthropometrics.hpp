#pragma once
/// \file
/// Anthropometric features of seed 4.3 (Table 2, features 1-5, plus the
/// upper-leg length the seed defines) from a 15-joint Skeleton.
#include <Eigen/Core>
#include <cmath>
#include <optional>

#include "hamon/core/skeleton.hpp"

namespace hamon::identify {

/// Body measurements, metres (the ratio is unitless).
struct Anthropometrics {
  float body_height_m = 0;     ///< mean knee to head distance (knees, not feet: feet leave the view first)
  float shoulder_width_m = 0;  ///< left to right shoulder
  float hip_width_m = 0;       ///< left to right hip
  float upper_leg_m = 0;       ///< mean hip to knee
  float arm_m = 0;             ///< mean shoulder-elbow plus elbow-hand
  float leg_torso_ratio = 0;   ///< upper leg / torso height (hips' midpoint to neck)
  static constexpr int kCount = 6;
  [[nodiscard]] Eigen::Matrix<float, kCount, 1> vector() const {
    Eigen::Matrix<float, kCount, 1> v;
    v << body_height_m, shoulder_width_m, hip_width_m, upper_leg_m, arm_m, leg_torso_ratio;
    return v;
  }
};

/// The measurements of `s`, or nothing when a joint they need is unknown
/// (confidence at or below `min_confidence`). A side whose arm or leg is
/// unknown is left out of the means when the other side is known.
[[nodiscard]] inline std::optional<Anthropometrics> anthropometrics(const Skeleton& s, float min_confidence = 0.0f) {
  auto k = [&](Joint j) { return s.known(j, min_confidence); };
  auto d = [&](Joint a, Joint b) { return (s[a] - s[b]).norm(); };
  auto mean2 = [&](bool ka, float a, bool kb, float b) -> std::optional<float> {
    if (ka && kb) return 0.5f * (a + b);
    if (ka) return a;
    if (kb) return b;
    return std::nullopt;
  };
  using J = Joint;
  if (!k(J::head) || !k(J::neck) || !k(J::left_shoulder) || !k(J::right_shoulder) || !k(J::left_hip) ||
      !k(J::right_hip))
    return std::nullopt;
  const auto height = mean2(k(J::left_knee), d(J::head, J::left_knee), k(J::right_knee), d(J::head, J::right_knee));
  const auto leg = mean2(k(J::left_knee), d(J::left_hip, J::left_knee), k(J::right_knee), d(J::right_hip, J::right_knee));
  const bool la = k(J::left_elbow) && k(J::left_hand), ra = k(J::right_elbow) && k(J::right_hand);
  const auto arm = mean2(la, d(J::left_shoulder, J::left_elbow) + d(J::left_elbow, J::left_hand), ra,
                         d(J::right_shoulder, J::right_elbow) + d(J::right_elbow, J::right_hand));
  if (!height || !leg || !arm) return std::nullopt;
  Anthropometrics a;
  a.body_height_m = *height;
  a.shoulder_width_m = d(J::left_shoulder, J::right_shoulder);
  a.hip_width_m = d(J::left_hip, J::right_hip);
  a.upper_leg_m = *leg;
  a.arm_m = *arm;
  const float torso = (0.5f * (s[J::left_hip] + s[J::right_hip]) - s[J::neck]).norm();
  if (!(torso > 1e-3f)) return std::nullopt;
  a.leg_torso_ratio = *leg / torso;
  return a;
}

}  // namespace hamon::identify
