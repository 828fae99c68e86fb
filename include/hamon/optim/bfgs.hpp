#pragma once
/// \file
/// Dense BFGS quasi-Newton minimiser (seed 5.3.1.2, "Optimization": the pose
/// step of the DART-style tracker), with a line-search policy and a
/// caller-supplied retraction so that parameters living on a manifold (the
/// unit quaternions of a pose) are updated by local increments.
///
/// The objective is any callable `Scalar f(const X& x, Vector& grad)` that
/// returns f(x) and writes the gradient of delta -> f(retract(x, delta)) at
/// delta = 0 (the gradient in the tangent space, dimension n). For plain
/// vectors (the default retraction x + delta) this is the ordinary gradient.
///
/// Along a search direction p the line search uses phi'(alpha) =
/// grad(x_alpha) . p with x_alpha = retract(x, alpha p). This is exact when
/// retract(retract(x, a p), e p) == retract(x, (a + e) p), which holds for
/// the exponential map of a Lie group in body or space coordinates (e.g.
/// q * exp(delta / 2) for quaternions) and for x + delta; for other
/// retractions it is a first-order approximation. Gradient differences of
/// the BFGS update are taken in these local coordinates (identity vector
/// transport), the usual choice for poses.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "hamon/core/assert.hpp"
#include "hamon/core/error.hpp"
#include "hamon/optim/strong_wolfe.hpp"

namespace hamon::optim {

/// Why the minimiser stopped.
enum class BfgsStatus {
  converged_gradient,  ///< ||grad||_inf <= gradient_tolerance
  converged_value,     ///< relative decrease of f over one iteration <= value_tolerance
  iteration_limit,     ///< max_iterations reached
  line_search_failed,  ///< no acceptable step, even along steepest descent (e.g. non-smooth minimum)
  numerical_problem,   ///< f or its gradient is not finite at the start or everywhere tried
};

[[nodiscard]] constexpr const char* to_string(BfgsStatus s) noexcept {
  switch (s) {
    case BfgsStatus::converged_gradient: return "converged_gradient";
    case BfgsStatus::converged_value: return "converged_value";
    case BfgsStatus::iteration_limit: return "iteration_limit";
    case BfgsStatus::line_search_failed: return "line_search_failed";
    case BfgsStatus::numerical_problem: return "numerical_problem";
  }
  return "unknown";
}

/// True for the two convergence statuses.
[[nodiscard]] constexpr bool converged(BfgsStatus s) noexcept {
  return s == BfgsStatus::converged_gradient || s == BfgsStatus::converged_value;
}

/// Options of Bfgs. Tolerances are in the units of f and of its gradient
/// (f units per tangent unit: metres, radians for a pose).
template <class Scalar>
struct BfgsOptions {
  int max_iterations = 100;                 ///< >= 1
  Scalar gradient_tolerance = Scalar(1e-6); ///< stop when ||grad||_inf <= this (>= 0)
  /// Stop when (f_prev - f) <= value_tolerance * max(|f_prev|, |f|), a purely
  /// relative decrease, so that energies of any scale (a tracker's sum of
  /// squared metres is ~1e-3) are treated alike; also when the quasi-Newton
  /// model's predicted decrease -grad . p falls below value_tolerance * |f|
  /// (>= 0; 0 disables both).
  Scalar value_tolerance = std::is_same_v<Scalar, float> ? Scalar(1e-7) : Scalar(1e-12);
  /// Tangent-space length of the first trial step (the first direction is
  /// steepest descent, whose scale is unknown), > 0.
  Scalar first_step_length = Scalar(1);
  /// Upper bound of ||alpha p||_2 for every step, > 0 (infinity = none). A pose
  /// tracker sets it to keep quaternion increments well below pi.
  Scalar max_step_length = std::numeric_limits<Scalar>::infinity();

  void validate() const {
    if (max_iterations < 1) throw ConfigError("BfgsOptions.max_iterations", ">= 1, got " + std::to_string(max_iterations));
    if (!(gradient_tolerance >= 0)) throw ConfigError("BfgsOptions.gradient_tolerance", ">= 0");
    if (!(value_tolerance >= 0)) throw ConfigError("BfgsOptions.value_tolerance", ">= 0");
    if (!(first_step_length > 0) || !std::isfinite(double(first_step_length)))
      throw ConfigError("BfgsOptions.first_step_length", "a finite value > 0");
    if (!(max_step_length > 0)) throw ConfigError("BfgsOptions.max_step_length", "> 0");
  }
};

/// The default retraction: x + delta.
struct AdditiveRetraction {
  template <class X, class D>
  X operator()(const X& x, const D& delta) const {
    return X(x + delta);
  }
};

/// Result of Bfgs::minimize.
template <class Scalar, int N, class X>
struct BfgsResult {
  using Vector = Eigen::Matrix<Scalar, N, 1>;
  using Matrix = Eigen::Matrix<Scalar, N, N>;
  X x;                     ///< best point found (the last accepted iterate)
  Scalar value = 0;        ///< f(x)
  Vector gradient;         ///< tangent gradient at x
  Matrix inverse_hessian;  ///< the final BFGS inverse-Hessian approximation (warm start of the next solve)
  BfgsStatus status = BfgsStatus::numerical_problem;
  int iterations = 0;      ///< accepted steps
  int evaluations = 0;     ///< calls of the objective
};

namespace detail {
template <class T>
concept EigenDense = std::is_base_of_v<Eigen::EigenBase<T>, T>;
}

/// Dense BFGS (inverse-Hessian form, Nocedal & Wright Alg. 6.1) over a
/// tangent space of dimension N (a compile-time size, or Eigen::Dynamic).
/// `LineSearch` is a policy (StrongWolfe<Scalar> by default, see
/// strong_wolfe.hpp). Never throws on a failed search: the result says why
/// it stopped. With a fixed N the solve allocates nothing.
template <class Scalar, int N = Eigen::Dynamic, class LineSearch = StrongWolfe<Scalar>>
class Bfgs {
  static_assert(std::is_floating_point_v<Scalar>, "Bfgs needs a floating-point Scalar");
  static_assert(N == Eigen::Dynamic || N > 0, "Bfgs: N must be positive or Eigen::Dynamic");

 public:
  using Vector = Eigen::Matrix<Scalar, N, 1>;
  using Matrix = Eigen::Matrix<Scalar, N, N>;
  using Options = BfgsOptions<Scalar>;

  Bfgs() : Bfgs(Options{}) {}
  explicit Bfgs(const Options& o, LineSearch ls = LineSearch{}) : o_(o), ls_(std::move(ls)) { o_.validate(); }
  [[nodiscard]] const Options& options() const noexcept { return o_; }
  [[nodiscard]] const LineSearch& line_search() const noexcept { return ls_; }

  /// Minimises f over vectors from x0 with the retraction x + delta.
  template <class F>
  BfgsResult<Scalar, N, Vector> minimize(F&& f, const Vector& x0) const {
    return minimize(std::forward<F>(f), x0, AdditiveRetraction{}, x0.size());
  }

  /// Minimises f from x0 (any copyable type X) with `retract(x, delta) -> X`.
  /// `tangent_dim` is n (defaults to N, or to x0.size() for an Eigen vector).
  /// `inverse_hessian0`, if given (n x n, symmetric positive definite), warm
  /// starts the solve, e.g. with the previous frame's result.
  template <class F, class X, class Retract>
  BfgsResult<Scalar, N, X> minimize(F&& f, const X& x0, Retract&& retract, Eigen::Index tangent_dim = -1,
                                    const Matrix* inverse_hessian0 = nullptr) const {
    Eigen::Index n = tangent_dim;
    if (n < 0) {
      if constexpr (N != Eigen::Dynamic) {
        n = N;
      } else if constexpr (detail::EigenDense<X>) {
        n = x0.size();
      }
    }
    HAMON_ASSERT(n > 0, "Bfgs::minimize: give the tangent dimension for a non-vector parameter type");
    HAMON_ASSERT(N == Eigen::Dynamic || n == N, "tangent dimension " << n << " differs from N = " << N);

    BfgsResult<Scalar, N, X> r{x0, Scalar(0), Vector::Zero(n), Matrix::Identity(n, n),
                               BfgsStatus::numerical_problem, 0, 0};
    Vector& g = r.gradient;
    r.value = f(r.x, g);
    r.evaluations = 1;
    if (!std::isfinite(r.value) || !g.allFinite()) return r;  // numerical_problem

    bool have_h = inverse_hessian0 != nullptr;
    if (have_h) {
      HAMON_ASSERT(inverse_hessian0->rows() == n && inverse_hessian0->cols() == n,
                   "inverse_hessian0 is " << inverse_hessian0->rows() << 'x' << inverse_hessian0->cols());
      r.inverse_hessian = *inverse_hessian0;
    }
    Matrix& H = r.inverse_hessian;

    Vector p(n), g_trial(n), s(n), y(n), Hy(n);
    X x_trial = r.x;
    Scalar alpha_evaluated = -1;

    auto converged_on_gradient = [&] { return g.template lpNorm<Eigen::Infinity>() <= o_.gradient_tolerance; };
    if (converged_on_gradient()) {
      r.status = BfgsStatus::converged_gradient;
      return r;
    }

    bool steepest_retry = false;
    for (;;) {
      if (r.iterations >= o_.max_iterations) {
        r.status = BfgsStatus::iteration_limit;
        return r;
      }
      p.noalias() = -H * g;
      Scalar dphi0 = g.dot(p);
      if (!(dphi0 < 0)) {
        // H lost positive definiteness (rounding): restart from steepest descent.
        H.setIdentity();
        have_h = false;
        p = -g;
        dphi0 = -g.squaredNorm();
      }
      // The quasi-Newton model predicts a decrease of about -dphi0 / 2 for the
      // unit step; below the value tolerance (often below f's own rounding
      // noise) a line search would only burn evaluations.
      if (have_h && o_.value_tolerance > 0 && -dphi0 <= o_.value_tolerance * std::abs(r.value)) {
        r.status = BfgsStatus::converged_value;
        return r;
      }
      const Scalar pnorm = p.norm();
      Scalar alpha0 = Scalar(1);
      if (!have_h) alpha0 = std::min(Scalar(1), o_.first_step_length / pnorm);
      const Scalar alpha_max = std::isfinite(o_.max_step_length) ? o_.max_step_length / pnorm
                                                                 : std::numeric_limits<Scalar>::infinity();
      alpha0 = std::min(alpha0, alpha_max);

      auto phi = [&](Scalar alpha, Scalar& dphi) -> Scalar {
        x_trial = retract(r.x, (alpha * p).eval());
        const Scalar v = f(x_trial, g_trial);
        alpha_evaluated = alpha;
        dphi = g_trial.dot(p);
        return v;
      };
      LineSearchResult<Scalar> ls = ls_(phi, r.value, dphi0, alpha0, alpha_max);
      r.evaluations += ls.evaluations;

      if (!usable(ls.status)) {
        if (ls.status == LineSearchStatus::numerical_problem) {
          r.status = BfgsStatus::numerical_problem;
          return r;
        }
        if (have_h && !steepest_retry) {
          // The quasi-Newton model misled the search: forget it once.
          H.setIdentity();
          have_h = false;
          steepest_retry = true;
          continue;
        }
        r.status = BfgsStatus::line_search_failed;
        return r;
      }
      steepest_retry = false;
      if (!ls.last_evaluated || alpha_evaluated != ls.step) {
        x_trial = retract(r.x, (ls.step * p).eval());
        ls.value = f(x_trial, g_trial);
        ++r.evaluations;
      }
      s = ls.step * p;
      y = g_trial - g;
      const Scalar f_prev = r.value;
      r.x = x_trial;
      r.value = ls.value;
      g = g_trial;
      ++r.iterations;

      // BFGS update of the inverse Hessian; skipped when the curvature
      // condition fails (possible after a sufficient-decrease-only step).
      const Scalar sy = s.dot(y);
      if (sy > std::numeric_limits<Scalar>::epsilon() * s.norm() * y.norm()) {
        if (!have_h) {
          H *= sy / y.squaredNorm();  // Nocedal & Wright (6.20): scale before the first update
          have_h = true;
        }
        const Scalar rho = Scalar(1) / sy;
        Hy.noalias() = H * y;
        const Scalar c = rho * rho * y.dot(Hy) + rho;
        // H += c s s' - rho (s Hy' + Hy s'), one vectorised pass over the columns.
        for (Eigen::Index j = 0; j < n; ++j) H.col(j) += (c * s[j] - rho * Hy[j]) * s - (rho * s[j]) * Hy;
      }

      if (converged_on_gradient()) {
        r.status = BfgsStatus::converged_gradient;
        return r;
      }
      if (o_.value_tolerance > 0 &&
          f_prev - r.value <= o_.value_tolerance * std::max(std::abs(f_prev), std::abs(r.value))) {
        r.status = BfgsStatus::converged_value;
        return r;
      }
    }
  }

 private:
  Options o_;
  LineSearch ls_;
};

}  // namespace hamon::optim
