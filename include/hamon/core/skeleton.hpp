#pragma once
/// \file
/// The 15-joint skeleton in NiTE's order, shared by every hamon module.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <string_view>
#include <utility>

namespace hamon {

/// Joints in NiTE's order.
enum class Joint : std::uint8_t {
  head, neck, torso,
  left_shoulder, left_elbow, left_hand,
  right_shoulder, right_elbow, right_hand,
  left_hip, left_knee, left_foot,
  right_hip, right_knee, right_foot,
};

inline constexpr std::size_t kJointCount = 15;

inline constexpr std::array<std::string_view, kJointCount> kJointNames = {
    "head", "neck", "torso",
    "left_shoulder", "left_elbow", "left_hand",
    "right_shoulder", "right_elbow", "right_hand",
    "left_hip", "left_knee", "left_foot",
    "right_hip", "right_knee", "right_foot"};

[[nodiscard]] constexpr std::size_t index(Joint j) noexcept { return static_cast<std::size_t>(j); }
[[nodiscard]] constexpr std::string_view joint_name(Joint j) noexcept { return kJointNames[index(j)]; }

/// Bones as (parent, child) joint pairs: a tree rooted at the torso.
inline constexpr std::array<std::pair<Joint, Joint>, 14> kBones = {{
    {Joint::torso, Joint::neck}, {Joint::neck, Joint::head},
    {Joint::neck, Joint::left_shoulder}, {Joint::left_shoulder, Joint::left_elbow},
    {Joint::left_elbow, Joint::left_hand},
    {Joint::neck, Joint::right_shoulder}, {Joint::right_shoulder, Joint::right_elbow},
    {Joint::right_elbow, Joint::right_hand},
    {Joint::torso, Joint::left_hip}, {Joint::left_hip, Joint::left_knee},
    {Joint::left_knee, Joint::left_foot},
    {Joint::torso, Joint::right_hip}, {Joint::right_hip, Joint::right_knee},
    {Joint::right_knee, Joint::right_foot},
}};

/// The mirror image of a joint (left <-> right); central joints map to themselves.
[[nodiscard]] constexpr Joint mirror(Joint j) noexcept {
  const auto i = index(j);
  if (i >= 3 && i <= 5) return static_cast<Joint>(i + 3);
  if (i >= 6 && i <= 8) return static_cast<Joint>(i - 3);
  if (i >= 9 && i <= 11) return static_cast<Joint>(i + 3);
  if (i >= 12 && i <= 14) return static_cast<Joint>(i - 3);
  return j;
}

/// 15 joint positions (metres, camera frame unless stated) with confidences in [0, 1].
/// A confidence of 0 means the joint is not known; its position is then unspecified.
struct Skeleton {
  std::array<Eigen::Vector3f, kJointCount> positions{};
  std::array<float, kJointCount> confidence{};

  Skeleton() {
    for (auto& p : positions) p.setZero();
    confidence.fill(0.0f);
  }

  [[nodiscard]] Eigen::Vector3f& operator[](Joint j) noexcept { return positions[index(j)]; }
  [[nodiscard]] const Eigen::Vector3f& operator[](Joint j) const noexcept { return positions[index(j)]; }
  [[nodiscard]] float& confidence_of(Joint j) noexcept { return confidence[index(j)]; }
  [[nodiscard]] float confidence_of(Joint j) const noexcept { return confidence[index(j)]; }
  [[nodiscard]] bool known(Joint j, float min_confidence = 0.0f) const noexcept {
    return confidence[index(j)] > min_confidence && positions[index(j)].allFinite();
  }
  /// Number of joints with confidence above zero.
  [[nodiscard]] std::size_t known_count() const noexcept {
    std::size_t n = 0;
    for (std::size_t i = 0; i < kJointCount; ++i) n += known(static_cast<Joint>(i));
    return n;
  }
  /// All joints as a 3x15 matrix.
  [[nodiscard]] Eigen::Matrix<float, 3, 15> matrix() const {
    Eigen::Matrix<float, 3, 15> m;
    for (std::size_t i = 0; i < kJointCount; ++i) m.col(Eigen::Index(i)) = positions[i];
    return m;
  }
};

/// Mean Euclidean distance (metres) over joints known in both skeletons; NaN if none.
[[nodiscard]] inline float mean_joint_error(const Skeleton& a, const Skeleton& b) {
  float sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const auto j = static_cast<Joint>(i);
    if (!a.known(j) || !b.known(j)) continue;
    sum += (a[j] - b[j]).norm();
    ++n;
  }
  return n ? sum / float(n) : std::nanf("");
}

}  // namespace hamon
