#pragma once
/// \file
/// Laser leg data from ROS bags (seed 3.6): LaserScan messages as
/// detect::Scan2D, and the annotated leg bags of Leigh et al. (topic
/// `/training_scan` with the leg positions of `/leg_cluster_positions`).
#include <string>
#include <vector>

#include "hamon/detect/leg_scan.hpp"
#include "hamon/io/rosbag.hpp"

namespace hamon::io {

/// A LaserScan message as a Scan2D, stamped with `time_s` (seconds).
inline detect::Scan2D to_scan2d(const LaserScanMsg& m, double time_s) {
  detect::Scan2D s;
  s.stamp_s = time_s;
  s.angle_min = m.angle_min;
  s.angle_increment = m.angle_increment;
  s.range_min = m.range_min;
  s.range_max = m.range_max;
  s.ranges = m.ranges;
  return s;
}

/// All scans of a LaserScan topic, in time order (header stamps when set, else receive times).
inline std::vector<detect::Scan2D> read_scans(RosBag& bag, const std::string& topic) {
  std::vector<detect::Scan2D> out;
  for (const auto& s : bag.read_laser_scans(topic))
    out.push_back(to_scan2d(s.msg, s.msg.header.stamp.sec ? s.msg.header.stamp.seconds() : s.time.seconds()));
  return out;
}

/// Scans with their annotated leg positions (laser frame, metres).
struct AnnotatedScan {
  detect::Scan2D scan;
  std::vector<Eigen::Vector2d> legs;
};

/// Reads an annotated positive bag: the i-th /training_scan message pairs with
/// the i-th /leg_cluster_positions message (they are written in pairs; the
/// pose arrays carry no stamp). Throws FileError when the counts differ.
inline std::vector<AnnotatedScan> read_annotated_leg_bag(const std::filesystem::path& path, const std::string& scan_topic = "/training_scan",
                                                         const std::string& legs_topic = "/leg_cluster_positions") {
  RosBag bag(path);
  const auto scans = bag.read_laser_scans(scan_topic);
  const auto legs = bag.read_pose_arrays(legs_topic);
  if (scans.size() != legs.size())
    throw FileError(path, std::to_string(scans.size()) + " scans but " + std::to_string(legs.size()) + " leg annotations: cannot pair them");
  std::vector<AnnotatedScan> out;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    AnnotatedScan a{to_scan2d(scans[i].msg, scans[i].msg.header.stamp.seconds()), {}};
    for (const auto& p : legs[i].msg.poses) a.legs.emplace_back(p.position.x(), p.position.y());
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace hamon::io
