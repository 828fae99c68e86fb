#include <doctest/doctest.h>

#include <fstream>
#include <hamon/io/openni2_source.hpp>

#include "test_support.hpp"

using namespace hamon;

TEST_CASE("OpenNI2: a missing recording is a FileError") {
  CHECK_THROWS_WITH_AS(io::OpenNI2Source("/nonexistent/recording.oni"), doctest::Contains("no such OpenNI2 recording"),
                       FileError);
}

TEST_CASE("OpenNI2: a corrupt recording gives an error, not a crash") {
  const auto dir = test::temp_dir("oni");
  std::ofstream(dir / "bad.oni") << "definitely not an ONI file";
  CHECK_THROWS_AS(io::OpenNI2Source((dir / "bad.oni").string()), Error);
}

TEST_CASE("OpenNI2: no device connected is a DeviceError") {
  // CI machines have no depth camera; where one is plugged in, it opens.
  try {
    io::OpenNI2Source src;
    Frame f;
    const auto st = src.next(f);
    CHECK((st == FrameStatus::ok || st == FrameStatus::timeout));
  } catch (const DeviceError& e) {
    CHECK(std::string(e.what()).find("OpenNI2") != std::string::npos);
  }
  CHECK_THROWS_AS(io::OpenNI2Source("bogus://no-such-device"), DeviceError);
}
