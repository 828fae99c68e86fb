#pragma once
/// \file
/// A BVH (Biovision hierarchy) motion-capture reader: the joint hierarchy
/// (offsets, channels, end sites) and the frames, plus forward kinematics of
/// every joint. Rotation channels compose in the order they are listed
/// (e.g. Zrotation Yrotation Xrotation gives Rz Ry Rx), angles in degrees; a
/// joint's local translation is its OFFSET plus its position channels.
/// Units and axes are the file's own (CMU: y up, inches/0.45; MakeHuman:
/// decimetres); `retarget_bvh` (motion.hpp) converts them.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "hamon/core/error.hpp"

namespace hamon::body {

struct BvhJoint {
  enum class Channel : std::uint8_t { xpos, ypos, zpos, xrot, yrot, zrot };
  std::string name;        ///< "<parent> End" for end sites
  int parent = -1;         ///< index in Bvh::joints, -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<Channel> channels;
  int first_channel = 0;   ///< column of its first channel in Bvh::frames
  bool end_site = false;
};

struct Bvh {
  std::vector<BvhJoint> joints;  ///< parents precede children
  int channel_count = 0;
  double frame_time = 0;         ///< seconds
  Eigen::MatrixXd frames;        ///< frame_count x channel_count

  [[nodiscard]] int frame_count() const noexcept { return int(frames.rows()); }
  [[nodiscard]] double duration() const noexcept { return frame_time * std::max(0, frame_count() - 1); }
  /// Index of the joint named `name`, or -1.
  [[nodiscard]] int find(std::string_view name) const {
    for (std::size_t i = 0; i < joints.size(); ++i)
      if (joints[i].name == name) return int(i);
    return -1;
  }
  /// Global position of every joint at frame f (file units and axes);
  /// f = -1 gives the rest pose (all channels zero).
  [[nodiscard]] std::vector<Eigen::Vector3d> positions(int f) const {
    std::vector<Eigen::Vector3d> pos(joints.size());
    std::vector<Eigen::Matrix3d> rot(joints.size());
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const auto& j = joints[i];
      Eigen::Vector3d t = j.offset;
      Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
      for (std::size_t c = 0; c < j.channels.size(); ++c) {
        const double v = f < 0 ? 0.0 : frames(f, j.first_channel + int(c));
        const double a = v * std::numbers::pi / 180;
        switch (j.channels[c]) {
          case BvhJoint::Channel::xpos: t.x() += v; break;
          case BvhJoint::Channel::ypos: t.y() += v; break;
          case BvhJoint::Channel::zpos: t.z() += v; break;
          case BvhJoint::Channel::xrot: R = R * Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); break;
          case BvhJoint::Channel::yrot: R = R * Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); break;
          case BvhJoint::Channel::zrot: R = R * Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); break;
        }
      }
      if (j.parent < 0) {
        pos[i] = t;
        rot[i] = R;
      } else {
        const auto p = std::size_t(j.parent);
        pos[i] = pos[p] + rot[p] * t;
        rot[i] = rot[p] * R;
      }
    }
    return pos;
  }
};

namespace detail {
class BvhLexer {
 public:
  BvhLexer(std::istream& in, std::filesystem::path file) : in_(in), file_(std::move(file)) {}
  /// The next whitespace-separated token, or "" at the end of the file.
  std::string next() {
    std::string tok;
    char c;
    while (in_.get(c)) {
      if (std::isspace(static_cast<unsigned char>(c))) {
        if (!tok.empty()) {
          in_.unget();  // the line count moves when the next token is read
          return tok;
        }
        if (c == '\n') ++line_;
        continue;
      }
      tok += c;
      if ((c == '{' || c == '}') && tok.size() == 1) return tok;
    }
    return tok;
  }
  void expect(std::string_view what) {
    const std::string t = next();
    if (t != what) fail("expected '" + std::string(what) + "', found '" + t + "'");
  }
  double number() {
    const std::string t = next();
    try {
      std::size_t used = 0;
      const double v = std::stod(t, &used);
      if (used != t.size() || !std::isfinite(v)) throw std::invalid_argument(t);
      return v;
    } catch (const std::exception&) {
      fail("expected a number, found '" + t + "'");
    }
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw FileError(file_, "line " + std::to_string(line_) + ": " + what);
  }
  [[nodiscard]] int line() const noexcept { return line_; }

 private:
  std::istream& in_;
  std::filesystem::path file_;
  int line_ = 1;
};

inline void bvh_joint(BvhLexer& lx, Bvh& bvh, int parent, const std::string& name, bool end_site) {
  BvhJoint j;
  j.name = name;
  j.parent = parent;
  j.end_site = end_site;
  lx.expect("{");
  lx.expect("OFFSET");
  for (int k = 0; k < 3; ++k) j.offset(k) = lx.number();
  const int self = int(bvh.joints.size());
  if (!end_site) {
    lx.expect("CHANNELS");
    const double n = lx.number();
    if (n < 0 || n > 6 || n != std::floor(n)) lx.fail("channel count must be 0..6");
    j.first_channel = bvh.channel_count;
    for (int c = 0; c < int(n); ++c) {
      const std::string t = lx.next();
      using C = BvhJoint::Channel;
      if (t == "Xposition") j.channels.push_back(C::xpos);
      else if (t == "Yposition") j.channels.push_back(C::ypos);
      else if (t == "Zposition") j.channels.push_back(C::zpos);
      else if (t == "Xrotation") j.channels.push_back(C::xrot);
      else if (t == "Yrotation") j.channels.push_back(C::yrot);
      else if (t == "Zrotation") j.channels.push_back(C::zrot);
      else lx.fail("unknown channel '" + t + "'");
    }
    bvh.channel_count += int(n);
  }
  bvh.joints.push_back(j);
  for (;;) {
    const std::string t = lx.next();
    if (t == "}") return;
    if (end_site) lx.fail("expected '}' closing an End Site");
    if (t == "JOINT") {
      const std::string child = lx.next();
      if (child.empty() || child == "{") lx.fail("JOINT without a name");
      bvh_joint(lx, bvh, self, child, false);
    } else if (t == "End") {
      lx.expect("Site");
      bvh_joint(lx, bvh, self, name + " End", true);
    } else {
      lx.fail("expected JOINT, End Site or '}', found '" + t + "'");
    }
  }
}
}  // namespace detail

/// Reads a BVH file. Throws FileError (with the line number) when it is
/// missing, truncated or malformed.
[[nodiscard]] inline Bvh read_bvh(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw FileError(file, "cannot open (expected a BVH motion file)");
  detail::BvhLexer lx(in, file);
  Bvh bvh;
  lx.expect("HIERARCHY");
  lx.expect("ROOT");
  const std::string root = lx.next();
  if (root.empty() || root == "{") lx.fail("ROOT without a name");
  detail::bvh_joint(lx, bvh, -1, root, false);
  lx.expect("MOTION");
  lx.expect("Frames:");
  const double nf = lx.number();
  if (nf < 1 || nf != std::floor(nf) || nf > 1e7) lx.fail("frame count must be a positive integer");
  lx.expect("Frame");
  lx.expect("Time:");
  bvh.frame_time = lx.number();
  if (!(bvh.frame_time > 0)) lx.fail("frame time must be positive");
  bvh.frames.resize(Eigen::Index(nf), bvh.channel_count);
  for (Eigen::Index f = 0; f < bvh.frames.rows(); ++f)
    for (int c = 0; c < bvh.channel_count; ++c) {
      const std::string t = lx.next();
      if (t.empty())
        lx.fail("file ends in frame " + std::to_string(f + 1) + " of " + std::to_string(bvh.frames.rows()));
      try {
        std::size_t used = 0;
        bvh.frames(f, c) = std::stod(t, &used);
        if (used != t.size() || !std::isfinite(bvh.frames(f, c))) throw std::invalid_argument(t);
      } catch (const std::exception&) {
        lx.fail("frame " + std::to_string(f + 1) + ": expected a number, found '" + t + "'");
      }
    }
  return bvh;
}

}  // namespace hamon::body
