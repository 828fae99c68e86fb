// The face networks against face-api's own outputs (tfjs cpu backend) on the
// same input, and the weight reader against corrupt files.
#include <fstream>
#include <nlohmann/json.hpp>

#include "hamon/identify/face_landmark_net.hpp"
#include "hamon/identify/face_recognition_net.hpp"
#include "identify_test_support.hpp"

using namespace hamon;
using namespace hamon::identify;

namespace {
ColorImage pattern(int n) {
  ColorImage img(n, n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      auto ch = [&](int c) { return std::uint8_t((x * 7 + y * 13 + c * 50 + (x * y) % 31) % 256); };
      img(x, y) = {ch(0), ch(1), ch(2)};
    }
  return img;
}
nlohmann::json reference() {
  std::ifstream in(std::filesystem::path(HAMON_IDENTIFY_TEST_DATA) / "face_api_reference.json");
  REQUIRE(in.good());
  nlohmann::json j;
  in >> j;
  return j;
}
}  // namespace

TEST_CASE("FaceRecognitionNet reproduces face-api's embedding") {
  HAMON_REQUIRE_FACE_MODELS(dir);
  const auto net = FaceRecognitionNet::load(dir);
  const auto ref = reference()["embedding_150"].get<std::vector<float>>();
  REQUIRE(ref.size() == 128);
  const FaceEmbedding e = net(pattern(150).view());
  float max_err = 0;
  for (int i = 0; i < 128; ++i) max_err = std::max(max_err, std::abs(e[i] - ref[i]));
  MESSAGE("max |hamon - face-api| over 128 values: " << max_err);
  CHECK(max_err < 2e-4f);
  CHECK_THROWS_AS((void)net(pattern(112).view()), InputError);
}

TEST_CASE("FaceLandmarkNet reproduces face-api's landmark output") {
  HAMON_REQUIRE_FACE_MODELS(dir);
  const auto net = FaceLandmarkNet::load(dir);
  const auto ref = reference()["landmarks_raw_112"].get<std::vector<float>>();
  REQUIRE(ref.size() == 136);
  const auto r = net.raw(pattern(112).view());
  float max_err = 0;
  for (int i = 0; i < 136; ++i) max_err = std::max(max_err, std::abs(r[i] - ref[i]));
  MESSAGE("max |hamon - face-api| over 136 values: " << max_err);
  CHECK(max_err < 1e-4f);
}
