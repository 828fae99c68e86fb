#include <doctest/doctest.h>

#include <fstream>
#include <hamon/io/pcl_cloud.hpp>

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
