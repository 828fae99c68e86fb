#include "hamon/action/eigen_joints_classifier.hpp"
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
