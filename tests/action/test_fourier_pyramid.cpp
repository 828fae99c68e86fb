#include <cmath>

#include "hamon/action/action_stream.hpp"
#include "hamon/action/fourier_pyramid.hpp"
#include "hamon/action/model_selection.hpp"
#include "synthetic.hpp"
#include "test_support.hpp"

namespace ha = hamon::action;

// Both new classifiers plug into ActionStream like EigenJointsClassifier.
static_assert(ha::SequenceClassifier<ha::FtpSvmClassifier>);
static_assert(ha::SequenceClassifier<ha::CandidateClassifier<>>);

namespace {
ha::FtpSvmOptions nite_ftp() {
  const auto L = ha::JointLayout::nite15();
  ha::FtpSvmOptions o;
  o.features.scale_from = L.hip_centre;
  o.features.scale_to = L.neck;
  o.features.align_from = L.left_hip;
  o.features.align_to = L.right_hip;
  o.features.up = L.up;
  return o;
}
}  // namespace

TEST_CASE("Fourier pyramid: dimensions, the DC term is the mean, a still pose has no higher frequencies") {
  hamon::Rng rng(3);
  const auto still = ha::test::labelled(ha::test::motion(ha::test::Motion::idle, 40, rng, 0.f), 0, "still");
  ha::FourierPyramidOptions o;  // 32 frames, 3 levels, a quarter: 8 + 2 x 4 + 4 x 2 = 24 coefficients
  const auto f = ha::fourier_pyramid(still, o);
  const int F = 3 * 15 * 14 / 2;
  REQUIRE(f.size() == F * 24);
  // Level 0, coefficient 0 of the first pair (head - neck) is |mean difference| per axis.
  const Eigen::Vector3f d = still.point(0, 0) - still.point(0, 1);
  for (int a = 0; a < 3; ++a) CHECK(f(a) == doctest::Approx(std::abs(d(a))).epsilon(1e-4));
  // Level 0, coefficients 1..7 of every feature vanish for a motionless sequence.
  CHECK(f.segment(F, 7 * F).cwiseAbs().maxCoeff() < 1e-5f);
  // A waving hand does have them.
  const auto wave = ha::test::labelled(ha::test::motion(ha::test::Motion::wave, 40, rng, 0.f), 0, "wave");
  CHECK(ha::fourier_pyramid(wave, o).segment(F, 7 * F).cwiseAbs().maxCoeff() > 1e-2f);
  // One frame is repeated, not refused.
  CHECK(ha::fourier_pyramid(wave.slice(0, 1), o).allFinite());
  // Joint subset: 4 joints -> 6 pairs.
  o.joints = {0, 1, 2, 5};
  CHECK(ha::fourier_pyramid(wave, o).size() == 3 * 6 * 24);
}

TEST_CASE("LinearSvm: separates linearly separable classes, one-vs-rest") {
  hamon::Rng rng(5);
  const int n = 60, d = 5;
  Eigen::MatrixXf X(n, d);
  std::vector<int> y(n);
  for (int i = 0; i < n; ++i) {
    y[std::size_t(i)] = i % 3;
    for (int k = 0; k < d; ++k) X(i, k) = float(rng.normal(0, 0.3));
    X(i, y[std::size_t(i)]) += 2.f;  // class c lives along axis c
  }
  const auto svm = ha::LinearSvm::fit(X, y, 3, {.C = 10.0});
  int ok = 0;
  for (int i = 0; i < n; ++i) {
    Eigen::Index c;
    svm.decision(X.row(i).transpose()).maxCoeff(&c);
    ok += int(c) == y[std::size_t(i)];
  }
  CHECK(ok == n);
  // New points from the same classes.
  for (int c = 0; c < 3; ++c) {
    Eigen::VectorXf x = Eigen::VectorXf::Zero(d);
    x(c) = 2.f;
    Eigen::Index best;
    svm.decision(x).maxCoeff(&best);
    CHECK(int(best) == c);
  }
  // Bad input and options.
  CHECK_THROWS_AS((void)ha::LinearSvm::fit(Eigen::MatrixXf(0, d), {}, 3), hamon::InputError);
  auto bad = y;
  bad[0] = 3;
  CHECK_THROWS_AS((void)ha::LinearSvm::fit(X, bad, 3), hamon::InputError);
  auto nan = X;
  nan(2, 1) = NAN;
  CHECK_THROWS_AS((void)ha::LinearSvm::fit(nan, y, 3), hamon::InputError);
  CHECK_THROWS_AS((void)ha::LinearSvm::fit(X, y, 3, {.C = 0.0}), hamon::ConfigError);
}

TEST_CASE("FTP + SVM classifier: separates synthetic motions; fusion with NBNN; cv candidate") {
  std::vector<ha::JointSequence> test;
  const auto train = ha::test::three_motions(17, 5, &test);
  const auto opt = nite_ftp();
  const auto clf = ha::FtpSvmClassifier::fit(train, 3, opt);
  auto accuracy = [&](const auto& c) {
    int ok = 0;
    for (const auto& s : test) ok += c(s).label == s.label;
    return double(ok) / double(test.size());
  };
  CHECK(accuracy(clf) >= 0.9);
  CHECK(clf.mean_frames(0) == doctest::Approx(24.0));
  const std::vector<int> allowed = {1, 2};
  const auto p = clf.classify_among(test[0], allowed);
  CHECK(p.label != 0);
  CHECK(std::isinf(p.distances[0]));
  // Fusion with eigenJoints + NBNN, through the candidate representation.
  ha::EigenJointsClassifierOptions nb;
  nb.layout = ha::JointLayout::nite15();
  const ha::NamedOptions fused{"fusion", nb, ha::CandidateKind::fusion, opt};
  const auto fc = ha::CandidateClassifier<>::fit(train, 3, fused);
  CHECK(accuracy(fc) >= 0.9);
  for (float d : fc(test[3]).distances) CHECK(std::isfinite(d));
  CHECK(fc.classify_among(test[0], allowed).label != 0);
  // The selection scores FTP candidates like any other.
  auto subj = ha::test::three_motions(23, 8, nullptr);
  for (std::size_t i = 0; i < subj.size(); ++i) subj[i].subject = int(i % 4);
  auto poor = opt;
  poor.features.joints = {0, 1};  // head - neck only: the arm motions are invisible
  const std::vector<ha::NamedOptions> cands = {{"poor ftp", nb, ha::CandidateKind::ftp_svm, poor},
                                               {"ftp", nb, ha::CandidateKind::ftp_svm, opt}};
  const auto r = ha::select_by_subject_cv(subj, 3, cands);
  CHECK(r.correct[1] > r.correct[0]);
  CHECK(r.best == 1);
  const auto mc = ha::msr20_candidates();
  CHECK(std::any_of(mc.begin(), mc.end(), [](const auto& c) { return c.kind == ha::CandidateKind::ftp_svm; }));
}

TEST_CASE("FTP + SVM classifier: bad input gives hamon errors") {
  std::vector<ha::JointSequence> test;
  const auto train = ha::test::three_motions(29, 3, &test);
  const auto opt = nite_ftp();
  const auto clf = ha::FtpSvmClassifier::fit(train, 3, opt);
  // Empty, NaN, all-zero sequences and the wrong joint count: InputError.
  CHECK_THROWS_AS((void)clf(ha::JointSequence(15, 0)), hamon::InputError);
  auto nan = test[0];
  nan.point(2, 4) = Eigen::Vector3f::Constant(NAN);
  CHECK_THROWS_AS((void)clf(nan), hamon::InputError);
  auto zero = test[0];
  zero.positions.setZero();
  CHECK_THROWS_AS((void)clf(zero), hamon::InputError);
  CHECK_THROWS_AS((void)clf(ha::JointSequence(20, 10)), hamon::InputError);
  ha::repair(nan);
  CHECK(clf(nan).label >= 0);
  // Training: none, NaN, bad label; options: ConfigError.
  CHECK_THROWS_AS((void)ha::FtpSvmClassifier::fit({}, 3, opt), hamon::InputError);
  auto bad_train = train;
  bad_train[1].point(0, 0).x() = NAN;
  CHECK_THROWS_AS((void)ha::FtpSvmClassifier::fit(bad_train, 3, opt), hamon::InputError);
  bad_train = train;
  bad_train[0].label = 5;
  CHECK_THROWS_AS((void)ha::FtpSvmClassifier::fit(bad_train, 3, opt), hamon::InputError);
  auto bo = opt;
  bo.features.frames = 1;
  CHECK_THROWS_AS((void)ha::FtpSvmClassifier::fit(train, 3, bo), hamon::ConfigError);
  bo = opt;
  bo.features.levels = 7;  // 32 frames cannot make 64 segments
  CHECK_THROWS_AS((void)ha::FtpSvmClassifier::fit(train, 3, bo), hamon::ConfigError);
  bo = opt;
  bo.features.joints = {0, 40};
  CHECK_THROWS_AS((void)ha::FtpSvmClassifier::fit(train, 3, bo), hamon::ConfigError);
  bo = opt;
  bo.features.coefficient_fraction = 0.f;
  CHECK_THROWS_AS((void)ha::FtpSvmClassifier::fit(train, 3, bo), hamon::ConfigError);
  // Fusion: an empty sequence is refused by both members.
  ha::EigenJointsClassifierOptions nb;
  nb.layout = ha::JointLayout::nite15();
  const auto fc = ha::CandidateClassifier<>::fit(train, 3, {"fusion", nb, ha::CandidateKind::fusion, opt});
  CHECK_THROWS_AS((void)fc(ha::JointSequence(15, 0)), hamon::InputError);
  CHECK_THROWS_AS((void)fc(zero), hamon::InputError);
}
