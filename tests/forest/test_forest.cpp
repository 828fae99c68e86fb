// Tests of the generic forest: training, objectives, determinism, serialisation.
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>

#include "hamon/forest.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::forest;

namespace {

// Two interleaved classes (a checkerboard in 2D plus a noise column) that
// need several levels of axis-aligned splits.
struct Tabular {
  std::vector<float> x;
  std::vector<std::uint16_t> y;
  std::size_t cols = 3;
};
Tabular checkerboard(std::size_t n, std::uint64_t seed) {
  Tabular t;
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = rng.uniform(0, 4), b = rng.uniform(0, 4);
    t.x.insert(t.x.end(), {float(a), float(b), float(rng.uniform())});
    t.y.push_back(std::uint16_t((int(a) + int(b)) % 2));
  }
  return t;
}

std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TrainOptions small_options() {
  TrainOptions o;
  o.num_trees = 3;
  o.max_depth = 12;
  o.num_features = 3;
  o.num_thresholds = 16;
  o.min_samples_split = 4;
  o.seed = 7;
  return o;
}

}  // namespace

TEST_CASE("vector forest learns a checkerboard and generalises") {
  const auto train = checkerboard(4000, 1), test = checkerboard(2000, 2);
  const VectorFeature f({3});
  const ClassHistogramObjective obj(train.y, 2);
  const auto forest = train_forest(f, MatrixSamples(train.x, 3), obj, small_options());
  CHECK(forest.num_trees() == 3);
  CHECK(forest.leaf_dim() == 2);
  std::size_t correct = 0;
  for (std::size_t i = 0; i < test.y.size(); ++i) correct += forest.classify(&test.x[i * 3]) == test.y[i];
  const double acc = double(correct) / double(test.y.size());
  MESSAGE("checkerboard accuracy " << acc);
  CHECK(acc > 0.95);
  // leaves are probability distributions
  const auto p = forest.predict(&test.x[0]);
  CHECK(p[0] + p[1] == doctest::Approx(1.0).epsilon(1e-5));
  // every tree respects the depth limit
  for (const auto& t : forest.trees()) CHECK(t.depth <= 12);
}

TEST_CASE("a depth-0 forest is the class prior; a depth limit of 1 gives one split") {
  const auto d = checkerboard(1000, 3);
  auto o = small_options();
  o.max_depth = 0;
  const auto f0 = train_forest(VectorFeature({3}), MatrixSamples(d.x, 3), ClassHistogramObjective(d.y, 2), o);
  CHECK(f0.tree(0).nodes.size() == 1);
  std::size_t ones = 0;
  for (auto y : d.y) ones += y;
  CHECK(f0.predict(&d.x[0])[1] == doctest::Approx(double(ones) / 1000.0).epsilon(1e-5));
  o.max_depth = 1;
  const auto f1 = train_forest(VectorFeature({3}), MatrixSamples(d.x, 3), ClassHistogramObjective(d.y, 2), o);
  CHECK(f1.tree(0).nodes.size() == 3);
  CHECK(f1.tree(0).nodes[0].child == 1);
}

TEST_CASE("training is deterministic for a seed whatever the thread count") {
  const auto d = checkerboard(3000, 4);
  const ClassHistogramObjective obj(d.y, 2);
  auto o = small_options();
  o.parallel_node_size = 500;  // exercise both candidate- and node-parallel paths
  const auto dir = test::temp_dir("forest-det");
  o.threads = 1;
  train_forest(VectorFeature({3}), MatrixSamples(d.x, 3), obj, o).save(dir / "a.hrf");
  o.threads = 2;
  train_forest(VectorFeature({3}), MatrixSamples(d.x, 3), obj, o).save(dir / "b.hrf");
  o.threads = 5;
  train_forest(VectorFeature({3}), MatrixSamples(d.x, 3), obj, o).save(dir / "c.hrf");
  CHECK(file_bytes(dir / "a.hrf") == file_bytes(dir / "b.hrf"));
  CHECK(file_bytes(dir / "a.hrf") == file_bytes(dir / "c.hrf"));
  o.seed = 8;
  train_forest(VectorFeature({3}), MatrixSamples(d.x, 3), obj, o).save(dir / "d.hrf");
  CHECK(file_bytes(dir / "a.hrf") != file_bytes(dir / "d.hrf"));
}

TEST_CASE("progress is reported and reaches the total") {
  const auto d = checkerboard(500, 5);
  std::size_t last_done = 0, last_total = 0, calls = 0;
  bool monotonic = true;
  train_forest(VectorFeature({3}), MatrixSamples(d.x, 3), ClassHistogramObjective(d.y, 2), small_options(),
               [&](std::size_t done, std::size_t total, std::string_view) {
                 monotonic = monotonic && done >= last_done;
                 last_done = done;
                 last_total = total;
                 ++calls;
               });
  CHECK(calls > 3);
  CHECK(monotonic);
  CHECK(last_done == last_total);
  CHECK(last_total == 3 * 500);
}

TEST_CASE("save and load round-trip; bad files throw FileError") {
  const auto d = checkerboard(2000, 6);
  const auto forest = train_forest(VectorFeature({3}), MatrixSamples(d.x, 3), ClassHistogramObjective(d.y, 2), small_options());
  const auto dir = test::temp_dir("forest-io");
  forest.save(dir / "m.hrf");
  const auto back = Forest<VectorFeature>::load(dir / "m.hrf");
  CHECK(back.num_nodes() == forest.num_nodes());
  CHECK(back.feature().options().num_dims == 3);
  for (std::size_t i = 0; i < 200; ++i) CHECK(back.predict(&d.x[i * 3]) == forest.predict(&d.x[i * 3]));

  const std::string bytes = file_bytes(dir / "m.hrf");
  auto write = [&](const std::string& name, const std::string& b) {
    std::ofstream(dir / name, std::ios::binary) << b;
    return dir / name;
  };
  // truncated at many places: always a FileError, never a crash
  for (std::size_t cut : {std::size_t(0), std::size_t(5), std::size_t(12), std::size_t(40), bytes.size() / 2, bytes.size() - 1})
    CHECK_THROWS_AS(Forest<VectorFeature>::load(write("t.hrf", bytes.substr(0, cut))), FileError);
  CHECK_THROWS_AS(Forest<VectorFeature>::load(write("foreign.hrf", "P5\n640 480\n255\n" + std::string(100, 'x'))), FileError);
  std::string wrong_version = bytes;
  wrong_version[8] = 99;
  CHECK_THROWS_WITH_AS(Forest<VectorFeature>::load(write("v.hrf", wrong_version)), doctest::Contains("version 99"), FileError);
  CHECK_THROWS_AS(Forest<DepthFeature>::load(dir / "m.hrf"), FileError);  // wrong family
  CHECK_THROWS_AS(Forest<VectorFeature>::load(dir / "missing.hrf"), FileError);
  // a corrupted child index is caught by validation
  std::string bad_child = bytes;
  const std::size_t header = 8 + 4 + 4 + VectorFeature::kName.size() + 4 + 4 + 4 + 4 + 4 + 4 + 8;
  std::int32_t child = 1 << 29;
  std::memcpy(&bad_child[header + 4 + 4], &child, 4);
  CHECK_THROWS_WITH_AS(Forest<VectorFeature>::load(write("c.hrf", bad_child)), doctest::Contains("child index"), FileError);
}

TEST_CASE("corrupted forest files: every truncation is a FileError, changed bytes never crash") {
  const auto d = checkerboard(500, 8);
  auto o = small_options();
  o.num_trees = 2;
  const auto forest = train_forest(VectorFeature({3}), MatrixSamples(d.x, 3), ClassHistogramObjective(d.y, 2), o);
  const auto dir = test::temp_dir("forest-corrupt");
  forest.save(dir / "m.hrf");
  const auto n = test::check_corruptions(dir / "m.hrf", [](const auto& p) { (void)Forest<VectorFeature>::load(p); }, 128, 512);
  CHECK(n.truncated_loaded == 0);
  CHECK(n.changed > n.changed_loaded);  // most changes are caught (a changed threshold or leaf value still loads)
}

TEST_CASE("options are validated") {
  const auto d = checkerboard(100, 7);
  auto o = small_options();
  o.num_trees = 0;
  CHECK_THROWS_AS(train_forest(VectorFeature({3}), MatrixSamples(d.x, 3), ClassHistogramObjective(d.y, 2), o), ConfigError);
  o = small_options();
  o.sample_fraction = 1.5;
  CHECK_THROWS_AS(o.validate(), ConfigError);
  std::vector<std::uint16_t> bad = {0, 1, 5};
  CHECK_THROWS_AS(ClassHistogramObjective(bad, 2), ConfigError);
  CHECK_THROWS_AS(VectorFeature({0}), ConfigError);
}

TEST_CASE("regression objective fits a smooth function") {
  Rng rng(3);
  std::vector<float> x, y;
  for (int i = 0; i < 3000; ++i) {
    const double a = rng.uniform(-3, 3);
    x.push_back(float(a));
    y.push_back(float(std::sin(a)));
    y.push_back(float(0.5 * a));
  }
  auto o = small_options();
  o.num_features = 1;
  o.min_samples_split = 8;
  const auto f = train_forest(VectorFeature({1}), MatrixSamples(x, 1), RegressionObjective(y, 2), o);
  CHECK(f.leaf_dim() == 2);
  double err = 0;
  for (int i = 0; i < 100; ++i) {
    const float a = -2.9f + 5.8f * float(i) / 99.f;
    const auto p = f.predict(&a);
    err = std::max({err, std::abs(double(p[0]) - std::sin(a)), std::abs(double(p[1]) - 0.5 * a)});
  }
  MESSAGE("max regression error " << err);
  CHECK(err < 0.08);
}

TEST_CASE("joint histogram objective stores p(a, b) and marginalises over chosen a") {
  // a = quadrant of (x0, x1), b = 4 bins of x2: the joint is learnable.
  Rng rng(9);
  std::vector<float> x;
  std::vector<std::uint16_t> a, b;
  for (int i = 0; i < 4000; ++i) {
    const double u = rng.uniform(), v = rng.uniform(), w = rng.uniform();
    x.insert(x.end(), {float(u), float(v), float(w)});
    a.push_back(std::uint16_t((u > 0.5) * 2 + (v > 0.5)));
    b.push_back(std::uint16_t(std::min(3, int(w * 4))));
  }
  const JointHistogramObjective obj(a, 4, b, 4);
  auto o = small_options();
  const auto f = train_forest(VectorFeature({3}), MatrixSamples(x, 3), obj, o);
  CHECK(f.leaf_dim() == 16);
  const float q[3] = {0.8f, 0.2f, 0.6f};  // a = 2, b = 2
  const auto p = f.predict(q);
  CHECK(std::max_element(p.begin(), p.end()) - p.begin() == 2 * 4 + 2);
  const int torso[] = {2};
  const auto mb = obj.marginal_b(p.data(), torso);
  CHECK(std::max_element(mb.begin(), mb.end()) - mb.begin() == 2);
  const auto ma = obj.marginal_a(p.data());
  CHECK(ma[2] > 0.8f);
}
