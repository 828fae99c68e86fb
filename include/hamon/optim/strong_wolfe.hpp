#pragma once
/// \file
/// Line searches for hamon's quasi-Newton solvers (seed 5.3.1.2: the BFGS
/// step of the articulated tracker). A line search is a policy: a type with
/// a nested `Options` struct (validated once, in its constructor) and a
/// const call operator
///
///     LineSearchResult<Scalar> operator()(Phi&& phi, Scalar phi0, Scalar dphi0,
///                                         Scalar alpha0, Scalar alpha_max) const;
///
/// where `phi(alpha, dphi)` returns phi(alpha) = f(retract(x, alpha p)) and
/// writes its derivative in alpha. Line searches never throw on a failed
/// search; they report a status.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "hamon/core/error.hpp"

namespace hamon::optim {

/// Outcome of one line search.
enum class LineSearchStatus {
  strong_wolfe,       ///< both strong-Wolfe conditions hold at the returned step
  approximate_wolfe,  ///< f is within rounding of phi(0) and the approximate Wolfe slope conditions hold (Hager-Zhang)
  sufficient_decrease,///< only the Armijo condition holds (evaluation or step limit hit); the step is usable
  failed,             ///< no step with sufficient decrease was found
  not_descent,        ///< the direction is not a descent direction (dphi0 >= 0)
  numerical_problem,  ///< phi was not finite even at tiny steps
};

/// A usable status: the returned step decreases the objective sufficiently.
[[nodiscard]] constexpr bool usable(LineSearchStatus s) noexcept {
  return s == LineSearchStatus::strong_wolfe || s == LineSearchStatus::approximate_wolfe ||
         s == LineSearchStatus::sufficient_decrease;
}

template <class Scalar>
struct LineSearchResult {
  Scalar step = 0;     ///< accepted step length alpha (0 when the search failed)
  Scalar value = 0;    ///< phi(step)
  Scalar slope = 0;    ///< phi'(step)
  int evaluations = 0; ///< calls of phi
  LineSearchStatus status = LineSearchStatus::failed;
  /// True when `step` is the argument of the last call of phi, so that the
  /// caller's cached point and gradient belong to it (no re-evaluation).
  bool last_evaluated = false;
};

/// Options of StrongWolfe (dimensionless unless stated).
struct StrongWolfeOptions {
  double c1 = 1e-4;          ///< sufficient-decrease (Armijo) constant, 0 < c1 < c2
  double c2 = 0.9;           ///< curvature constant, c1 < c2 < 1 (0.9 suits quasi-Newton)
  int max_evaluations = 25;  ///< calls of phi per search, >= 2
  double expansion = 4.0;    ///< growth of the step while bracketing, > 1
  double min_relative_width = 1e-12;  ///< a bracket narrower than this times its upper end ends the zoom
  /// Near a minimum f differences drown in rounding; then a step is also
  /// accepted when |f - phi0| <= approximate_epsilon * |phi0| and
  /// c2 phi'(0) <= phi'(a) <= (1 - 2 c1) |phi'(0)| (Hager & Zhang's approximate
  /// Wolfe conditions). >= 0; 0 disables. The effective value is at least 10
  /// machine epsilons of the Scalar.
  double approximate_epsilon = 1e-6;

  void validate() const {
    if (!(c1 > 0 && c1 < 0.5)) throw ConfigError("StrongWolfeOptions.c1", "0 < c1 < 0.5, got " + std::to_string(c1));
    if (!(c2 > c1 && c2 < 1)) throw ConfigError("StrongWolfeOptions.c2", "c1 < c2 < 1, got " + std::to_string(c2));
    if (max_evaluations < 2)
      throw ConfigError("StrongWolfeOptions.max_evaluations", ">= 2, got " + std::to_string(max_evaluations));
    if (!(expansion > 1)) throw ConfigError("StrongWolfeOptions.expansion", "> 1, got " + std::to_string(expansion));
    if (!(min_relative_width > 0 && min_relative_width < 1))
      throw ConfigError("StrongWolfeOptions.min_relative_width", "in (0, 1)");
    if (!(approximate_epsilon >= 0)) throw ConfigError("StrongWolfeOptions.approximate_epsilon", ">= 0");
  }
};

namespace detail {

/// Minimiser of the cubic interpolating (a, fa, da) and (b, fb, db); NaN when
/// the cubic has no real minimiser (the caller then bisects).
template <class Scalar>
Scalar cubic_minimizer(Scalar a, Scalar fa, Scalar da, Scalar b, Scalar fb, Scalar db) {
  const Scalar d1 = da + db - Scalar(3) * (fa - fb) / (a - b);
  const Scalar disc = d1 * d1 - da * db;
  if (!(disc >= 0)) return std::numeric_limits<Scalar>::quiet_NaN();
  const Scalar sgn = b >= a ? Scalar(1) : Scalar(-1);
  const Scalar d2 = sgn * std::sqrt(disc);
  const Scalar den = db - da + Scalar(2) * d2;
  if (den == 0) return std::numeric_limits<Scalar>::quiet_NaN();
  return b - (b - a) * (db + d2 - d1) / den;
}

}  // namespace detail

/// Strong-Wolfe line search: bracketing then zoom with safeguarded cubic
/// interpolation (Nocedal & Wright, Numerical Optimization, Alg. 3.5/3.6).
/// Non-finite phi values are treated as "step too long": the step is cut back
/// (bisected towards the last finite one), so objectives that are undefined
/// far away (e.g. NaN outside a domain) still work.
template <class Scalar>
class StrongWolfe {
 public:
  using Options = StrongWolfeOptions;
  StrongWolfe() : StrongWolfe(Options{}) {}
  explicit StrongWolfe(const Options& o) : o_(o) { o_.validate(); }
  [[nodiscard]] const Options& options() const noexcept { return o_; }

  template <class Phi>
  LineSearchResult<Scalar> operator()(Phi&& phi, Scalar phi0, Scalar dphi0, Scalar alpha0,
                                      Scalar alpha_max = std::numeric_limits<Scalar>::infinity()) const {
    using std::abs;
    LineSearchResult<Scalar> r;
    if (!(dphi0 < 0)) {
      r.status = std::isfinite(dphi0) ? LineSearchStatus::not_descent : LineSearchStatus::numerical_problem;
      return r;
    }
    const Scalar c1 = Scalar(o_.c1), c2 = Scalar(o_.c2);
    const Scalar curvature = -c2 * dphi0;
    auto armijo = [&](Scalar a, Scalar f) { return f <= phi0 + c1 * a * dphi0; };
    const Scalar eps_f = approximate_tolerance(phi0);
    auto approximate = [&](Scalar f, Scalar d) {
      return eps_f > 0 && abs(f - phi0) <= eps_f && d >= Scalar(o_.c2) * dphi0 && d <= -(1 - 2 * c1) * dphi0;
    };

    Scalar a_prev = 0, f_prev = phi0, d_prev = dphi0;
    Scalar a = std::min(alpha0, alpha_max);
    if (!(a > 0)) a = std::min(Scalar(1), alpha_max);
    Scalar upper = alpha_max;  // shrinks when phi is non-finite
    Scalar last_arg = -1;
    auto eval = [&](Scalar s, Scalar& d) {
      ++r.evaluations;
      last_arg = s;
      d = 0;
      const Scalar f = phi(s, d);
      return f;
    };
    auto accept = [&](Scalar s, Scalar f, Scalar d, LineSearchStatus st) {
      r.step = s;
      r.value = f;
      r.slope = d;
      r.status = st;
      r.last_evaluated = (s == last_arg);
      return r;
    };

    // Bracketing phase.
    bool first = true;
    while (r.evaluations < o_.max_evaluations) {
      Scalar d;
      const Scalar f = eval(a, d);
      if (!std::isfinite(f) || !std::isfinite(d)) {
        // Too far: cut back towards the last finite point.
        upper = a;
        a = a_prev + Scalar(0.25) * (a - a_prev);
        if (a - a_prev <= Scalar(o_.min_relative_width) * std::max(a, Scalar(1e-30))) break;
        continue;
      }
      if (!armijo(a, f) && approximate(f, d)) return accept(a, f, d, LineSearchStatus::approximate_wolfe);
      if (!armijo(a, f) || (!first && f >= f_prev)) return zoom(eval, accept, phi0, dphi0, a_prev, f_prev, d_prev, a, f, d, r);
      if (abs(d) <= curvature) return accept(a, f, d, LineSearchStatus::strong_wolfe);
      if (d >= 0) return zoom(eval, accept, phi0, dphi0, a, f, d, a_prev, f_prev, d_prev, r);
      // Still descending: extrapolate (cubic, safeguarded into [a + (a-a_prev), a * expansion]).
      const Scalar lo_ext = a + (a - a_prev);
      const Scalar hi_ext = std::max(lo_ext, a * Scalar(o_.expansion));
      Scalar next = detail::cubic_minimizer(a_prev, f_prev, d_prev, a, f, d);
      if (!std::isfinite(next) || next < lo_ext || next > hi_ext) next = hi_ext;
      a_prev = a;
      f_prev = f;
      d_prev = d;
      first = false;
      if (a >= upper) return accept(a, f, d, LineSearchStatus::sufficient_decrease);  // step limit
      a = std::min(next, upper);
      if (upper < alpha_max) a = std::min(a, a_prev + Scalar(0.5) * (upper - a_prev));
    }
    // Out of evaluations (or of finite values) while bracketing.
    if (a_prev > 0) return accept(a_prev, f_prev, d_prev, LineSearchStatus::sufficient_decrease);
    r.status = (upper < alpha_max || r.evaluations < o_.max_evaluations) ? LineSearchStatus::numerical_problem
                                                                       : LineSearchStatus::failed;
    return r;
  }

 private:
  Scalar approximate_tolerance(Scalar phi0) const {
    if (o_.approximate_epsilon <= 0) return 0;
    const Scalar e = std::max(Scalar(o_.approximate_epsilon), Scalar(10) * std::numeric_limits<Scalar>::epsilon());
    return e * std::abs(phi0);
  }

  template <class Eval, class Accept>
  LineSearchResult<Scalar> zoom(Eval& eval, Accept& accept, Scalar phi0, Scalar dphi0, Scalar lo, Scalar f_lo,
                                Scalar d_lo, Scalar hi, Scalar f_hi, Scalar d_hi,
                                LineSearchResult<Scalar>& r) const {
    using std::abs;
    const Scalar c1 = Scalar(o_.c1), curvature = -Scalar(o_.c2) * dphi0;
    const Scalar eps_f = approximate_tolerance(phi0);
    bool hi_finite = true;
    while (r.evaluations < o_.max_evaluations) {
      const Scalar width = hi - lo;
      if (abs(width) <= Scalar(o_.min_relative_width) * std::max(abs(hi), abs(lo))) break;
      // Safeguard: stay 10 % inside the bracket so that it shrinks.
      const Scalar a_min = std::min(lo, hi) + Scalar(0.1) * abs(width);
      const Scalar a_max = std::max(lo, hi) - Scalar(0.1) * abs(width);
      Scalar a = hi_finite ? detail::cubic_minimizer(lo, f_lo, d_lo, hi, f_hi, d_hi)
                           : std::numeric_limits<Scalar>::quiet_NaN();
      if (!std::isfinite(a) || a < a_min || a > a_max) a = lo + Scalar(0.5) * width;
      Scalar d;
      const Scalar f = eval(a, d);
      if (!std::isfinite(f) || !std::isfinite(d)) {
        hi = a;
        hi_finite = false;
        continue;
      }
      if (f > phi0 + c1 * a * dphi0 || f >= f_lo) {
        if (eps_f > 0 && abs(f - phi0) <= eps_f && d >= Scalar(o_.c2) * dphi0 && d <= -(1 - 2 * c1) * dphi0)
          return accept(a, f, d, LineSearchStatus::approximate_wolfe);
        hi = a;
        f_hi = f;
        d_hi = d;
        hi_finite = true;
      } else {
        if (abs(d) <= curvature) return accept(a, f, d, LineSearchStatus::strong_wolfe);
        if (d * (hi - lo) >= 0) {
          hi = lo;
          f_hi = f_lo;
          d_hi = d_lo;
          hi_finite = true;
        }
        lo = a;
        f_lo = f;
        d_lo = d;
      }
    }
    if (lo > 0 && f_lo < phi0) return accept(lo, f_lo, d_lo, LineSearchStatus::sufficient_decrease);
    r.status = LineSearchStatus::failed;
    return r;
  }

  Options o_;
};

/// Options of Backtracking.
struct BacktrackingOptions {
  double c1 = 1e-4;         ///< sufficient-decrease constant in (0, 1)
  double shrink = 0.5;      ///< step factor after a rejected step, in (0, 1)
  int max_evaluations = 40; ///< calls of phi per search, >= 1

  void validate() const {
    if (!(c1 > 0 && c1 < 1)) throw ConfigError("BacktrackingOptions.c1", "in (0, 1)");
    if (!(shrink > 0 && shrink < 1)) throw ConfigError("BacktrackingOptions.shrink", "in (0, 1)");
    if (max_evaluations < 1) throw ConfigError("BacktrackingOptions.max_evaluations", ">= 1");
  }
};

/// Armijo backtracking: cheaper per iteration than StrongWolfe but without the
/// curvature guarantee (BFGS then skips updates with s'y <= 0).
template <class Scalar>
class Backtracking {
 public:
  using Options = BacktrackingOptions;
  Backtracking() : Backtracking(Options{}) {}
  explicit Backtracking(const Options& o) : o_(o) { o_.validate(); }
  [[nodiscard]] const Options& options() const noexcept { return o_; }

  template <class Phi>
  LineSearchResult<Scalar> operator()(Phi&& phi, Scalar phi0, Scalar dphi0, Scalar alpha0,
                                      Scalar alpha_max = std::numeric_limits<Scalar>::infinity()) const {
    LineSearchResult<Scalar> r;
    if (!(dphi0 < 0)) {
      r.status = std::isfinite(dphi0) ? LineSearchStatus::not_descent : LineSearchStatus::numerical_problem;
      return r;
    }
    Scalar a = std::min(alpha0 > 0 ? alpha0 : Scalar(1), alpha_max);
    bool any_finite = false;
    while (r.evaluations < o_.max_evaluations) {
      Scalar d = 0;
      ++r.evaluations;
      const Scalar f = phi(a, d);
      if (std::isfinite(f) && std::isfinite(d)) {
        any_finite = true;
        if (f <= phi0 + Scalar(o_.c1) * a * dphi0) {
          r.step = a;
          r.value = f;
          r.slope = d;
          r.status = LineSearchStatus::sufficient_decrease;
          r.last_evaluated = true;
          return r;
        }
      }
      a *= Scalar(o_.shrink);
    }
    r.status = any_finite ? LineSearchStatus::failed : LineSearchStatus::numerical_problem;
    return r;
  }

 private:
  Options o_;
};

}  // namespace hamon::optim
