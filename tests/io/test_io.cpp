#include <doctest/doctest.h>

#include <fstream>
#include <hamon/io.hpp>
#include <opencv2/imgcodecs.hpp>

#include "test_support.hpp"

using namespace hamon;

TEST_CASE("cv::Mat adaptors view the same pixels") {
  cv::Mat m(4, 6, CV_16UC1, cv::Scalar(3));
  m.at<std::uint16_t>(2, 5) = 900;
  auto v = io::view_of<const std::uint16_t>(m);
  CHECK(v.width() == 6);
  CHECK(v.height() == 4);
  CHECK(v(5, 2) == 900);
  CHECK(v.data() == reinterpret_cast<const std::uint16_t*>(m.data));
  cv::Mat roi = m(cv::Rect(4, 1, 2, 2));
  auto rv = io::view_of<const std::uint16_t>(roi);
  CHECK(rv.stride() == 6);
  CHECK(rv(1, 1) == 900);
  CHECK_THROWS_AS(io::view_of<const float>(m), InputError);
  DepthImageMm img(3, 2, 11);
  cv::Mat back = io::mat_of(img);
  CHECK(back.type() == CV_16UC1);
  CHECK(back.at<std::uint16_t>(1, 2) == 11);
  CHECK(reinterpret_cast<std::uint16_t*>(back.data) == img.data());
}

TEST_CASE("depth files: round trip and every kind of bad file") {
  const auto dir = test::temp_dir("io-depth");
  DepthImageMm d(8, 6, 0);
  d(3, 2) = 1234;
  d(7, 5) = 65000;
  io::write_image(dir / "ok_depth.png", d);
  const auto back = io::read_depth_mm(dir / "ok_depth.png");
  CHECK(back.pixels() == d.pixels());

  CHECK_THROWS_WITH_AS(io::read_depth_mm(dir / "missing.png"), doctest::Contains("missing.png: no such file"), FileError);
  CHECK_THROWS_WITH_AS(io::read_depth_mm(dir), doctest::Contains("is a folder"), FileError);
  {
    std::ofstream(dir / "text.png") << "this is not an image";
  }
  CHECK_THROWS_WITH_AS(io::read_depth_mm(dir / "text.png"), doctest::Contains("not a readable image"), FileError);
  // a truncated PNG
  {
    std::ifstream in(dir / "ok_depth.png", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(dir / "cut.png", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  CHECK_THROWS_AS(io::read_depth_mm(dir / "cut.png"), FileError);
  cv::imwrite((dir / "eight.png").string(), cv::Mat(6, 8, CV_8UC1, cv::Scalar(9)));
  CHECK_THROWS_WITH_AS(io::read_depth_mm(dir / "eight.png"), doctest::Contains("8-bit"), FileError);
  cv::imwrite((dir / "colour.png").string(), cv::Mat(6, 8, CV_8UC3, cv::Scalar(9, 9, 9)));
  CHECK_THROWS_WITH_AS(io::read_depth_mm(dir / "colour.png"), doctest::Contains("channels"), FileError);
  io::write_image(dir / "zero.png", DepthImageMm(8, 6, 0));
  CHECK_THROWS_WITH_AS(io::read_depth_mm(dir / "zero.png"), doctest::Contains("no pixel has a depth"), InputError);
  // float metres with NaN: NaN becomes no reading, an all-NaN image is an error
  cv::Mat f(6, 8, CV_32FC1, cv::Scalar(std::nanf("")));
  cv::imwrite((dir / "nan.tiff").string(), f);
  CHECK_THROWS_AS(io::read_depth_mm(dir / "nan.tiff"), InputError);
  f.at<float>(1, 1) = 2.5f;
  cv::imwrite((dir / "metres.tiff").string(), f);
  const auto m = io::read_depth_mm(dir / "metres.tiff");
  CHECK(m(1, 1) == 2500);
  CHECK(m(0, 0) == 0);
}

TEST_CASE("real Kinect frames: depth range and back-projected cloud") {
  HAMON_REQUIRE_DATA(dir, "kinect-frames");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const auto name = e.path().filename().string();
    if (name.find("_depth.tiff") == std::string::npos) continue;
    ++files;
    const auto depth = io::read_depth_mm(e.path());
    CHECK(depth.width() == 640);
    CHECK(depth.height() == 480);
    const auto valid = count_valid_depth(depth);
    CHECK(valid > depth.size() / 2);  // a Kinect sees most of an indoor scene
    std::uint16_t lo = 65535, hi = 0;
    for (auto z : depth.pixels())
      if (z) {
        lo = std::min(lo, z);
        hi = std::max(hi, z);
      }
    CHECK(lo >= 400);   // the Kinect's minimum range
    CHECK(hi <= 10000); // and its maximum
    const auto pc = back_project(depth.view(), Intrinsics::kinect_vga());
    CHECK(std::size_t(pc.points.cols()) == valid);
    CHECK(pc.points.allFinite());
    const Eigen::Vector3f centroid = pc.points.rowwise().mean();
    CHECK(centroid.z() > 0.5f);
    CHECK(centroid.z() < 6.0f);
    CHECK(std::abs(centroid.x()) < 2.0f);
    const auto rgb = io::read_color(std::filesystem::path(e.path()).replace_filename(
        std::string(name).replace(name.find("_depth"), 6, "_rgb")));
    CHECK(rgb.width() == 640);
  }
  CHECK(files == 3);
}

TEST_CASE("pictures: colour map, mask overlay and skeleton") {
  DepthImageMm d(40, 30, 0);
  d(5, 5) = 600;
  d(6, 5) = 4900;
  auto pic = io::depth_colormap(d.view());
  CHECK(pic(0, 0) == Rgb8{0, 0, 0});
  CHECK_FALSE(pic(5, 5) == pic(6, 5));
  Mask m(40, 30, 0);
  m(0, 0) = 1;
  io::overlay_mask(pic.view(), m.view(), {0, 255, 0}, 1.0f);
  CHECK(pic(0, 0) == Rgb8{0, 255, 0});
  Skeleton s;
  const auto K = Intrinsics::kinect_vga().scaled(40.0 / 640.0);
  s[Joint::torso] = {0, 0, 2};
  s[Joint::neck] = {0, -0.5f, 2};
  s.confidence_of(Joint::torso) = s.confidence_of(Joint::neck) = 1;
  ColorImage canvas(40, 30);
  io::draw_skeleton(canvas.view(), s, K, {255, 0, 0}, 1);
  int red = 0;
  for (auto p : canvas.pixels()) red += p.r > 100;
  CHECK(red > 3);
}

TEST_CASE("pictures: an annotated frame has the mask, the skeleton and the text") {
  const auto K = Intrinsics::kinect_vga().scaled(80.0 / 640.0);
  DepthImageMm d(80, 60, 3000);
  Mask m(80, 60, 0);
  for (int v = 40; v < 60; ++v)
    for (int u = 60; u < 80; ++u) m(u, v) = 255;
  Skeleton s;
  s[Joint::torso] = {0, 0, 2};
  s[Joint::neck] = {0, -0.5f, 2};
  s.confidence_of(Joint::torso) = s.confidence_of(Joint::neck) = 1;
  const auto plain = io::annotated_frame(d.view(), K);
  const auto full = io::annotated_frame(d.view(), K, m.view(), &s, {"one", "two"});
  REQUIRE(full.width() == 80);
  REQUIRE(full.height() == 60);
  auto whiter = [&](int u, int v) { return full(u, v).r + full(u, v).g + full(u, v).b > plain(u, v).r + plain(u, v).g + plain(u, v).b; };
  CHECK(whiter(70, 50));         // under the mask
  CHECK_FALSE(whiter(20, 50));   // not under it, no skeleton, no text there
  int green = 0, changed_top = 0;
  for (int v = 0; v < 60; ++v)
    for (int u = 0; u < 80; ++u) {
      const auto p = full(u, v);
      green += p.g > 200 && p.r < 120 && p.b < 120;
      if (v < 34 && u < 40) changed_top += !(p == plain(u, v));
    }
  CHECK(green > 3);         // the skeleton
  CHECK(changed_top > 20);  // two lines of text
  CHECK_THROWS_AS((void)io::annotated_frame(d.view(), K, Mask(8, 8, 0).view()), InputError);
}

TEST_CASE("writers: JSON lines and PLY") {
  const auto dir = test::temp_dir("io-writers");
  {
    io::JsonLinesWriter w(dir / "out.jsonl");
    Skeleton s;
    s[Joint::head] = {1, 2, 3};
    w.write({{"frame", 0}, {"skeleton", io::to_json(s)}});
    w.write({{"frame", 1}});
    CHECK(w.count() == 2);
  }
  std::ifstream in(dir / "out.jsonl");
  std::string line;
  std::getline(in, line);
  const auto j = nlohmann::json::parse(line);
  CHECK(j["skeleton"]["head"][2].get<double>() == 3.0);
  Cloudf pts(3, 2);
  pts << 0, 1, 2, 3, 4, 5;
  io::write_ply(dir / "c.ply", pts);
  CHECK(std::filesystem::file_size(dir / "c.ply") > 24);
  CHECK_THROWS_AS(io::JsonLinesWriter("/proc/hamon/forbidden.jsonl"), std::exception);
}

TEST_CASE("synthetic source: a person-sized object crosses a room") {
  io::SyntheticSourceOptions opt;
  opt.frames = 3;
  io::SyntheticSource src(opt);
  int n = 0;
  std::vector<double> person_u;
  while (auto f = src.next()) {
    ++n;
    CHECK(f->depth_mm.width() == 320);
    CHECK(count_valid_depth(f->depth_mm) > f->depth_mm.size() * 9 / 10);
    // the capsule is the nearest thing on the image row through its middle
    const int v = 120;
    int best_u = 0;
    for (int u = 0; u < 320; ++u)
      if (f->depth_mm(u, v) && f->depth_mm(u, v) < f->depth_mm(best_u, v)) best_u = u;
    person_u.push_back(best_u);
  }
  CHECK(n == 3);
  CHECK(person_u.front() < person_u.back());  // it walks left to right
  opt.frames = -1;
  CHECK_THROWS_AS(io::SyntheticSource{opt}, ConfigError);
}

TEST_CASE("intrinsics files: values, presets, and bad files as FileErrors") {
  const auto dir = test::temp_dir("io-intrinsics");
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  };
  const auto good = write("k.json", R"({"fx": 525, "fy": 526, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480})");
  const Intrinsics K = io::read_intrinsics(good);
  CHECK(K.fy == 526);
  CHECK(K.width == 640);
  CHECK(io::read_intrinsics(write("p.json", R"({"preset": "kinect_qvga"})")) == Intrinsics::kinect_qvga());
  CHECK_THROWS_WITH_AS(io::read_intrinsics(write("w.json", R"({"fx": 525, "fy": 525, "cx": 1, "cy": 1, "width": 1e300, "height": 480})")),
                       doctest::Contains("width"), FileError);
  CHECK_THROWS_AS(io::read_intrinsics(write("h.json", R"({"fx": 525, "fy": 525, "cx": 1, "cy": 1, "width": 640, "height": 480.5})")), FileError);
  CHECK_THROWS_AS(io::read_intrinsics(write("f.json", R"({"fx": 525, "fy": 525, "cx": 1, "cy": 1, "width": 640})")), FileError);
  CHECK_THROWS_AS(io::read_intrinsics(dir / "missing.json"), FileError);
  // An unknown preset is a ConfigError (a hamon::Error) naming it.
  CHECK_THROWS_WITH_AS(io::read_intrinsics(write("u.json", R"({"preset": "nope"})")), doctest::Contains("nope"), ConfigError);
  const auto n = test::check_corruptions(good, [](const auto& p) { (void)io::read_intrinsics(p); }, 64, 512);
  CHECK(n.truncated_loaded == 0);
  CHECK(n.changed > n.changed_loaded);
}

TEST_CASE("corrupted depth PNG and TIFF files: FileErrors, never a crash") {
  const auto dir = test::temp_dir("io-depth-corrupt");
  DepthImageMm d(40, 30, 0);
  for (int v = 0; v < 30; ++v)
    for (int u = 0; u < 40; ++u) d(u, v) = std::uint16_t(500 + 37 * u + 91 * v);
  io::write_image(dir / "d.png", d);
  // libpng reads what it can of a damaged file; hamon must return an image
  // of some size or a FileError, never crash or let an OpenCV exception out.
  io::write_image(dir / "d.tiff", d);
  test::CorruptionCounts n, t;
  {
    const test::SilencedStderr quiet;  // libpng prints "Read Error" for each
    n = test::check_corruptions(dir / "d.png", [](const auto& p) { (void)io::read_depth_mm(p); }, 64, 256);
    t = test::check_corruptions(dir / "d.tiff", [](const auto& p) { (void)io::read_depth_mm(p); }, 64, 256);
  }
  CHECK(n.truncated > 0);
  CHECK(n.changed > 0);
  CHECK(t.truncated > 0);
}
