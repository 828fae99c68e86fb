#include <Eigen/Eigenvalues>

#include "hamon/action/eigen_joints.hpp"
#include "hamon/action/msr_action3d.hpp"
#include "synthetic.hpp"
#include "test_support.hpp"

namespace ha = hamon::action;

namespace {
// Random-walk sequences of `n` joints.
std::vector<ha::JointSequence> walks(int n, int count, int frames, std::uint64_t seed) {
  hamon::Rng rng(seed);
  std::vector<ha::JointSequence> out;
  for (int k = 0; k < count; ++k) {
    ha::JointSequence s(n, frames);
    for (int j = 0; j < n; ++j) s.point(0, j) = Eigen::Vector3f(float(rng.normal()), float(rng.normal()), 2.f + float(rng.normal()));
    for (int t = 1; t < frames; ++t)
      for (int j = 0; j < n; ++j)
        s.point(t, j) = s.point(t - 1, j) + 0.1f * Eigen::Vector3f(float(rng.normal()), float(rng.normal()), float(rng.normal()));
    s.label = k % 2;
    out.push_back(s);
  }
  return out;
}
}  // namespace

TEST_CASE("eigenJoints: feature dimensions of the seed's fcc, fcp, fci, fcn") {
  const auto train = walks(20, 3, 6, 1);
  ha::EigenJointsOptions o;
  o.fcn = false;
  CHECK(ha::EigenJoints::fit(train, o).raw_dimension() == 3 * (190 + 400 + 400));
  o.fcn = true;
  const auto m = ha::EigenJoints::fit(train, o);
  CHECK(m.raw_dimension() == 4170);
  // Features are linear in 4 frames of 20 joints: rank <= 240 - 3 (translation).
  CHECK(m.dimension() <= 128);
  CHECK(m(train[0]).rows() == 6);
  CHECK(m(train[0]).cols() == m.dimension());
}

TEST_CASE("eigenJoints: the 12N-covariance PCA equals explicit PCA of the raw features") {
  const auto train = walks(4, 6, 12, 2);
  ha::EigenJointsOptions o;
  o.pca_components = 10;
  const auto m = ha::EigenJoints::fit(train, o);
  // Explicit: every raw normalised feature of every training frame, covariance, eigenvectors.
  Eigen::MatrixXd F(0, m.raw_dimension());
  for (const auto& s : train) {
    const Eigen::MatrixXd f = m.raw_features(s).cast<double>();
    F.conservativeResize(F.rows() + f.rows(), Eigen::NoChange);
    F.bottomRows(f.rows()) = f;
  }
  // The raw features were centred with the training mean: their mean is ~0...
  CHECK(F.colwise().mean().cwiseAbs().maxCoeff() < 1e-4);
  // ...and z-scored: unit variance per non-constant feature (fitted on training frames only).
  const Eigen::VectorXd var = F.array().square().colwise().mean();
  for (Eigen::Index k = 0; k < var.size(); ++k)
    if (var(k) > 1e-6) CHECK(var(k) == doctest::Approx(1.0).epsilon(1e-3));
  const Eigen::MatrixXd C = F.transpose() * F / double(F.rows());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(C);
  const Eigen::Index D = C.rows();
  for (int i = 0; i < m.dimension(); ++i)
    CHECK(m.component_variance()(i) == doctest::Approx(es.eigenvalues()(D - 1 - i)).epsilon(1e-3));
  // Same projections up to the sign of each component.
  const Eigen::MatrixXd fast = m(train[1]).cast<double>();
  const Eigen::MatrixXd slow = m.raw_features(train[1]).cast<double>() * es.eigenvectors().rightCols(m.dimension()).rowwise().reverse();
  for (int i = 0; i < m.dimension(); ++i) {
    const double s = fast.col(i).dot(slow.col(i)) >= 0 ? 1 : -1;
    CHECK((fast.col(i) - s * slow.col(i)).norm() < 2e-3 * (slow.col(i).norm() + 1));
  }
}

TEST_CASE("eigenJoints: resampling, alignment, short sequences, bad options") {
  hamon::Rng rng(3);
  using hamon::action::test::Motion;
  std::vector<ha::JointSequence> train;
  for (int k = 0; k < 4; ++k) train.push_back(ha::test::labelled(ha::test::motion(Motion::reach, 30, rng), 0, "reach"));
  ha::EigenJointsOptions o;
  o.sampling = ha::TemporalSampling::motion_energy;
  o.frames = 12;
  o.time_weight = 1.f;
  const auto m = ha::EigenJoints::fit(train, o);
  CHECK(m(train[0]).rows() == 12);
  CHECK(m.dimension() == int(m.component_variance().size()) + 1);
  // Motion-energy sampling puts the samples where the hand moves: none of the
  // 12 samples lies in the still first or last 2 frames' neighbourhood except the ends.
  auto p = ha::prepare(train[0], o);
  CHECK(p.frames() == 12);
  // A 1-frame and a 2-frame sequence still give finite descriptors.
  CHECK(m(train[0].slice(0, 1)).allFinite());
  CHECK(m(train[0].slice(3, 2)).rows() == 12);
  // Alignment: a sequence rotated about the up axis gives the same descriptors.
  ha::EigenJointsOptions a;
  a.align_from = int(hamon::index(hamon::Joint::left_hip));
  a.align_to = int(hamon::index(hamon::Joint::right_hip));
  a.up = {0, -1, 0};
  const auto ma = ha::EigenJoints::fit(train, a);
  auto rot = train[1];
  const Eigen::Matrix3f R = Eigen::AngleAxisf(0.6f, Eigen::Vector3f::UnitY()).toRotationMatrix();
  rot.positions = R * rot.positions;
  CHECK((ma(rot) - ma(train[1])).norm() < 1e-3f * ma(train[1]).norm());
  // Bad options and input.
  ha::EigenJointsOptions bad;
  bad.fcc = bad.fcp = bad.fci = bad.fcn = false;
  CHECK_THROWS_AS(ha::EigenJoints::fit(train, bad), hamon::ConfigError);
  bad = {};
  bad.joints = {0, 99};
  CHECK_THROWS_AS(ha::EigenJoints::fit(train, bad), hamon::ConfigError);
  bad = {};
  bad.sampling = ha::TemporalSampling::uniform;
  CHECK_THROWS_AS(ha::EigenJoints::fit(train, bad), hamon::ConfigError);
  CHECK_THROWS_AS(ha::EigenJoints::fit(std::span<const ha::JointSequence>{}, {}), hamon::InputError);
  CHECK_THROWS_AS((void)m(ha::JointSequence(20, 5)), hamon::InputError);
}

TEST_CASE("eigenJoints on real MSR sequences: 128 components of 4170 features") {
  HAMON_REQUIRE_DATA(dir, "msr-action3d");
  std::vector<ha::JointSequence> train;
  for (const char* n : {"a01_s01_e01", "a02_s01_e01", "a03_s02_e01", "a04_s03_e01"}) {
    train.push_back(ha::read_msr_real3d(dir / "skeleton-real3d" / (std::string(n) + "_skeleton3D.txt")));
    ha::repair(train.back(), {.min_confidence = -1.f});
  }
  const auto m = ha::EigenJoints::fit(train, {});
  CHECK(m.raw_dimension() == 4170);
  CHECK(m.dimension() == 128);
  // Variances descend and the 128 components keep most of the variance.
  for (int i = 1; i < m.dimension(); ++i) CHECK(m.component_variance()(i) <= m.component_variance()(i - 1) * (1 + 1e-5f));
  CHECK(m.component_variance().sum() > 0.9f * m.total_variance());
}

TEST_CASE("eigenJoints: a feature constant in training does not explode for another body") {
  // Joint 3 rides rigidly on joint 2 in every training sequence (clean
  // synthetic skeletons of one body's proportions); the test body's offset differs.
  auto rigid = [](std::vector<ha::JointSequence> v, float dx) {
    for (auto& s : v)
      for (Eigen::Index t = 0; t < s.frames(); ++t) s.point(t, 3) = s.point(t, 2) + Eigen::Vector3f(dx, 0, 0);
    return v;
  };
  const auto train = rigid(walks(4, 6, 10, 3), 0.10f);
  const auto test = rigid(walks(4, 1, 10, 4), 0.12f);
  for (auto norm : {ha::Normalisation::zscore, ha::Normalisation::minmax}) {
    ha::EigenJointsOptions o;
    o.normalisation = norm;
    const auto m = ha::EigenJoints::fit(train, o);
    const float typical = m(train[0]).norm();
    // Without a variance floor the 2 cm difference is scaled by ~1e6.
    CHECK(m(test[0]).norm() < 20 * typical);
  }
}
