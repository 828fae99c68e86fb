#include "hamon/action/hoj3d.hpp"
#include "synthetic.hpp"
#include "test_support.hpp"

namespace ha = hamon::action;

TEST_CASE("HOJ3D: 84 bins, votes sum to one, invariant to turning about the vertical") {
  hamon::Rng rng(1);
  const auto seq = ha::test::labelled(ha::test::motion(ha::test::Motion::wave, 10, rng), 0, "wave");
  ha::Hoj3dOptions o;
  o.layout = ha::JointLayout::nite15();
  const auto H = ha::hoj3d_histograms(seq, o);
  CHECK(H.rows() == 10);
  CHECK(H.cols() == 84);
  for (Eigen::Index t = 0; t < H.rows(); ++t) CHECK(H.row(t).sum() == doctest::Approx(1.0));
  CHECK(H.minCoeff() >= 0);
  // The head is straight up from the torso (NiTE's centre): inclination band 0 holds votes.
  CHECK(H.row(0).head(12).sum() > 0.05);
  // Turning the person about the vertical (camera y) changes nothing: the hips orient the bins.
  auto turned = seq;
  turned.positions = Eigen::AngleAxisf(1.1f, Eigen::Vector3f::UnitY()).toRotationMatrix() * turned.positions;
  CHECK((ha::hoj3d_histograms(turned, o) - H).cwiseAbs().maxCoeff() < 1e-4);
  o.vote_sigma_deg = 0;
  CHECK_THROWS_AS(o.validate(15), hamon::ConfigError);
}

TEST_CASE("k-means is seeded and finds separated clusters") {
  Eigen::MatrixXd X(60, 2);
  hamon::Rng rng(2);
  for (int i = 0; i < 60; ++i) X.row(i) << (i % 3) * 10 + rng.normal(0, 0.1), rng.normal(0, 0.1);
  const auto a = ha::kmeans(X, 3, 20, 5), b = ha::kmeans(X, 3, 20, 5);
  CHECK(a.isApprox(b));
  std::vector<double> xs = {a(0, 0), a(1, 0), a(2, 0)};
  std::sort(xs.begin(), xs.end());
  CHECK(xs[0] == doctest::Approx(0).epsilon(0.05));
  CHECK(std::abs(xs[1] - 10) < 0.2);
  CHECK(std::abs(xs[2] - 20) < 0.2);
}

TEST_CASE("discrete HMM: Baum-Welch raises the likelihood and separates two sources") {
  hamon::Rng rng(3);
  // Source A cycles 0 -> 1 -> 2; source B stays on 3 then 4.
  auto gen = [&](bool a, int n) {
    std::vector<int> s;
    for (int t = 0; t < n; ++t) {
      const bool noise = rng.bernoulli(0.1);
      s.push_back(noise ? int(rng.uniform_int(0, 4)) : a ? t % 3 : (t < n / 2 ? 3 : 4));
    }
    return s;
  };
  std::vector<std::vector<int>> A, B;
  for (int k = 0; k < 8; ++k) { A.push_back(gen(true, 30)); B.push_back(gen(false, 30)); }
  const auto h0 = ha::DiscreteHmm::fit(A, 3, 5, 0, 1e-3, 9);
  const auto h1 = ha::DiscreteHmm::fit(A, 3, 5, 20, 1e-3, 9);
  double l0 = 0, l1 = 0;
  for (const auto& s : A) { l0 += h0.log_likelihood(s); l1 += h1.log_likelihood(s); }
  CHECK(l1 > l0);
  // Rows of the trained model are distributions.
  for (Eigen::Index i = 0; i < 3; ++i) {
    CHECK(h1.transitions().row(i).sum() == doctest::Approx(1.0));
    CHECK(h1.emissions().row(i).sum() == doctest::Approx(1.0));
  }
  const auto hb = ha::DiscreteHmm::fit(B, 3, 5, 20, 1e-3, 9);
  int ok = 0;
  for (int k = 0; k < 6; ++k) {
    const auto a = gen(true, 25), b = gen(false, 25);
    ok += h1.log_likelihood(a) > hb.log_likelihood(a);
    ok += hb.log_likelihood(b) > h1.log_likelihood(b);
  }
  CHECK(ok == 12);
  CHECK(std::isinf(h1.log_likelihood({})));
}

TEST_CASE("HOJ3D + HMM classifies synthetic motions") {
  hamon::Rng rng(4);
  using ha::test::Motion;
  const Motion ms[3] = {Motion::hand_to_mouth, Motion::reach, Motion::sit_down};
  std::vector<ha::JointSequence> train, test;
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 6; ++k) {
      train.push_back(ha::test::labelled(ha::test::motion(ms[c], 20 + k, rng), c, "train"));
      if (k < 3) test.push_back(ha::test::labelled(ha::test::motion(ms[c], 21 + k, rng), c, "test"));
    }
  ha::Hoj3dOptions o;
  o.layout = ha::JointLayout::nite15();
  o.clusters = 12;
  o.states = 3;
  const auto clf = ha::Hoj3dClassifier::fit(train, 3, o);
  int ok = 0;
  for (const auto& s : test) ok += clf(s).label == s.label;
  CHECK(ok >= 8);
  CHECK_THROWS_AS(ha::Hoj3dClassifier::fit(train, 1, o), hamon::ConfigError);
}
