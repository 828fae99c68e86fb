// The face networks against face-api's own outputs (tfjs cpu backend) on the
// same input, and the weight reader against corrupt files.
#include <fstream>
#include <nlohmann/json.hpp>

#include "hamon/identify/face_landmark_net.hpp"
#include "hamon/identify/face_recognition_net.hpp"
#include "hamon/identify/tfjs_weights.hpp"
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

TEST_CASE("tfjs weights: a manifest and its shard, and corrupted copies of each as FileErrors") {
  const auto dir = test::temp_dir("tfjs-weights");
  // Two tensors: conv/filters 2x3 float32, then conv/bias 3 uint8-quantised.
  std::string shard;
  for (int i = 0; i < 6; ++i) {
    const float v = 0.5f * float(i) - 1.0f;
    shard.append(reinterpret_cast<const char*>(&v), 4);
  }
  shard += std::string("\x00\x80\xff", 3);
  { std::ofstream(dir / "m-shard1", std::ios::binary) << shard; }
  {
    std::ofstream(dir / "m-weights_manifest.json")
        << R"([{"paths": ["m-shard1"], "weights": [{"name": "conv/filters", "shape": [2, 3], "dtype": "float32"},)"
        << R"( {"name": "conv/bias", "shape": [3], "dtype": "float32", "quantization": {"dtype": "uint8", "scale": 0.5, "min": -1}}]}])";
  }
  const auto manifest = dir / "m-weights_manifest.json";
  const auto w = TfjsWeights::load(manifest);
  REQUIRE(w.size() == 2);
  CHECK(w.get("conv/filters", {2, 3}).values[5] == 1.5f);
  CHECK(w.get("conv/bias", {3}).values == std::vector<float>{-1.0f, 63.0f, 126.5f});
  CHECK_THROWS_AS((void)w.get("conv/bias", {4}), FileError);
  CHECK_THROWS_AS((void)w.get("nope"), FileError);

  // The manifest corrupted: truncations never load (JSON cut anywhere is
  // unbalanced); changed bytes load only when they keep every size right.
  const auto m = test::check_corruptions(manifest, [](const auto& p) { (void)TfjsWeights::load(p); }, 128, 1024);
  CHECK(m.truncated_loaded == 0);
  CHECK(m.changed > m.changed_loaded);
  // The shard corrupted: a changed value still loads, a cut one never.
  const auto copy_manifest_beside = [&](const std::filesystem::path& shard_path) {
    // check_corruptions writes the damaged shard as m-shard1.corrupt: a manifest that names it.
    std::ifstream in(manifest);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("m-shard1"), 8, shard_path.filename().string());
    std::ofstream(dir / "c-weights_manifest.json") << text;
    return dir / "c-weights_manifest.json";
  };
  const auto sh = test::check_corruptions(dir / "m-shard1", [&](const auto& p) { (void)TfjsWeights::load(copy_manifest_beside(p)); }, 30, 64);
  CHECK(sh.truncated_loaded == 0);
  CHECK(sh.changed_loaded == sh.changed);  // the shard has no structure to break

  // Sizes the shard cannot hold, before anything is allocated.
  const auto write_manifest = [&](const std::string& text) {
    std::ofstream(dir / "bad-weights_manifest.json") << text;
    return dir / "bad-weights_manifest.json";
  };
  CHECK_THROWS_WITH_AS(TfjsWeights::load(write_manifest(R"([{"paths": ["m-shard1"], "weights": [{"name": "x", "shape": [16777216, 16777216, 16777216]}]}])")),
                       doctest::Contains("truncated"), FileError);
  CHECK_THROWS_AS(TfjsWeights::load(write_manifest(R"([{"paths": [], "weights": []}])")), FileError);
  CHECK_THROWS_WITH_AS(TfjsWeights::load(write_manifest(R"([{"paths": ["m-shard1"], "weights": [{"name": "x", "shape": [3], "dtype": 7}]}])")),
                       doctest::Contains("dtype"), FileError);
  CHECK_THROWS_AS(TfjsWeights::load(write_manifest(
                      R"([{"paths": ["m-shard1"], "weights": [{"name": "x", "shape": [3], "quantization": {"dtype": "uint8", "scale": 1e300, "min": 0}}]}])")),
                  FileError);
}
