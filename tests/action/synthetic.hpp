#pragma once
// Small synthetic skeleton sequences for the action tests (hamon's 15 NiTE
// joints, camera frame: x right, y down, z forward, metres).
#include <cmath>
#include <cstdint>
#include <vector>

#include "hamon/action/joint_sequence.hpp"
#include "hamon/core/random.hpp"
#include "hamon/core/skeleton.hpp"

namespace hamon::action::test {

/// A standing person 2.5 m in front of the camera; `sit` in [0, 1] lowers the
/// upper body by 0.45 m (sitting), `lift` in [0, 1] brings the right hand to
/// the mouth, `reach` in [0, 1] stretches it forward, `wave` swings it sideways.
inline Skeleton pose(float sit = 0, float lift = 0, float reach = 0, float wave = 0) {
  Skeleton s;
  auto set = [&](Joint j, float x, float y, float z) {
    s[j] = Eigen::Vector3f(x, y, z);
    s.confidence_of(j) = 1.f;
  };
  const float d = 0.45f * sit;  // the upper body goes down
  set(Joint::head, 0, -0.70f + d, 2.5f);
  set(Joint::neck, 0, -0.50f + d, 2.5f);
  set(Joint::torso, 0, -0.20f + d, 2.5f);
  set(Joint::left_shoulder, -0.18f, -0.48f + d, 2.5f);
  set(Joint::left_elbow, -0.22f, -0.20f + d, 2.5f);
  set(Joint::left_hand, -0.24f, 0.05f + d, 2.45f);
  set(Joint::right_shoulder, 0.18f, -0.48f + d, 2.5f);
  // Right arm: rest, lifted to the mouth, reaching forward or waving.
  const Eigen::Vector3f rest_e(0.22f, -0.20f, 2.5f), rest_h(0.24f, 0.05f, 2.45f);
  const Eigen::Vector3f lift_e(0.22f, -0.35f, 2.35f), lift_h(0.05f, -0.62f, 2.38f);
  const Eigen::Vector3f reach_e(0.20f, -0.45f, 2.25f), reach_h(0.20f, -0.45f, 1.95f);
  const Eigen::Vector3f wave_e(0.40f, -0.50f, 2.5f), wave_h(0.60f, -0.75f, 2.5f);
  Eigen::Vector3f e = rest_e + lift * (lift_e - rest_e) + reach * (reach_e - rest_e) + wave * (wave_e - rest_e);
  Eigen::Vector3f h = rest_h + lift * (lift_h - rest_h) + reach * (reach_h - rest_h) + wave * (wave_h - rest_h);
  e.y() += d;
  h.y() += d;
  set(Joint::right_elbow, e.x(), e.y(), e.z());
  set(Joint::right_hand, h.x(), h.y(), h.z());
  set(Joint::left_hip, -0.10f, 0.05f + 0.6f * d, 2.5f - 0.3f * sit);
  set(Joint::right_hip, 0.10f, 0.05f + 0.6f * d, 2.5f - 0.3f * sit);
  set(Joint::left_knee, -0.10f, 0.45f, 2.5f - 0.4f * sit);
  set(Joint::right_knee, 0.10f, 0.45f, 2.5f - 0.4f * sit);
  set(Joint::left_foot, -0.10f, 0.90f, 2.5f);
  set(Joint::right_foot, 0.10f, 0.90f, 2.5f);
  return s;
}

/// Jitters every joint by `sigma` metres (seeded).
inline Skeleton noisy(Skeleton s, Rng& rng, float sigma = 0.01f) {
  for (auto& p : s.positions) p += Eigen::Vector3f(float(rng.normal(0, sigma)), float(rng.normal(0, sigma)), float(rng.normal(0, sigma)));
  return s;
}

enum class Motion { hand_to_mouth, reach, wave, idle, sit_down, stand_up };

/// `frames` skeletons of one motion (a raised-cosine in time), seeded noise.
inline std::vector<Skeleton> motion(Motion m, int frames, Rng& rng, float sigma = 0.01f) {
  std::vector<Skeleton> out;
  for (int t = 0; t < frames; ++t) {
    const float u = frames > 1 ? float(t) / float(frames - 1) : 0.f;
    const float bump = 0.5f * (1 - std::cos(2 * float(M_PI) * u));  // 0 -> 1 -> 0
    const float ramp = 0.5f * (1 - std::cos(float(M_PI) * u));      // 0 -> 1
    Skeleton s;
    switch (m) {
      case Motion::hand_to_mouth: s = pose(0, bump); break;
      case Motion::reach: s = pose(0, 0, bump); break;
      case Motion::wave: s = pose(0, 0, 0, 0.5f + 0.5f * std::sin(4 * float(M_PI) * u)); break;
      case Motion::idle: s = pose(); break;
      case Motion::sit_down: s = pose(ramp); break;
      case Motion::stand_up: s = pose(1 - ramp); break;
    }
    out.push_back(noisy(s, rng, sigma));
  }
  return out;
}

inline JointSequence labelled(const std::vector<Skeleton>& sk, int label, const char* name) {
  auto s = from_skeletons(sk);
  s.label = label;
  s.name = name;
  return s;
}

/// Three synthetic motions (hand to mouth, reach, wave), `per_class`
/// training sequences of each (18, 21, ... frames) and, when `test` is given,
/// as many test sequences (20, 22, ... frames), labels 0..2.
inline std::vector<JointSequence> three_motions(std::uint64_t seed, int per_class, std::vector<JointSequence>* test) {
  Rng rng(seed);
  std::vector<JointSequence> train;
  const Motion ms[3] = {Motion::hand_to_mouth, Motion::reach, Motion::wave};
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < per_class; ++k) {
      train.push_back(labelled(motion(ms[c], 18 + 3 * k, rng, 0.015f), c, "train"));
      if (test) test->push_back(labelled(motion(ms[c], 20 + 2 * k, rng, 0.015f), c, "test"));
    }
  return train;
}

}  // namespace hamon::action::test
