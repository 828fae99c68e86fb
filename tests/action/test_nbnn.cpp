#include <fstream>
#include <iterator>

#include "hamon/action/eigen_joints_classifier.hpp"
#include "hamon/action/model_selection.hpp"
#include "hamon/action/msr_action3d.hpp"
#include "synthetic.hpp"
#include "test_support.hpp"

namespace ha = hamon::action;

namespace {
ha::Descriptors random_points(Eigen::Index n, Eigen::Index d, std::uint64_t seed, float offset = 0) {
  hamon::Rng rng(seed);
  ha::Descriptors X(n, d);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index k = 0; k < d; ++k) X(i, k) = float(rng.normal()) + offset;
  return X;
}
Eigen::VectorXf exact(const ha::Descriptors& pts, const ha::Descriptors& q) {
  Eigen::VectorXf out(q.rows());
  for (Eigen::Index i = 0; i < q.rows(); ++i) out(i) = (pts.rowwise() - q.row(i)).rowwise().squaredNorm().minCoeff();
  return out;
}
}  // namespace

TEST_CASE("nearest neighbours: brute force is exact") {
  const auto pts = random_points(500, 16, 1), q = random_points(40, 16, 2);
  const ha::BruteForceNN::Index bf(pts, {.block = 64});
  const Eigen::VectorXf ref = exact(pts, q);
  CHECK((bf.nearest_sq(q) - ref).cwiseAbs().maxCoeff() < 1e-3f);
  CHECK_THROWS_AS(ha::BruteForceNN::Index(ha::Descriptors(0, 16), {}), hamon::InputError);
}

#if defined(HAMON_HAVE_FLANN)
TEST_CASE("nearest neighbours: FLANN, nanoflann and brute force agree where exact") {
  static_assert(ha::NearestNeighbourBackend<ha::FlannNN>);
  static_assert(ha::NearestNeighbourBackend<ha::NanoflannNN>);
  const auto pts = random_points(300, 8, 3), q = random_points(50, 8, 4);
  const Eigen::VectorXf bf = ha::BruteForceNN::Index(pts, {}).nearest_sq(q);
  const Eigen::VectorXf nf = ha::NanoflannNN::Index(pts, {.leaf_size = 8, .eps = 0.f}).nearest_sq(q);
  // FLANN searching every leaf (checks >= points) is exact on small data.
  const Eigen::VectorXf fl = ha::FlannNN::Index(pts, {.trees = 4, .checks = 4096, .seed = 7}).nearest_sq(q);
  CHECK((nf - bf).cwiseAbs().maxCoeff() < 1e-4f);
  CHECK((fl - bf).cwiseAbs().maxCoeff() < 1e-4f);
  // With few checks FLANN is approximate: never below the exact distance.
  const Eigen::VectorXf fa = ha::FlannNN::Index(pts, {.trees = 1, .checks = 1, .seed = 7}).nearest_sq(q);
  CHECK((fa - bf).minCoeff() > -1e-4f);
  CHECK_THROWS_AS(ha::FlannNN::Index(pts, {.trees = 0}), hamon::ConfigError);
  // NBNN decisions agree across the three backends.
  std::vector<ha::Descriptors> cls = {random_points(200, 8, 5, 0.f), random_points(200, 8, 6, 1.0f)};
  const ha::Nbnn<ha::BruteForceNN> a(cls);
  const ha::Nbnn<ha::NanoflannNN> b(cls);
  const ha::Nbnn<ha::FlannNN> c(cls, {.trees = 4, .checks = 4096});
  for (int k = 0; k < 10; ++k) {
    const auto qq = random_points(12, 8, 100 + std::uint64_t(k), k % 2 ? 1.0f : 0.f);
    const auto pa = a(qq), pb = b(qq), pc = c(qq);
    CHECK(pa.label == k % 2);
    CHECK(pb.label == pa.label);
    CHECK(pc.label == pa.label);
    CHECK(pb.distances[0] == doctest::Approx(pa.distances[0]).epsilon(1e-4));
    CHECK(pc.distances[1] == doctest::Approx(pa.distances[1]).epsilon(1e-4));
  }
}
#endif

TEST_CASE("NBNN: video-to-class distance is the sum of nearest squared distances") {
  std::vector<ha::Descriptors> cls(3);
  cls[0] = ha::Descriptors::Zero(2, 2);
  cls[1] = ha::Descriptors::Constant(1, 2, 3.f);
  // class 2 empty: never chosen, infinite distance
  const ha::Nbnn<> nb(cls);
  ha::Descriptors q(2, 2);
  q << 1, 0, 3, 2;
  const auto p = nb(q);
  CHECK(p.distances[0] == doctest::Approx(1 + 13));
  CHECK(p.distances[1] == doctest::Approx(13 + 1));
  CHECK(std::isinf(p.distances[2]));
  CHECK_THROWS_AS(nb(ha::Descriptors(0, 2)), hamon::InputError);
}

TEST_CASE("eigenJoints + NBNN separates synthetic motions, with views and per-class joints") {
  hamon::Rng rng(11);
  using ha::test::Motion;
  std::vector<ha::JointSequence> train, test;
  const Motion ms[3] = {Motion::hand_to_mouth, Motion::reach, Motion::wave};
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 5; ++k) {
      train.push_back(ha::test::labelled(ha::test::motion(ms[c], 20 + 3 * k, rng, 0.015f), c, "train"));
      test.push_back(ha::test::labelled(ha::test::motion(ms[c], 22 + 2 * k, rng, 0.015f), c, "test"));
    }
  auto accuracy = [&](const auto& clf) {
    int ok = 0;
    for (const auto& s : test) ok += clf(s).label == s.label;
    return double(ok) / double(test.size());
  };
  ha::EigenJointsClassifierOptions o;
  o.layout = ha::JointLayout::nite15();
  const auto plain = ha::EigenJointsClassifier<>::fit(train, 3, o);
  CHECK(accuracy(plain) >= 0.9);
  CHECK(plain.mean_frames(0) == doctest::Approx(26.0));
  o.views = {{0, 2, 5, 8}, {}};
  o.mirror_training = true;
  const auto views = ha::EigenJointsClassifier<>::fit(train, 3, o);
  CHECK(views.views() == 2);
  CHECK(accuracy(views) >= 0.9);
  ha::EigenJointsClassifierOptions pc;
  pc.class_joints = {{0, 2, 5, 8}, {0, 2, 5, 8}, {0, 2, 5, 8, 7}};
  const auto per_class = ha::EigenJointsClassifier<>::fit(train, 3, pc);
  CHECK(accuracy(per_class) >= 0.8);
  // Restricted to classes {1, 2}: never class 0.
  const std::vector<int> allowed = {1, 2};
  CHECK(plain.classify_among(test[0], allowed).label != 0);
  // Bad configuration and labels.
  ha::EigenJointsClassifierOptions bad;
  bad.class_joints = {{0, 1}};
  CHECK_THROWS_AS(ha::EigenJointsClassifier<>::fit(train, 3, bad), hamon::ConfigError);
  auto wrong = train;
  wrong[0].label = 7;
  CHECK_THROWS_AS(ha::EigenJointsClassifier<>::fit(wrong, 3, {}), hamon::InputError);
}

TEST_CASE("eigenJoints + NBNN on a few real MSR Action3D sequences (cross-subject)") {
  HAMON_REQUIRE_DATA(dir, "msr-action3d");
  // Three distinct actions: two hand wave (a11), forward kick (a14), jogging (a16).
  const int actions[3] = {11, 14, 16};
  std::vector<ha::JointSequence> train, test;
  for (int c = 0; c < 3; ++c)
    for (int subj : {1, 2, 3, 4, 5, 6}) {
      char name[64];
      std::snprintf(name, sizeof name, "a%02d_s%02d_e01_skeleton3D.txt", actions[c], subj);
      const auto path = dir / "skeleton-real3d" / name;
      if (!std::filesystem::exists(path)) continue;
      auto s = ha::read_msr_real3d(path);
      ha::repair(s, {.min_confidence = -1.f});
      s.label = c;
      (subj % 2 ? train : test).push_back(std::move(s));
    }
  REQUIRE(test.size() >= 6);
  const auto clf = ha::EigenJointsClassifier<>::fit(train, 3, {});
  int ok = 0;
  for (const auto& s : test) ok += clf(s).label == s.label;
  CHECK(ok >= int(test.size()) - 1);
}

namespace {
std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void spit(const std::filesystem::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}
}  // namespace

TEST_CASE("EigenJointsClassifier: save and load give identical predictions; bad files throw FileError") {
  std::vector<ha::JointSequence> test;
  const auto train = ha::test::three_motions(21, 3, &test);
  const auto dir = hamon::test::temp_dir("action-model");
  // The tuned configuration (views, min-max, motion energy, time) and per-class joints.
  auto tuned = ha::tuned_msr20_options();
  ha::EigenJointsClassifierOptions o;
  o.layout = ha::JointLayout::nite15();
  o.features = tuned.features;
  o.features.scale_from = o.layout.torso, o.features.scale_to = o.layout.neck;
  o.features.align_from = o.layout.left_hip, o.features.align_to = o.layout.right_hip;
  o.features.up = {0.f, -1.f, 0.f};
  o.views = {{0, 2, 5, 8}, {}};
  o.local_k = 1;  // local NBNN: saved too
  ha::EigenJointsClassifierOptions pc;
  pc.class_joints = {{0, 2, 5, 8}, {0, 2, 5, 8}, {0, 2, 5, 8, 7}};
  for (const auto& opt : {o, pc}) {
    const auto clf = ha::EigenJointsClassifier<>::fit(train, 3, opt);
    const auto file = dir / "model.hej";
    clf.save(file);
    const auto back = ha::EigenJointsClassifier<>::load(file);
    CHECK(back.classes() == 3);
    CHECK(back.views() == clf.views());
    CHECK(back.options().views == opt.views);
    CHECK(back.options().class_joints == opt.class_joints);
    CHECK(back.options().layout.names == opt.layout.names);
    CHECK(back.options().local_k == opt.local_k);
    int ok = 0;
    for (const auto& s : test) ok += clf(s).label == s.label;
    CHECK(ok >= int(test.size()) - 1);
    for (int c = 0; c < 3; ++c) CHECK(back.mean_frames(c) == clf.mean_frames(c));
    for (const auto& s : test) {
      const auto a = clf(s), b = back(s);
      CHECK(a.label == b.label);
      CHECK(a.distances == b.distances);  // bit-identical: same floats, same arithmetic
    }
    // The same file into another backend: same labels.
    const auto nf = ha::EigenJointsClassifier<ha::NanoflannNN>::load(file);
    for (const auto& s : test) CHECK(nf(s).label == clf(s).label);
  }
  const auto clf = ha::EigenJointsClassifier<>::fit(train, 3, o);
  const auto good = dir / "good.hej";
  clf.save(good);
  const std::string bytes = slurp(good);
  REQUIRE(bytes.size() > 100);
  auto expect_file_error = [&](const std::string& content, const char* what) {
    const auto f = dir / "bad.hej";
    spit(f, content);
    try {
      (void)ha::EigenJointsClassifier<>::load(f);
      FAIL("no error for " << what);
    } catch (const hamon::FileError& e) {
      CHECK(std::string(e.what()).find("bad.hej") != std::string::npos);
    }
  };
  // Truncated anywhere (a sample of cut points) and with trailing bytes.
  for (std::size_t cut : {std::size_t(0), std::size_t(5), std::size_t(12), std::size_t(40), bytes.size() / 3,
                          bytes.size() / 2, bytes.size() - 5, bytes.size() - 1})
    expect_file_error(bytes.substr(0, cut), "truncated");
  expect_file_error(bytes + "x", "trailing bytes");
  // Foreign file (an MSR text file) and a wrong version.
  expect_file_error("0.1 0.2 0.3 1\n0.4 0.5 0.6 1\n", "foreign");
  std::string v2 = bytes;
  v2[8] = 2;
  expect_file_error(v2, "version");
  // Corrupt counts inside: a huge class count.
  std::string huge = bytes;
  for (std::size_t i = bytes.size() / 2; i < bytes.size() / 2 + 8; ++i) huge[i] = char(0xff);
  CHECK_THROWS_AS((void)ha::EigenJointsClassifier<>::load(dir / "missing.hej"), hamon::FileError);
  // Random corruption never crashes: either FileError or a model (values may differ).
  spit(dir / "bad.hej", huge);
  try {
    (void)ha::EigenJointsClassifier<>::load(dir / "bad.hej");
  } catch (const hamon::FileError&) {
  }
}

TEST_CASE("EigenJointsClassifier: bad input sequences") {
  std::vector<ha::JointSequence> test;
  const auto train = ha::test::three_motions(5, 2, &test);
  auto o = ha::EigenJointsClassifierOptions{};
  o.layout = ha::JointLayout::nite15();
  o.features.sampling = ha::TemporalSampling::motion_energy;
  o.features.frames = 20;
  const auto clf = ha::EigenJointsClassifier<>::fit(train, 3, o);
  // Shorter than the resampled window: 1 and 2 frames still classify.
  for (int n : {1, 2}) {
    const auto p = clf(test[0].slice(0, n));
    CHECK(p.label >= 0);
    for (float d : p.distances) CHECK(std::isfinite(d));
  }
  // Unrepaired NaN, and an all-zero recording: InputError, not a silent -1.
  auto nan = test[0];
  nan.point(3, 2) = Eigen::Vector3f::Constant(NAN);
  CHECK_THROWS_AS((void)clf(nan), hamon::InputError);
  auto zero = test[0];
  zero.positions.setZero();
  CHECK_THROWS_AS((void)clf(zero), hamon::InputError);
  // After repair() the NaN sequence classifies.
  ha::repair(nan);
  CHECK(clf(nan).label >= 0);
  // Confidence-0 joints that repair() fills: classified; zero frames: InputError.
  auto lowconf = test[1];
  lowconf.confidence.row(5).setZero();
  lowconf.point(4, 5) = Eigen::Vector3f(9, 9, 9);
  ha::repair(lowconf, {.min_confidence = 0.f, .min_known_fraction = 0.f});
  CHECK(clf(lowconf).label >= 0);
  CHECK_THROWS_AS((void)clf(ha::JointSequence(15, 0)), hamon::InputError);
  // Training data with NaN is refused.
  auto bad_train = train;
  bad_train[1].point(0, 0).x() = NAN;
  CHECK_THROWS_AS(ha::EigenJointsClassifier<>::fit(bad_train, 3, o), hamon::InputError);
}

TEST_CASE("model selection: leave-one-subject-out over training sequences only") {
  auto train = ha::test::three_motions(9, 4, nullptr);
  for (std::size_t i = 0; i < train.size(); ++i) train[i].subject = int(i % 4);  // 4 subjects, every class each
  ha::EigenJointsClassifierOptions good;
  good.layout = ha::JointLayout::nite15();
  auto poor = good;
  poor.features.fcc = poor.features.fcp = poor.features.fcn = false;  // fci only, 1 component:
  poor.features.pca_components = 1;                                   // far less information
  const std::vector<ha::NamedOptions> cands = {{"poor", poor}, {"good", good}, {"good again", good}};
  const auto r = ha::select_by_subject_cv(train, 3, cands);
  CHECK(r.total == int(train.size()));
  CHECK(r.correct[1] > r.correct[0]);
  CHECK(r.correct[1] == r.correct[2]);
  CHECK(r.best == 1);  // the first of the tied best
  auto one = train;
  for (auto& s : one) s.subject = 3;
  CHECK_THROWS_AS((void)ha::select_by_subject_cv(one, 3, cands), hamon::InputError);
  CHECK_THROWS_AS((void)ha::select_by_subject_cv(train, 3, std::span<const ha::NamedOptions>{}), hamon::ConfigError);
  CHECK(ha::msr20_candidates().front().name == "tuned");
}

TEST_CASE("corrupted eigenJoints model files: every truncation is a FileError, changed bytes never crash") {
  const auto train = ha::test::three_motions(3, 5, nullptr);
  const auto dir = hamon::test::temp_dir("nbnn-corrupt");
  ha::EigenJointsClassifierOptions o;
  o.features.frames = 8;
  o.local_k = 1;
  o.class_joints = {{0, 2, 5, 8}, {0, 2, 5, 8}, {0, 2, 5, 8, 7}};
  ha::EigenJointsClassifier<>::fit(train, 3, o).save(dir / "m.hej");
  const auto n = hamon::test::check_corruptions(dir / "m.hej", [](const auto& p) { (void)ha::EigenJointsClassifier<>::load(p); }, 128, 512);
  CHECK(n.truncated_loaded == 0);
  CHECK(n.changed > n.changed_loaded);
}
