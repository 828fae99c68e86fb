#pragma once
/// \file
/// Reader for MSR Action3D skeleton files (Li, Zhang, Liu, CVPRW 2010; used by
/// the seed's evaluation, section 8.6): 20 joints per frame, one line per
/// joint. `aAA_sSS_eEE_skeleton3D.txt` holds `x y z confidence` (metres, y up);
/// `aAA_sSS_eEE_skeleton.txt` holds `u v depth confidence` in the 320x240
/// depth map, which read_msr_screen() back-projects to metres.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "hamon/action/joint_sequence.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/intrinsics.hpp"

namespace hamon::action {

inline constexpr int kMsrJoints = 20;
inline constexpr int kMsrClasses = 20;

/// The 20 MSR Action3D action names, class a01 first.
inline const std::vector<std::string>& msr_action_names() {
  static const std::vector<std::string> n = {
      "high_arm_wave", "horizontal_arm_wave", "hammer", "hand_catch", "forward_punch",
      "high_throw", "draw_x", "draw_tick", "draw_circle", "hand_clap",
      "two_hand_wave", "side_boxing", "bend", "forward_kick", "side_kick",
      "jogging", "tennis_swing", "tennis_serve", "golf_swing", "pick_up_throw"};
  return n;
}

/// Action, subject and repetition from a file name `aAA_sSS_eEE...`;
/// false when the name does not follow the pattern.
inline bool parse_msr_name(const std::string& stem, int& action, int& subject, int& repetition) {
  if (stem.size() < 11 || stem[0] != 'a' || stem[3] != '_' || stem[4] != 's' || stem[7] != '_' || stem[8] != 'e')
    return false;
  for (int i : {1, 2, 5, 6, 9, 10})
    if (!std::isdigit(static_cast<unsigned char>(stem[std::size_t(i)]))) return false;
  action = std::stoi(stem.substr(1, 2));
  subject = std::stoi(stem.substr(5, 2));
  repetition = std::stoi(stem.substr(9, 2));
  return action >= 1 && subject >= 1 && repetition >= 1;
}

namespace detail {

/// All numbers of a whitespace-separated text file, 4 per line; throws
/// FileError naming the line for a bad token or a line without 4 values.
inline std::vector<float> read_rows4(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open");
  std::vector<float> v;
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const char* p = line.c_str();
    int count = 0;
    while (true) {
      while (*p && std::isspace(static_cast<unsigned char>(*p))) ++p;
      if (!*p) break;
      char* end = nullptr;
      errno = 0;
      const float x = std::strtof(p, &end);
      if (end == p)
        throw FileError(path, "line " + std::to_string(lineno) + ": not a number near '" +
                                  std::string(p).substr(0, 16) + "'");
      v.push_back(x);  // NaN and inf are kept: repair() treats them as missing joints
      ++count;
      p = end;
    }
    if (count != 0 && count != 4)
      throw FileError(path, "line " + std::to_string(lineno) + ": expected 4 values (x y z confidence), found " +
                                std::to_string(count));
  }
  if (v.empty()) throw FileError(path, "empty file: expected 20 lines of 'x y z confidence' per frame");
  if (v.size() % (4 * kMsrJoints) != 0)
    throw FileError(path, "truncated: " + std::to_string(v.size() / 4) +
                              " joint lines is not a multiple of 20 (20 joints per frame)");
  return v;
}

inline void fill_names(JointSequence& s, const std::filesystem::path& path) {
  std::string stem = path.filename().string();
  stem = stem.substr(0, stem.find('_', 8) == std::string::npos ? stem.size() : stem.find('_', 8));
  s.name = stem;
  int a = 0, sub = 0, e = 0;
  if (parse_msr_name(stem, a, sub, e)) {
    s.label = a - 1;
    s.subject = sub;
    s.repetition = e;
  }
}

}  // namespace detail

/// Reads a `*_skeleton3D.txt` file (metres). Label, subject and repetition
/// come from the name when it follows `aAA_sSS_eEE`. Throws FileError for a
/// missing, empty, malformed or truncated file. Zeros and NaN are kept as read:
/// check all_zero() and call repair() before computing features.
[[nodiscard]] inline JointSequence read_msr_real3d(const std::filesystem::path& path) {
  const auto v = detail::read_rows4(path);
  const auto T = Eigen::Index(v.size() / (4 * kMsrJoints));
  JointSequence s(kMsrJoints, T);
  for (Eigen::Index t = 0; t < T; ++t)
    for (int j = 0; j < kMsrJoints; ++j) {
      const float* r = &v[std::size_t((t * kMsrJoints + j) * 4)];
      s.point(t, j) = Eigen::Vector3f(r[0], r[1], r[2]);
      s.confidence(j, t) = r[3];
    }
  detail::fill_names(s, path);
  return s;
}

/// Reads a `*_skeleton.txt` file (u, v in the 320x240 depth map, depth in the
/// file's units) and back-projects it with `K` to metres; `depth_scale_m` is
/// metres per depth unit. The defaults reproduce the real3d files' z to 0.3 %
/// (their ratio of z to the screen depth is 0.0040). The result is in the
/// camera frame (y down), unlike the real3d files (y up).
[[nodiscard]] inline JointSequence read_msr_screen(const std::filesystem::path& path,
                                                   const Intrinsics& K = Intrinsics::kinect_qvga(),
                                                   float depth_scale_m = 0.004f) {
  const auto v = detail::read_rows4(path);
  const auto T = Eigen::Index(v.size() / (4 * kMsrJoints));
  JointSequence s(kMsrJoints, T);
  for (Eigen::Index t = 0; t < T; ++t)
    for (int j = 0; j < kMsrJoints; ++j) {
      const float* r = &v[std::size_t((t * kMsrJoints + j) * 4)];
      const float z = r[2] * depth_scale_m;
      s.point(t, j) = z > 0 ? K.back_project<float>(r[0], r[1], z) : Eigen::Vector3f::Zero();
      s.confidence(j, t) = r[3];
    }
  detail::fill_names(s, path);
  return s;
}

/// Which MSR file kind to read.
enum class MsrCoordinates { real3d, screen };

/// A loaded data set and what was left out.
struct MsrDataset {
  std::vector<JointSequence> sequences;  ///< repaired, sorted by name
  std::vector<std::string> skipped;      ///< "name: reason" for every file left out
  std::size_t filled_points = 0;         ///< joint positions repair() filled in
};

/// Reads every sequence of the data set folder (`DIR/skeleton-real3d` or
/// `DIR/skeleton-screen`) and repairs it. All-zero sequences (a13_s09_e02) and
/// sequences left without usable frames are reported in `skipped`, not
/// returned. Throws FileError when the folder is missing or a file is
/// malformed (a corrupt data set should stop an evaluation, not shrink it).
[[nodiscard]] inline MsrDataset load_msr_action3d(const std::filesystem::path& dir,
                                                  MsrCoordinates coords = MsrCoordinates::real3d,
                                                  RepairOptions repair_opt = {.min_confidence = -1.f,
                                                                              .min_known_fraction = 0.5f}) {
  const auto sub = dir / (coords == MsrCoordinates::real3d ? "skeleton-real3d" : "skeleton-screen");
  const std::string suffix = coords == MsrCoordinates::real3d ? "_skeleton3D.txt" : "_skeleton.txt";
  if (!std::filesystem::is_directory(sub)) throw FileError(sub, "not a folder (expected the MSR Action3D layout)");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(sub)) {
    const auto f = e.path().filename().string();
    if (f.size() > suffix.size() && f.compare(f.size() - suffix.size(), suffix.size(), suffix) == 0)
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw FileError(sub, "no *" + suffix + " files");
  MsrDataset ds;
  for (const auto& f : files) {
    auto s = coords == MsrCoordinates::real3d ? read_msr_real3d(f) : read_msr_screen(f);
    if (all_zero(s)) {
      ds.skipped.push_back(s.name + ": all coordinates are zero");
      continue;
    }
    try {
      ds.filled_points += repair(s, repair_opt).filled_points;
    } catch (const InputError& e) {
      ds.skipped.push_back(s.name + ": " + e.what());
      continue;
    }
    ds.sequences.push_back(std::move(s));
  }
  return ds;
}

/// Reads a split list (one `aAA_sSS_eEE` per line, e.g. splits/t3_as1_test.txt).
[[nodiscard]] inline std::vector<std::string> read_msr_split(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open split list");
  std::vector<std::string> names;
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    line.erase(std::remove_if(line.begin(), line.end(), [](unsigned char c) { return std::isspace(c); }), line.end());
    if (line.empty()) continue;
    int a, s, e;
    if (!parse_msr_name(line, a, s, e))
      throw FileError(path, "line " + std::to_string(lineno) + ": expected aAA_sSS_eEE, found '" + line + "'");
    names.push_back(line.substr(0, 11));
  }
  if (names.empty()) throw FileError(path, "empty split list");
  return names;
}

}  // namespace hamon::action
