#pragma once
/// \file
/// A generic sequence of N joints over T frames (seed section 6.2), the input
/// of every action recogniser in hamon::action. It holds MSR Action3D's 20
/// joints as well as hamon's 15-joint Skeleton; a JointLayout names the joints
/// that the rules and HOJ3D need (head, hands, hips, up axis).
#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "hamon/core/assert.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/skeleton.hpp"

namespace hamon::action {

/// Which joint index plays which role; a layout per skeleton type.
struct JointLayout {
  int joints = 0;
  int head = -1, neck = -1, torso = -1, hip_centre = -1;
  int left_hand = -1, right_hand = -1, left_hip = -1, right_hip = -1;
  /// Pairs (left, right) swapped by mirroring.
  std::vector<std::pair<int, int>> mirror_pairs;
  /// Unit "up" direction in the sequence's coordinates (MSR real3d: +y; camera frame: -y).
  Eigen::Vector3f up{0.f, 1.f, 0.f};
  std::vector<std::string> names;

  /// MSR Action3D's 20 Kinect-SDK joints (file order), coordinates with y up.
  static JointLayout msr20() {
    JointLayout l;
    l.joints = 20;
    l.names = {"left_shoulder", "right_shoulder", "shoulder_centre", "spine", "left_hip", "right_hip",
               "hip_centre", "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_hand",
               "right_hand", "left_knee", "right_knee", "left_ankle", "right_ankle", "left_foot",
               "right_foot", "head"};
    l.head = 19; l.neck = 2; l.torso = 3; l.hip_centre = 6;
    l.left_hand = 11; l.right_hand = 12; l.left_hip = 4; l.right_hip = 5;
    l.mirror_pairs = {{0, 1}, {4, 5}, {7, 8}, {9, 10}, {11, 12}, {13, 14}, {15, 16}, {17, 18}};
    l.up = {0.f, 1.f, 0.f};
    return l;
  }
  /// hamon's 15 NiTE joints (core/skeleton.hpp), camera frame (y down, so up is -y).
  static JointLayout nite15() {
    JointLayout l;
    l.joints = int(kJointCount);
    for (auto n : kJointNames) l.names.emplace_back(n);
    l.head = int(index(Joint::head)); l.neck = int(index(Joint::neck)); l.torso = int(index(Joint::torso));
    l.hip_centre = l.torso;  // NiTE has no hip centre: the torso joint is the body's centre
    l.left_hand = int(index(Joint::left_hand)); l.right_hand = int(index(Joint::right_hand));
    l.left_hip = int(index(Joint::left_hip)); l.right_hip = int(index(Joint::right_hip));
    for (int i = 0; i < int(kJointCount); ++i) {
      const int m = int(index(mirror(static_cast<Joint>(i))));
      if (m > i) l.mirror_pairs.emplace_back(i, m);
    }
    l.up = {0.f, -1.f, 0.f};
    return l;
  }
};

/// N joints x T frames. `positions` is 3 x (N*T), frame-major: column t*N + j
/// is joint j at frame t (metres). `confidence` is N x T in [0, 1]; 0 means the
/// tracker did not see the joint (its position may still be an estimate).
struct JointSequence {
  int joints = 0;
  Eigen::Matrix3Xf positions;
  Eigen::MatrixXf confidence;
  int label = -1;       ///< class index (0-based), -1 when unknown
  int subject = -1;     ///< subject number as in the data set, -1 when unknown
  int repetition = -1;  ///< repetition (episode) number, -1 when unknown
  std::string name;     ///< file stem or other identifier, for messages

  JointSequence() = default;
  JointSequence(int n_joints, Eigen::Index n_frames)
      : joints(n_joints), positions(3, Eigen::Index(n_joints) * n_frames), confidence(n_joints, n_frames) {
    HAMON_ASSERT(n_joints > 0, "a sequence needs at least one joint");
    positions.setZero();
    confidence.setOnes();
  }

  [[nodiscard]] Eigen::Index frames() const noexcept { return joints ? positions.cols() / joints : 0; }
  [[nodiscard]] bool empty() const noexcept { return frames() == 0; }
  /// Joint positions of frame t as a 3 x N block.
  [[nodiscard]] auto frame(Eigen::Index t) { return positions.middleCols(t * joints, joints); }
  [[nodiscard]] auto frame(Eigen::Index t) const { return positions.middleCols(t * joints, joints); }
  [[nodiscard]] auto point(Eigen::Index t, int j) { return positions.col(t * joints + j); }
  [[nodiscard]] auto point(Eigen::Index t, int j) const { return positions.col(t * joints + j); }

  /// Appends one frame (3 x N positions, N confidences).
  void push_back(const Eigen::Ref<const Eigen::Matrix3Xf>& p, const Eigen::Ref<const Eigen::VectorXf>& c) {
    HAMON_ASSERT(p.cols() == joints && c.size() == joints, "frame has " << p.cols() << " joints, sequence " << joints);
    const auto t = frames();
    positions.conservativeResize(3, positions.cols() + joints);
    confidence.conservativeResize(joints, t + 1);
    positions.middleCols(t * joints, joints) = p;
    confidence.col(t) = c;
  }

  /// Frames [first, first + count) as a new sequence (labels kept).
  [[nodiscard]] JointSequence slice(Eigen::Index first, Eigen::Index count) const {
    HAMON_ASSERT(first >= 0 && count >= 0 && first + count <= frames(),
                 "slice [" << first << ", " << first + count << ") of " << frames() << " frames");
    JointSequence s = *this;
    s.positions = positions.middleCols(first * joints, count * joints);
    s.confidence = confidence.middleCols(first, count);
    return s;
  }
};

/// One Skeleton as a frame (3 x 15 positions, 15 confidences).
[[nodiscard]] inline std::pair<Eigen::Matrix3Xf, Eigen::VectorXf> frame_of(const Skeleton& s) {
  const auto n = static_cast<Eigen::Index>(kJointCount);
  Eigen::Matrix3Xf p(3, n);
  Eigen::VectorXf c(n);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    p.col(Eigen::Index(j)) = s.positions[j];
    c(Eigen::Index(j)) = s.confidence[j];
  }
  return {p, c};
}

/// A sequence of hamon Skeletons (15 joints, layout JointLayout::nite15()).
[[nodiscard]] inline JointSequence from_skeletons(std::span<const Skeleton> skeletons) {
  JointSequence seq(int(kJointCount), Eigen::Index(skeletons.size()));
  for (std::size_t t = 0; t < skeletons.size(); ++t) {
    auto [p, c] = frame_of(skeletons[t]);
    seq.frame(Eigen::Index(t)) = p;
    seq.confidence.col(Eigen::Index(t)) = c;
  }
  return seq;
}

/// True when every coordinate is exactly zero (MSR Action3D's a13_s09_e02).
[[nodiscard]] inline bool all_zero(const JointSequence& s) noexcept {
  return s.positions.size() == 0 || (s.positions.array() == 0.f).all();
}

/// How repair() treats joints.
struct RepairOptions {
  /// Treat a joint with confidence <= this as missing even if its position is
  /// finite. MSR Action3D's tracker still gives usable estimates for joints with
  /// confidence 0, so its readers use -1 (trust every finite, non-zero point);
  /// NiTE skeletons use 0 (confidence 0 means the position is unspecified).
  float min_confidence = 0.0f;
  /// Frames with fewer known joints than this fraction are dropped.
  float min_known_fraction = 0.5f;
};

/// Result of repair(): how much had to be filled in.
struct RepairReport {
  std::size_t filled_points = 0;   ///< joint positions interpolated or copied
  std::size_t dropped_frames = 0;  ///< frames with too few known joints
};

/// Makes a sequence usable for features: a joint is missing when its position
/// is not finite, exactly (0,0,0), or its confidence is <= min_confidence.
/// Missing joints are linearly interpolated in time between the nearest frames
/// where the joint is known (held constant at the ends); a joint never known
/// in the sequence is put at the mean of the frame's known joints. Frames with
/// too few known joints are dropped. Throws InputError when nothing is left
/// (an all-zero or all-NaN sequence), naming the sequence.
inline RepairReport repair(JointSequence& s, const RepairOptions& opt = {}) {
  const int n = s.joints;
  const Eigen::Index T = s.frames();
  auto known = [&](Eigen::Index t, int j) {
    const auto p = s.point(t, j);
    return p.allFinite() && !(p.array() == 0.f).all() && s.confidence(j, t) > opt.min_confidence;
  };
  RepairReport rep;
  // Drop frames with too few known joints first, so interpolation bridges them.
  std::vector<Eigen::Index> keep;
  for (Eigen::Index t = 0; t < T; ++t) {
    int k = 0;
    for (int j = 0; j < n; ++j) k += known(t, j);
    if (float(k) >= opt.min_known_fraction * float(n) && k > 0) keep.push_back(t);
  }
  if (keep.empty())
    throw InputError("sequence '" + s.name + "': no frame with known joints (" + std::to_string(T) +
                     " frames, all zero, NaN or zero confidence)");
  if (Eigen::Index(keep.size()) != T) {
    rep.dropped_frames = std::size_t(T) - keep.size();
    JointSequence k(n, Eigen::Index(keep.size()));
    k.label = s.label; k.subject = s.subject; k.repetition = s.repetition; k.name = s.name;
    for (std::size_t i = 0; i < keep.size(); ++i) {
      k.frame(Eigen::Index(i)) = s.frame(keep[i]);
      k.confidence.col(Eigen::Index(i)) = s.confidence.col(keep[i]);
    }
    s = std::move(k);
  }
  const Eigen::Index T2 = s.frames();
  std::vector<std::vector<char>> ok(static_cast<std::size_t>(n), std::vector<char>(static_cast<std::size_t>(T2)));
  for (Eigen::Index t = 0; t < T2; ++t)
    for (int j = 0; j < n; ++j) ok[std::size_t(j)][std::size_t(t)] = known(t, j);
  for (int j = 0; j < n; ++j) {
    const auto& kj = ok[std::size_t(j)];
    Eigen::Index prev = -1;
    for (Eigen::Index t = 0; t < T2; ++t) {
      if (kj[std::size_t(t)]) { prev = t; continue; }
      Eigen::Index next = t + 1;
      while (next < T2 && !kj[std::size_t(next)]) ++next;
      ++rep.filled_points;
      if (prev < 0 && next >= T2) {  // never known: the frame's centre of known joints
        Eigen::Vector3f c = Eigen::Vector3f::Zero();
        int m = 0;
        for (int i = 0; i < n; ++i)
          if (ok[std::size_t(i)][std::size_t(t)]) { c += s.point(t, i); ++m; }
        s.point(t, j) = c / float(std::max(m, 1));
      } else if (prev < 0) {
        s.point(t, j) = s.point(next, j);
      } else if (next >= T2) {
        s.point(t, j) = s.point(prev, j);
      } else {
        const float a = float(t - prev) / float(next - prev);
        s.point(t, j) = (1 - a) * s.point(prev, j) + a * s.point(next, j);
      }
    }
  }
  return rep;
}

/// Linear resampling of a sequence to `frames` frames (uniform in time).
[[nodiscard]] inline JointSequence resample(const JointSequence& s, Eigen::Index frames) {
  HAMON_ASSERT(frames > 0 && s.frames() > 0, "resample needs frames");
  JointSequence r(s.joints, frames);
  r.label = s.label; r.subject = s.subject; r.repetition = s.repetition; r.name = s.name;
  const Eigen::Index T = s.frames();
  for (Eigen::Index t = 0; t < frames; ++t) {
    const double x = frames == 1 ? 0.0 : double(t) * double(T - 1) / double(frames - 1);
    const auto a = Eigen::Index(std::floor(x));
    const auto b = std::min(a + 1, T - 1);
    const float w = float(x - double(a));
    r.frame(t) = (1 - w) * s.frame(a) + w * s.frame(b);
    r.confidence.col(t) = s.confidence.col(a).cwiseMin(s.confidence.col(b));
  }
  return r;
}

/// The left-right mirror image: x negated and the layout's joint pairs swapped.
[[nodiscard]] inline JointSequence mirrored(const JointSequence& s, const JointLayout& layout) {
  HAMON_ASSERT(layout.joints == s.joints, "layout has " << layout.joints << " joints, sequence " << s.joints);
  JointSequence m = s;
  for (Eigen::Index t = 0; t < s.frames(); ++t) {
    for (const auto& [a, b] : layout.mirror_pairs) {
      m.point(t, a) = s.point(t, b);
      m.point(t, b) = s.point(t, a);
      m.confidence(a, t) = s.confidence(b, t);
      m.confidence(b, t) = s.confidence(a, t);
    }
  }
  m.positions.row(0) = -m.positions.row(0);
  return m;
}

}  // namespace hamon::action
