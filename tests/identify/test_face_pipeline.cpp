// The face pipeline on real faces: landmarks on a detected face, embedding
// distances on ORL, and the bad inputs of the issue.
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hamon/identify/face_encoder.hpp"
#include "hamon/io/image_file.hpp"
#include "identify_test_support.hpp"

using namespace hamon;
using namespace hamon::identify;
namespace fs = std::filesystem;

namespace {
const FaceEncoder& encoder(const fs::path& dir, bool fallback) {
  static FaceEncoder* with = nullptr;
  static FaceEncoder* without = nullptr;
  FaceEncoderOptions o;
  o.whole_image_fallback = fallback;
  auto*& e = fallback ? with : without;
  if (!e) e = new FaceEncoder(dir, o);  // loaded once for the whole test run
  return *e;
}
Image<std::uint8_t> orl(const fs::path& root, int subject, int image) {
  cv::Mat m = cv::imread((root / ("s" + std::to_string(subject)) / (std::to_string(image) + ".pgm")).string(),
                         cv::IMREAD_GRAYSCALE);
  REQUIRE(!m.empty());
  return io::image_from<std::uint8_t>(m);
}
}  // namespace

TEST_CASE("landmarks of a detected face sit on the face in the right layout") {
  HAMON_REQUIRE_FACE_MODELS(dir);
  const fs::path photo = dir / "samples" / "sample4.jpg";
  if (!fs::exists(photo)) {
    MESSAGE("skipped: " << photo.string() << " absent");
    return;
  }
  // A 640-pixel-wide copy keeps the test quick.
  const ColorImage full = io::read_color(photo);
  cv::Mat small;
  cv::resize(io::mat_of(full.view()), small, cv::Size(640, full.height() * 640 / full.width()), 0, 0, cv::INTER_AREA);
  const ColorImage img = io::image_from<Rgb8>(small);
  const auto obs = encoder(dir, false)(img.view());
  REQUIRE(obs.ok());
  CHECK(obs.box.view != FaceView::whole_image);
  const auto& l = obs.landmarks;
  const auto a = FaceAnchors::of(l);
  // Eyes level-ish and apart, mouth below both, nose tip between eyes and mouth.
  const float eye_gap = (a.image_right_eye - a.image_left_eye).norm();
  CHECK(eye_gap > 0.25f * float(obs.box.width));
  CHECK(eye_gap < 0.8f * float(obs.box.width));
  CHECK(a.image_left_eye.x() < a.image_right_eye.x());
  CHECK(a.mouth.y() > a.image_left_eye.y() + 0.5f * eye_gap);
  CHECK(a.mouth.y() > a.image_right_eye.y() + 0.5f * eye_gap);
  CHECK(l[30].y() > 0.5f * (a.image_left_eye.y() + a.image_right_eye.y()));
  CHECK(l[30].y() < a.mouth.y());
  // The mouth and the eyes lie inside the detector box (grown by a quarter).
  const float x0 = obs.box.x - 0.25f * obs.box.width, x1 = obs.box.x + 1.25f * obs.box.width;
  const float y0 = obs.box.y - 0.25f * obs.box.height, y1 = obs.box.y + 1.25f * obs.box.height;
  for (int i : {36, 45, 48, 54, 30})
    CHECK((l[i].x() > x0 && l[i].x() < x1 && l[i].y() > y0 && l[i].y() < y1));
  CHECK(obs.aligned.width() == 150);
  CHECK(obs.embedding.norm() > 0.5f);
  CHECK(obs.embedding.norm() < 2.5f);
}

TEST_CASE("profile faces: the profile cascade on the image and its mirror") {
  HAMON_REQUIRE_FACE_MODELS(dir);
  const fs::path photo = dir / "samples" / "sample2.jpg";  // a face turned aside
  if (!fs::exists(photo)) {
    MESSAGE("skipped: " << photo.string() << " absent");
    return;
  }
  const ColorImage img = io::read_color(photo);
  const FaceDetector det;
  const auto boxes = det.detect(img.view());
  int profiles = 0;
  for (const auto& b : boxes) profiles += b.view == FaceView::profile_left || b.view == FaceView::profile_right;
  CHECK(profiles >= 1);
  // The mirror image swaps the sides of the profile detections.
  cv::Mat flipped;
  cv::flip(io::mat_of(img.view()), flipped, 1);
  const ColorImage mirror = io::image_from<Rgb8>(flipped);
  int left = 0, right = 0, left_m = 0, right_m = 0;
  for (const auto& b : boxes) left += b.view == FaceView::profile_left, right += b.view == FaceView::profile_right;
  for (const auto& b : det.detect(mirror.view()))
    left_m += b.view == FaceView::profile_left, right_m += b.view == FaceView::profile_right;
  CHECK(left == right_m);
  CHECK(right == left_m);
  // Steps b-d from a box found elsewhere (the integrated pipeline's path).
  FaceObservation obs;
  obs.box = *det.largest(img.view());
  encoder(dir, false).encode_in_box(img.view(), obs);
  CHECK(obs.ok());
  CHECK(obs.embedding.allFinite());
}

TEST_CASE("ORL: embeddings of one person are closer than those of different people") {
  HAMON_REQUIRE_FACE_MODELS(dir);
  HAMON_REQUIRE_DATA(root, "faces/orl");
  const bool quick = std::getenv("HAMON_SANITIZED") != nullptr;
  const int people = quick ? 3 : 6, shots = 3;
  std::vector<std::vector<FaceEmbedding>> e(people);
  for (int p = 0; p < people; ++p)
    for (int k = 0; k < shots; ++k) {
      const auto obs = encoder(dir, true)(orl(root, 1 + 6 * p, 1 + 3 * k).view());
      REQUIRE(obs.ok());
      CHECK(obs.embedding.allFinite());
      CHECK(obs.embedding.norm() > 0.5f);
      CHECK(obs.embedding.norm() < 2.5f);
      e[std::size_t(p)].push_back(obs.embedding);
    }
  double same = 0, other = 0;
  int ns = 0, no = 0, nn_ok = 0, nn_n = 0;
  for (int p = 0; p < people; ++p)
    for (int a = 0; a < shots; ++a) {
      float best_same = 1e9f, best_other = 1e9f;
      for (int q = 0; q < people; ++q)
        for (int b = 0; b < shots; ++b) {
          if (p == q && a == b) continue;
          const float d = (e[std::size_t(p)][std::size_t(a)] - e[std::size_t(q)][std::size_t(b)]).norm();
          if (p == q) {
            same += d, ++ns;
            best_same = std::min(best_same, d);
          } else {
            other += d, ++no;
            best_other = std::min(best_other, d);
          }
        }
      ++nn_n;
      nn_ok += best_same < best_other;
    }
  same /= ns;
  other /= no;
  MESSAGE("mean distance same person " << same << ", different people " << other);
  CHECK(same < 0.75 * other);
  CHECK(nn_ok >= nn_n - 1);  // nearest neighbour is (nearly always) the same person
}

TEST_CASE("bad input gives a status or a clear error") {
  HAMON_REQUIRE_FACE_MODELS(dir);
  const auto& enc = encoder(dir, false);
  SUBCASE("an empty image") {
    const ColorImage empty;
    CHECK(enc(empty.view()).status == FaceStatus::empty_image);
    const Image<std::uint8_t> grey;
    CHECK(enc(grey.view()).status == FaceStatus::empty_image);
  }
  SUBCASE("an image without a face") {
    ColorImage img(320, 240);
    for (int v = 0; v < 240; ++v)
      for (int u = 0; u < 320; ++u) img(u, v) = {std::uint8_t(u * 255 / 319), std::uint8_t(v), 90};
    const auto obs = enc(img.view());
    CHECK(obs.status == FaceStatus::no_face);
    CHECK(std::string(to_string(obs.status)) == "no face");
  }
  SUBCASE("a truncated weight file") {
    const auto tmp = test::temp_dir("identify-truncated");
    fs::copy_file(dir / FaceLandmarkNet::kManifest, tmp / FaceLandmarkNet::kManifest);
    std::ifstream in(dir / "face_landmark_68_model.bin", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(tmp / "face_landmark_68_model.bin", std::ios::binary).write(bytes.data(), 1000);
    CHECK_THROWS_WITH_AS((void)FaceLandmarkNet::load(tmp), doctest::Contains("truncated"), FileError);
  }
  SUBCASE("a weight file with extra bytes") {
    const auto tmp = test::temp_dir("identify-long");
    fs::copy_file(dir / FaceLandmarkNet::kManifest, tmp / FaceLandmarkNet::kManifest);
    fs::copy_file(dir / "face_landmark_68_model.bin", tmp / "face_landmark_68_model.bin");
    std::ofstream(tmp / "face_landmark_68_model.bin", std::ios::binary | std::ios::app) << "junk";
    CHECK_THROWS_AS((void)FaceLandmarkNet::load(tmp), FileError);
  }
  SUBCASE("a manifest that is not JSON") {
    const auto tmp = test::temp_dir("identify-badjson");
    std::ofstream(tmp / FaceRecognitionNet::kManifest) << "[{\"paths\": [\"x.bin\"], \"weights\": [ oops";
    CHECK_THROWS_WITH_AS((void)FaceRecognitionNet::load(tmp), doctest::Contains("not valid JSON"), FileError);
  }
  SUBCASE("a manifest of another network") {
    const auto tmp = test::temp_dir("identify-othernet");
    fs::copy_file(dir / FaceLandmarkNet::kManifest, tmp / FaceRecognitionNet::kManifest);
    fs::copy_file(dir / "face_landmark_68_model.bin", tmp / "face_landmark_68_model.bin");
    CHECK_THROWS_WITH_AS((void)FaceRecognitionNet::load(tmp), doctest::Contains("has no tensor"), FileError);
  }
  SUBCASE("a missing model folder") {
    CHECK_THROWS_AS((void)FaceEncoder("/nonexistent/face-models"), FileError);
  }
  SUBCASE("a missing cascade") {
    FaceDetectorOptions o;
    o.frontal = "haarcascades/no_such_cascade.xml";
    CHECK_THROWS_AS(FaceDetector{o}, FileError);
    o = {};
    o.scale_factor = 1.0;
    CHECK_THROWS_AS(FaceDetector{o}, ConfigError);
  }
}
