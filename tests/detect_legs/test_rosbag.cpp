// The ROS1 bag v2 reader on the real leg bags, on bags written here, and on
// truncated and corrupted copies.
#include <fstream>
#include <iterator>

#include "bag_writer.hpp"
#include "hamon/core/random.hpp"
#include "hamon/io/rosbag.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::io;

namespace {
std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
std::filesystem::path write_bytes(const std::filesystem::path& p, const std::string& b) {
  std::ofstream(p, std::ios::binary) << b;
  return p;
}
// Reads everything a user would; returns the number of scans.
std::size_t read_all(const std::filesystem::path& p) {
  RosBag bag(p);
  std::size_t n = 0;
  for (const auto& c : bag.connections())
    if (c.type == "sensor_msgs/LaserScan") n += bag.read_laser_scans(c.topic).size();
    else if (c.type == "geometry_msgs/PoseArray") n += bag.read_pose_arrays(c.topic).size();
  return n;
}
}  // namespace

TEST_CASE("rosbag: bags written here, uncompressed and bz2; lz4 refused clearly") {
  const auto dir = test::temp_dir("rosbag-synth");
  for (const std::string comp : {"none", "bz2"}) {
    RosBag bag(write_bytes(dir / ("b_" + comp + ".bag"), test::make_bag(5, comp)));
    REQUIRE(bag.connections().size() == 1);
    CHECK(bag.connections()[0].topic == "/scan");
    CHECK(bag.message_counts().at("/scan") == 5);
    const auto scans = bag.read_laser_scans("/scan");
    REQUIRE(scans.size() == 5);
    CHECK(scans[3].msg.header.seq == 3);
    CHECK(scans[3].msg.header.frame_id == "laser");
    CHECK(scans[3].msg.header.stamp.sec == 103);
    CHECK(scans[3].time.sec == 1000);
    CHECK(scans[3].time.nsec == 3);
    CHECK(scans[3].msg.ranges == std::vector<float>{1.3f, 2.f, 3.f});
    CHECK(scans[3].msg.angle_increment == 0.01f);
    CHECK(scans[3].msg.range_max == 20.f);
    CHECK_THROWS_WITH_AS(bag.read_pose_arrays("/scan"), doctest::Contains("expected geometry_msgs/PoseArray"), FileError);
    CHECK_THROWS_WITH_AS(bag.read_laser_scans("/nothing"), doctest::Contains("no topic"), FileError);
  }
#if !defined(HAMON_ROSBAG_LZ4)
  RosBag lz(write_bytes(dir / "lz4.bag", test::make_bag(2, "lz4")));
  CHECK_THROWS_WITH_AS(lz.read_laser_scans("/scan"), doctest::Contains("lz4"), FileError);
#endif
  RosBag weird(write_bytes(dir / "zstd.bag", test::make_bag(2, "zstd")));
  CHECK_THROWS_WITH_AS(weird.read_laser_scans("/scan"), doctest::Contains("unknown chunk compression"), FileError);
  CHECK_THROWS_WITH_AS(RosBag(write_bytes(dir / "v1.bag", "#ROSBAG V1.2\nxxxxxxxxxxxxxxxx")), doctest::Contains("version"), FileError);
  CHECK_THROWS_WITH_AS(RosBag(write_bytes(dir / "png.bag", "\x89PNG\r\n\x1a\n0000000000000")), doctest::Contains("not a ROS bag"), FileError);
  CHECK_THROWS_AS(RosBag(dir / "absent.bag"), FileError);
}

TEST_CASE("rosbag: truncated and corrupted copies give FileError, never a crash or hang") {
  const auto dir = test::temp_dir("rosbag-bad");
  for (const std::string comp : {"none", "bz2"}) {
    const std::string good = test::make_bag(20, comp);
    REQUIRE(read_all(write_bytes(dir / "good.bag", good)) == 20);
    for (std::size_t cut = 0; cut < good.size(); cut += std::max<std::size_t>(1, good.size() / 97))
      CHECK_THROWS_AS(read_all(write_bytes(dir / "cut.bag", good.substr(0, cut))), FileError);
    Rng rng(comp == "none" ? 1 : 2);
    int errors = 0;
    for (int trial = 0; trial < 300; ++trial) {
      std::string bad = good;
      for (int k = 0; k < 3; ++k) bad[std::size_t(rng.uniform_int(13, std::int64_t(bad.size()) - 1))] = char(rng.uniform_int(0, 255));
      try {
        read_all(write_bytes(dir / "bad.bag", bad));
      } catch (const FileError&) {
        ++errors;
      }
    }
    MESSAGE(comp << ": " << errors << " of 300 corrupted copies were rejected (the others changed only payload bytes)");
    CHECK(errors > 0);
  }
}

TEST_CASE("rosbag: the real laser leg bags") {
  HAMON_REQUIRE_DATA(dir, "laser-legs");
  {
    RosBag bag(dir / "positive_2_extracted.bag");
    CHECK(bag.topic_type("/training_scan") == "sensor_msgs/LaserScan");
    CHECK(bag.topic_type("/leg_cluster_positions") == "geometry_msgs/PoseArray");
    CHECK(bag.topic_type("/visualization_marker_array") == "visualization_msgs/MarkerArray");
    const auto scans = bag.read_laser_scans("/training_scan");
    const auto legs = bag.read_pose_arrays("/leg_cluster_positions");
    CHECK(scans.size() == 83);
    CHECK(legs.size() == scans.size());
    CHECK(scans[0].msg.ranges.size() == 768);
    CHECK(scans[0].msg.header.frame_id == "right_laser");
    CHECK(scans[0].msg.angle_increment == doctest::Approx(0.00614).epsilon(0.01));
    for (std::size_t i = 1; i < scans.size(); ++i) CHECK(scans[i - 1].time <= scans[i].time);
    // annotated legs lie within the scan's field of view and range
    for (const auto& a : legs)
      for (const auto& p : a.msg.poses) {
        CHECK(p.position.head<2>().norm() < 11.0);
        CHECK(std::abs(std::atan2(p.position.y(), p.position.x())) < 2.36);
      }
  }
  {
    RosBag bag(dir / "negative_2.bag");
    const auto counts = bag.message_counts();
    CHECK(counts.at("/left_scan") == 435);
    CHECK(counts.at("/rear_scan") == 435);
    CHECK(counts.at("/right_scan") == 434);
    CHECK(bag.read_laser_scans("/rear_scan").front().msg.header.frame_id == "rear_laser");
  }
  // truncated copies of a real bag
  const auto tmp = test::temp_dir("rosbag-real");
  const std::string good = read_bytes(dir / "positive_2_extracted.bag");
  for (double f : {0.0, 0.001, 0.01, 0.3, 0.9, 0.999})
    CHECK_THROWS_AS(read_all(write_bytes(tmp / "cut.bag", good.substr(0, std::size_t(f * double(good.size()))))), FileError);
}
