// Tests of hamon::optim::Bfgs and its line searches (seed 5.3.1.2).
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <string>

#include "hamon/core/random.hpp"
#include "hamon/optim.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::optim;

namespace {

/// Chained Rosenbrock in any dimension; n = 2 is the classical banana.
struct Rosenbrock {
  template <class V>
  auto operator()(const V& x, V& g) const {
    using S = typename V::Scalar;
    S f = 0;
    g.setZero(x.size());
    for (Eigen::Index i = 0; i + 1 < x.size(); ++i) {
      const S a = x[i + 1] - x[i] * x[i], b = S(1) - x[i];
      f += S(100) * a * a + b * b;
      g[i] += -S(400) * a * x[i] - S(2) * b;
      g[i + 1] += S(200) * a;
    }
    return f;
  }
};

/// 0.5 x'Ax - b'x with A = Q diag(1 .. cond) Q' (log-spaced), Q random orthogonal.
struct Quadratic {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  Quadratic(int n, double cond, std::uint64_t seed) {
    Rng rng(seed);
    Eigen::MatrixXd M(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) M(i, j) = rng.normal();
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(M);
    const Eigen::MatrixXd Q = qr.householderQ();
    Eigen::VectorXd d(n);
    for (int i = 0; i < n; ++i) d[i] = std::pow(cond, double(i) / (n - 1));
    A = Q * d.asDiagonal() * Q.transpose();
    b.resize(n);
    for (int i = 0; i < n; ++i) b[i] = rng.normal();
  }
  double operator()(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
    g = A * x - b;
    return 0.5 * x.dot(A * x) - b.dot(x);
  }
  Eigen::VectorXd solution() const { return A.ldlt().solve(b); }
};

}  // namespace

TEST_CASE("Rosenbrock 2-D converges in double") {
  Bfgs<double, 2> bfgs;
  const auto r = bfgs.minimize(Rosenbrock{}, Eigen::Vector2d(-1.2, 1.0));
  CHECK(converged(r.status));
  CHECK((r.x - Eigen::Vector2d(1, 1)).norm() < 1e-5);
  CHECK(r.value < 1e-10);
  CHECK(r.iterations < 60);
  CHECK(r.evaluations >= r.iterations);
  MESSAGE("double Rosenbrock: " << r.iterations << " iterations, " << r.evaluations << " evaluations, status "
                                << std::string(to_string(r.status)));
}

TEST_CASE("Rosenbrock 2-D converges in float") {
  BfgsOptions<float> o;
  o.gradient_tolerance = 1e-4f;
  Bfgs<float, 2> bfgs(o);
  const auto r = bfgs.minimize(Rosenbrock{}, Eigen::Vector2f(-1.2f, 1.0f));
  CHECK(converged(r.status));
  CHECK((r.x - Eigen::Vector2f(1, 1)).norm() < 2e-3f);
  CHECK(r.value < 1e-5f);
}

TEST_CASE("Rosenbrock 10-D, fixed and dynamic size agree") {
  Eigen::Matrix<double, 10, 1> x0 = Eigen::Matrix<double, 10, 1>::Zero();
  BfgsOptions<double> o;
  o.max_iterations = 500;
  const auto rf = Bfgs<double, 10>(o).minimize(Rosenbrock{}, x0);
  const auto rd = Bfgs<double>(o).minimize(Rosenbrock{}, Eigen::VectorXd(x0));
  CHECK(converged(rf.status));
  CHECK((rf.x - Eigen::Matrix<double, 10, 1>::Ones()).norm() < 1e-4);
  CHECK(rf.iterations == rd.iterations);
  CHECK((rf.x - rd.x).norm() < 1e-9);
}

TEST_CASE("Rosenbrock 10-D in float") {
  BfgsOptions<float> o;
  o.max_iterations = 500;
  o.gradient_tolerance = 2e-4f;
  const auto r = Bfgs<float, 10>(o).minimize(Rosenbrock{}, Eigen::Matrix<float, 10, 1>::Zero().eval());
  CHECK(converged(r.status));
  CHECK((r.x - Eigen::Matrix<float, 10, 1>::Ones()).norm() < 1e-2f);
}

TEST_CASE("ill-conditioned quadratic (condition 1e6)") {
  for (int n : {5, 20}) {
    const Quadratic q(n, 1e6, 42 + n);
    BfgsOptions<double> o;
    // |g| = 1e-7 puts f within ~1e-14 of its minimum: near the resolution of
    // f itself, below which no line search can see a decrease.
    o.gradient_tolerance = 1e-7;
    o.value_tolerance = 0;
    o.max_iterations = 400;
    const auto r = Bfgs<double>(o).minimize(q, Eigen::VectorXd::Zero(n).eval());
    CAPTURE(n);
    MESSAGE("quadratic n=" << n << ": " << r.iterations << " it, |g|=" << r.gradient.lpNorm<Eigen::Infinity>() << " f=" << r.value);
    CHECK(r.status == BfgsStatus::converged_gradient);
    const Eigen::VectorXd xs = q.solution();
    CHECK((r.x - xs).norm() <= 2e-7);  // |x - x*| <= |g| / lambda_min
    CHECK(r.iterations < 10 * n);
  }
}

TEST_CASE("warm start with the previous inverse Hessian needs fewer iterations") {
  const Quadratic q(12, 1e4, 7);
  BfgsOptions<double> o;
  o.gradient_tolerance = 1e-8;
  o.value_tolerance = 0;
  const Bfgs<double> bfgs(o);
  const auto cold = bfgs.minimize(q, Eigen::VectorXd::Zero(12).eval());
  REQUIRE(cold.status == BfgsStatus::converged_gradient);
  const Eigen::VectorXd x1 = cold.x + Eigen::VectorXd::Constant(12, 0.1);
  const auto again = bfgs.minimize(q, x1);
  const auto warm = bfgs.minimize(q, x1, AdditiveRetraction{}, 12, &cold.inverse_hessian);
  CHECK(warm.status == BfgsStatus::converged_gradient);
  CHECK(warm.iterations < again.iterations);
}

TEST_CASE("non-smooth |x| stops cleanly with a status") {
  auto l1 = [](const Eigen::Vector2d& x, Eigen::Vector2d& g) {
    g << (x[0] > 0) - (x[0] < 0), 2.0 * ((x[1] > 0) - (x[1] < 0));
    return std::abs(x[0]) + 2 * std::abs(x[1]);
  };
  BfgsOptions<double> o;
  o.max_iterations = 1000;
  const auto r = Bfgs<double, 2>(o).minimize(l1, Eigen::Vector2d(1.3, -0.7));
  MESSAGE("|x| status " << std::string(to_string(r.status)) << " after " << r.iterations << " iterations, f = " << r.value);
  // Strong-Wolfe curvature cannot hold at a kink: the search ends with a
  // status after making progress, never by exhausting the iterations.
  CHECK((r.status == BfgsStatus::line_search_failed || converged(r.status)));
  CHECK(std::isfinite(r.value));
  CHECK(r.value < 0.1 * 2.7);
  CHECK(r.evaluations < 2000);

  auto abs1 = [](const Eigen::Matrix<double, 1, 1>& x, Eigen::Matrix<double, 1, 1>& g) {
    g[0] = x[0] >= 0 ? 1.0 : -1.0;  // subgradient 1 at 0: never a zero gradient
    return std::abs(x[0]);
  };
  const auto r1 = Bfgs<double, 1>(o).minimize(abs1, Eigen::Matrix<double, 1, 1>(0.77));
  CHECK(r1.status != BfgsStatus::iteration_limit);
  CHECK(r1.value <= 0.77);
}

TEST_CASE("NaN objective gives numerical_problem, never a throw") {
  auto nan_everywhere = [](const Eigen::Vector2d&, Eigen::Vector2d& g) {
    g.setConstant(std::numeric_limits<double>::quiet_NaN());
    return std::numeric_limits<double>::quiet_NaN();
  };
  const auto r = Bfgs<double, 2>().minimize(nan_everywhere, Eigen::Vector2d(1, 2));
  CHECK(r.status == BfgsStatus::numerical_problem);
  CHECK(r.evaluations == 1);

  // Finite only at the start point: every trial step is NaN.
  const Eigen::Vector2d x0(1, 2);
  auto nan_after_start = [&](const Eigen::Vector2d& x, Eigen::Vector2d& g) {
    if (x == x0) {
      g = 2 * x;
      return x.squaredNorm();
    }
    g.setConstant(std::numeric_limits<double>::quiet_NaN());
    return std::numeric_limits<double>::quiet_NaN();
  };
  const auto r2 = Bfgs<double, 2>().minimize(nan_after_start, x0);
  CHECK(r2.status == BfgsStatus::numerical_problem);
  CHECK(r2.x == x0);
}

TEST_CASE("NaN outside a domain: the line search cuts back and converges") {
  // f = (x - 1)^2 + log-barrier-free domain x < 1.5; NaN beyond.
  auto f = [](const Eigen::Matrix<double, 1, 1>& x, Eigen::Matrix<double, 1, 1>& g) {
    if (x[0] >= 1.5) {
      g[0] = std::numeric_limits<double>::quiet_NaN();
      return std::numeric_limits<double>::quiet_NaN();
    }
    g[0] = 2 * (x[0] - 1) + 0.1 * std::exp(x[0]);
    return (x[0] - 1) * (x[0] - 1) + 0.1 * std::exp(x[0]);
  };
  BfgsOptions<double> o;
  o.first_step_length = 10;  // the first trial lands in the NaN region
  const auto r = Bfgs<double, 1>(o).minimize(f, Eigen::Matrix<double, 1, 1>(-3));
  CHECK(converged(r.status));
  CHECK(std::abs(2 * (r.x[0] - 1) + 0.1 * std::exp(r.x[0])) < 1e-5);
}

TEST_CASE("iteration limit is reported") {
  BfgsOptions<double> o;
  o.max_iterations = 3;
  const auto r = Bfgs<double, 2>(o).minimize(Rosenbrock{}, Eigen::Vector2d(-1.2, 1.0));
  CHECK(r.status == BfgsStatus::iteration_limit);
  CHECK(r.iterations == 3);
}

TEST_CASE("options are validated once, with ConfigError") {
  BfgsOptions<double> o;
  o.max_iterations = 0;
  CHECK_THROWS_AS(Bfgs<double>{o}, ConfigError);
  o = {};
  o.gradient_tolerance = -1;
  CHECK_THROWS_AS(Bfgs<double>{o}, ConfigError);
  o = {};
  o.first_step_length = 0;
  CHECK_THROWS_AS(Bfgs<double>{o}, ConfigError);
  StrongWolfeOptions w;
  w.c2 = 1e-5;  // below c1
  CHECK_THROWS_AS(StrongWolfe<double>{w}, ConfigError);
  w = {};
  w.max_evaluations = 1;
  CHECK_THROWS_AS(StrongWolfe<double>{w}, ConfigError);
  BacktrackingOptions b;
  b.shrink = 1.5;
  CHECK_THROWS_AS(Backtracking<double>{b}, ConfigError);
}

TEST_CASE("strong-Wolfe search returns a step satisfying both conditions") {
  // phi(a) = (a - 3)^2 + sin(3a): several local minima; start with a tiny step.
  auto phi = [](double a, double& d) {
    d = 2 * (a - 3) + 3 * std::cos(3 * a);
    return (a - 3) * (a - 3) + std::sin(3 * a);
  };
  double d0;
  const double f0 = phi(0, d0);
  REQUIRE(d0 < 0);
  const StrongWolfe<double> ls;
  for (double a0 : {1e-3, 0.1, 1.0, 10.0}) {
    const auto r = ls(phi, f0, d0, a0);
    CAPTURE(a0);
    REQUIRE(r.status == LineSearchStatus::strong_wolfe);
    CHECK(r.value <= f0 + 1e-4 * r.step * d0);
    CHECK(std::abs(r.slope) <= 0.9 * std::abs(d0));
  }
  const auto up = ls(phi, f0, -d0, 1.0);
  CHECK(up.status == LineSearchStatus::not_descent);
}

TEST_CASE("backtracking policy plugs into Bfgs") {
  BfgsOptions<double> o;
  o.max_iterations = 3000;
  const Bfgs<double, 2, Backtracking<double>> bfgs(o);
  const auto r = bfgs.minimize(Rosenbrock{}, Eigen::Vector2d(-1.2, 1.0));
  CHECK(converged(r.status));
  CHECK((r.x - Eigen::Vector2d(1, 1)).norm() < 1e-3);
}

namespace {

/// Wahba's problem: find the rotation R minimising 0.5 sum |b_i - R a_i|^2,
/// parameterised by a unit quaternion with the retraction q * exp(delta / 2).
struct Wahba {
  Eigen::Matrix3Xd a, b;
  double operator()(const Eigen::Quaterniond& q, Eigen::Vector3d& g) const {
    const Eigen::Matrix3d R = q.toRotationMatrix();
    double f = 0;
    g.setZero();
    for (Eigen::Index i = 0; i < a.cols(); ++i) {
      const Eigen::Vector3d r = b.col(i) - R * a.col(i);
      f += 0.5 * r.squaredNorm();
      // d/d delta of R exp([delta]x) a = -R [a]x, so the gradient is (R' r) x a.
      g += (R.transpose() * r).cross(a.col(i));
    }
    return f;
  }
};

Eigen::Quaterniond quat_exp_retract(const Eigen::Quaterniond& q, const Eigen::Vector3d& d) {
  const double th = d.norm();
  Eigen::Quaterniond e;
  if (th < 1e-12) {
    e = Eigen::Quaterniond(1, 0.5 * d.x(), 0.5 * d.y(), 0.5 * d.z());
  } else {
    const Eigen::Vector3d ax = d / th;
    e = Eigen::Quaterniond(Eigen::AngleAxisd(th, ax));
  }
  return (q * e).normalized();
}

}  // namespace

TEST_CASE("retraction: rotation fit by Wahba's problem on unit quaternions") {
  Rng rng(2024);
  const int n = 40;
  Wahba w{Eigen::Matrix3Xd(3, n), Eigen::Matrix3Xd(3, n)};
  const Eigen::Quaterniond q_true =
      Eigen::Quaterniond(Eigen::AngleAxisd(2.3, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));
  for (int i = 0; i < n; ++i) {
    w.a.col(i) = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    w.b.col(i) = q_true * w.a.col(i) + 0.01 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
  }
  // The gradient against central differences along the retraction.
  const Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity();
  Eigen::Vector3d g0;
  w(q0, g0);
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero(), dummy;
    e[k] = 1e-6;
    const double fd = (w(quat_exp_retract(q0, e), dummy) - w(quat_exp_retract(q0, -e), dummy)) / 2e-6;
    CHECK(std::abs(fd - g0[k]) < 1e-5 * std::max(1.0, std::abs(fd)));
  }

  BfgsOptions<double> o;
  o.max_step_length = 1.0;  // radians: keeps every increment well inside exp's injectivity radius
  const Bfgs<double, 3> bfgs(o);
  const auto r = bfgs.minimize(w, q0, quat_exp_retract);
  CHECK(converged(r.status));
  CHECK(std::abs(r.x.norm() - 1) < 1e-12);

  // Closed form (Kabsch / SVD) for comparison.
  const Eigen::Matrix3d B = w.b * w.a.transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(B, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant();
  const Eigen::Quaterniond q_star(Eigen::Matrix3d(svd.matrixU() * D * svd.matrixV().transpose()));
  CHECK(r.x.angularDistance(q_star) < 1e-6);
  CHECK(r.x.angularDistance(q_true) < 0.02);
  MESSAGE("Wahba: " << r.iterations << " iterations, " << r.evaluations << " evaluations");
}
