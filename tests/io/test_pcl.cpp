#include <doctest/doctest.h>

#include <fstream>
#include <hamon/io/pcl_cloud.hpp>
#include <pcl/io/pcd_io.h>

#include "test_support.hpp"

using namespace hamon;

TEST_CASE("PCD reading of the real table-top scenes, with zero-copy views") {
  HAMON_REQUIRE_DATA(dir, "osd-tabletop");
  auto cloud = io::read_pcd<pcl::PointXYZRGBA>(dir / "learn0.pcd");
  CHECK(cloud->width == 640);
  CHECK(cloud->height == 480);
  auto view = io::xyz_view(*cloud);
  CHECK(view.cols() == Eigen::Index(cloud->size()));
  std::size_t i = 0;
  while (!std::isfinite(cloud->points[i].x)) ++i;
  CHECK(view(0, Eigen::Index(i)) == cloud->points[i].x);
  CHECK(view.data() == &cloud->points[0].x);  // no copy
  const auto finite = io::to_cloud(*cloud);
  CHECK(finite.cols() > 100000);
  CHECK(finite.allFinite());
}

TEST_CASE("PCD errors name the file") {
  const auto dir = test::temp_dir("pcd");
  CHECK_THROWS_WITH_AS(io::read_pcd<pcl::PointXYZ>(dir / "none.pcd"), doctest::Contains("none.pcd"), FileError);
  std::ofstream(dir / "bad.pcd") << "VERSION .7\nFIELDS x y\nnonsense";
  CHECK_THROWS_AS(io::read_pcd<pcl::PointXYZ>(dir / "bad.pcd"), FileError);
}

TEST_CASE("corrupted PCD files, ASCII and binary: FileErrors, never a crash") {
  const auto dir = test::temp_dir("pcd-corrupt");
  pcl::PointCloud<pcl::PointXYZRGBA> c;
  c.width = 12;
  c.height = 8;
  c.resize(96);
  for (std::size_t i = 0; i < c.size(); ++i) {
    c[i].x = 0.01f * float(i % 12), c[i].y = 0.01f * float(i / 12), c[i].z = 1.0f + 0.001f * float(i);
    c[i].rgba = 0xff102030u + std::uint32_t(i);
  }
  REQUIRE(pcl::io::savePCDFileASCII((dir / "a.pcd").string(), c) == 0);
  REQUIRE(pcl::io::savePCDFileBinary((dir / "b.pcd").string(), c) == 0);
  REQUIRE(pcl::io::savePCDFileBinaryCompressed((dir / "z.pcd").string(), c) == 0);
  const auto read = [](const auto& p) { (void)io::read_pcd<pcl::PointXYZRGBA>(p); };
  for (const char* f : {"a.pcd", "b.pcd", "z.pcd"}) REQUIRE(io::read_pcd<pcl::PointXYZRGBA>(dir / f)->size() == 96);
  test::CorruptionCounts a, b, z;
  {
    const test::SilencedStderr quiet;  // PCL prints its own complaint for each
    a = test::check_corruptions(dir / "a.pcd", read, 64, 512);
    b = test::check_corruptions(dir / "b.pcd", read, 64, 512);
    z = test::check_corruptions(dir / "z.pcd", read, 64, 512);
  }
  CHECK(a.truncated_loaded <= 2);  // a cut inside the last number or of the final newline
  CHECK(b.truncated_loaded == 0);  // binary data cut short
  CHECK(z.truncated_loaded == 0);
  CHECK(a.changed > a.changed_loaded);
  // Before check_pcd_header, PCL itself crashed on these.
  const auto write = [&](const std::string& text) {
    std::ofstream(dir / "h.pcd", std::ios::binary | std::ios::trunc) << text;
    return dir / "h.pcd";
  };
  CHECK_THROWS_WITH_AS(io::read_pcd<pcl::PointXYZ>(write("")), doctest::Contains("empty"), FileError);
  CHECK_THROWS_WITH_AS(io::read_pcd<pcl::PointXYZ>(write("# .PCD v0.7\nVERSION 0.7\nFIE")), doctest::Contains("line 3"), FileError);
  CHECK_THROWS_WITH_AS(io::read_pcd<pcl::PointXYZ>(write("VERS ON 0.7\nFIELDS x y z\n")), doctest::Contains("unknown key"), FileError);
  CHECK_THROWS_WITH_AS(io::read_pcd<pcl::PointXYZ>(write("VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n")),
                       doctest::Contains("differ in number"), FileError);
  CHECK_THROWS_WITH_AS(io::read_pcd<pcl::PointXYZ>(write("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n12345678")),
                       doctest::Contains("truncated"), FileError);
  CHECK(io::read_pcd<pcl::PointXYZ>(write("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n"))->size() == 2);
}
