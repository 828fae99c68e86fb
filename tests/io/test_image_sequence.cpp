#include <doctest/doctest.h>

#include <fstream>
#include <hamon/io.hpp>
#include <opencv2/imgcodecs.hpp>

#include "test_support.hpp"

using namespace hamon;

TEST_CASE("image sequence over the real Kinect frames") {
  HAMON_REQUIRE_DATA(dir, "kinect-frames");
  io::ImageSequenceSource src(dir);
  CHECK(src.size() == 3);
  int n = 0;
  double last_t = -1;
  while (auto f = src.next()) {
    ++n;
    CHECK(f->color.has_value());
    CHECK(f->intrinsics == Intrinsics::kinect_vga());
    CHECK(f->timestamp_s > last_t);
    last_t = f->timestamp_s;
  }
  CHECK(n == 3);
}

TEST_CASE("image sequence: bad folders and bad frames") {
  const auto root = test::temp_dir("io-seq");
  CHECK_THROWS_WITH_AS(io::ImageSequenceSource(root / "nope"), doctest::Contains("no such folder"), FileError);
  std::ofstream(root / "file.txt") << "x";
  CHECK_THROWS_WITH_AS(io::ImageSequenceSource(root / "file.txt"), doctest::Contains("not a folder"), FileError);
  std::filesystem::create_directories(root / "empty");
  CHECK_THROWS_WITH_AS(io::ImageSequenceSource(root / "empty"), doctest::Contains("no depth image"), FileError);

  // mismatched colour size
  const auto mis = root / "mismatch";
  std::filesystem::create_directories(mis);
  io::write_image(mis / "f0_depth.png", DepthImageMm(320, 240, 1500));
  cv::imwrite((mis / "f0_rgb.png").string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar(1, 2, 3)));
  io::ImageSequenceSource s1(mis);
  CHECK_THROWS_WITH_AS(s1.next(), doctest::Contains("expected the depth size 320x240"), FileError);
  CHECK_FALSE(s1.next().has_value());  // the bad frame was consumed; the source ends cleanly

  // a corrupt frame between good ones, and intrinsics from JSON
  const auto seq = root / "seq";
  std::filesystem::create_directories(seq);
  io::write_image(seq / "a_depth.png", DepthImageMm(320, 240, 1500));
  std::ofstream(seq / "b_depth.png") << "garbage";
  io::write_image(seq / "c_depth.png", DepthImageMm(320, 240, 1600));
  std::ofstream(seq / "intrinsics.json") << R"({"preset": "kinect_qvga"})";
  io::ImageSequenceSource s2(seq);
  CHECK(s2.size() == 3);
  CHECK(s2.next()->intrinsics == Intrinsics::kinect_qvga());
  CHECK_THROWS_WITH_AS(s2.next(), doctest::Contains("b_depth.png"), FileError);
  CHECK(s2.next()->depth_mm(0, 0) == 1600);

  std::ofstream(seq / "intrinsics.json") << R"({"fx": 1, "fy": "x"})";
  CHECK_THROWS_WITH_AS(io::ImageSequenceSource{seq}, doctest::Contains("'fy'"), FileError);
  std::ofstream(seq / "intrinsics.json") << R"({"fx": 300, "fy": 300, "cx": 160, "cy": 120, "width": 640, "height": 480})";
  io::ImageSequenceSource s3(seq);
  CHECK_THROWS_WITH_AS(s3.next(), doctest::Contains("intrinsics are for 640x480"), FileError);
  std::ofstream(seq / "intrinsics.json") << "{ not json";
  CHECK_THROWS_WITH_AS(io::ImageSequenceSource{seq}, doctest::Contains("not valid JSON"), FileError);
  CHECK_THROWS_AS(io::intrinsics_preset("kinect_v9"), ConfigError);
}

TEST_CASE("image sequence: depth and colour files pair by name, any case and extension") {
  int n = 0;
  CHECK(io::detail::erase_words("Frame_Colour_01.PNG", std::array<std::string_view, 3>{"colour", "color", "rgb"}, n) == "Frame__01.PNG");
  CHECK(n == 1);
  CHECK(io::detail::erase_words("depthdepth.png", std::array<std::string_view, 1>{"depth"}, n) == ".png");
  CHECK(n == 2);
  CHECK(io::detail::erase_words("frame.png", std::array<std::string_view, 1>{"depth"}, n) == "frame.png");
  CHECK(n == 0);
  CHECK(io::detail::has_image_extension("a.TIFF"));
  CHECK(io::detail::has_image_extension("a.jpeg"));
  CHECK_FALSE(io::detail::has_image_extension("depth.txt"));
  CHECK_FALSE(io::detail::has_image_extension("depth_png"));

  const auto dir = test::temp_dir("io-seq-pairs");
  io::write_image(dir / "0001_Depth.png", DepthImageMm(8, 6, 1000));
  cv::imwrite((dir / "0001_RGB.png").string(), cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3)));
  io::write_image(dir / "0002_depth.png", DepthImageMm(8, 6, 1100));
  cv::imwrite((dir / "0002_colour.jpg").string(), cv::Mat(6, 8, CV_8UC3, cv::Scalar(4, 5, 6)));
  io::write_image(dir / "0003_depth.png", DepthImageMm(8, 6, 1200));  // no colour partner
  std::ofstream(dir / "notes_depth.txt") << "not an image";
  io::ImageSequenceOptions o;
  o.intrinsics = Intrinsics{10, 10, 3.5, 2.5, 8, 6};
  io::ImageSequenceSource src(dir, o);
  REQUIRE(src.size() == 3);
  const auto f1 = src.next(), f2 = src.next(), f3 = src.next();
  REQUIRE((f1 && f2 && f3));
  CHECK(f1->color.has_value());
  CHECK(f2->color.has_value());
  CHECK_FALSE(f3->color.has_value());
  CHECK(f3->depth_mm(0, 0) == 1200);
  o.require_color = true;
  CHECK_THROWS_WITH_AS(io::ImageSequenceSource(dir, o), doctest::Contains("no colour image"), FileError);
}
