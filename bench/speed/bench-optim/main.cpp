// bench-optim: hamon's dense BFGS against LBFGS++ on the same problems in
// one run (seed 5.3.1.2: the tracker's per-frame BFGS). For every problem
// both solvers run to their own convergence; the target value is the worse of
// the two final values, and the time reported is the time until each solver
// first evaluates a value at or below that target (median over repeats),
// so that the ratio compares the time to the same final value.
//
// Ends with: RESULT speedup_vs_lbfgspp=<median over problems> ...
#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <LBFGS.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "hamon/core/random.hpp"
#include "hamon/optim.hpp"
#include "hamon/body.hpp"
#include "hamon/render.hpp"
#include "hamon/track.hpp"

using namespace hamon;

#include <time.h>

/// Thread CPU time: the machine is shared, so wall-clock times of a
/// single-threaded solve would include other processes' load.
struct Clock {
  using time_point = double;
  static double now() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
  }
};

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : v[v.size() / 2];
}

/// Wraps an objective: counts evaluations and records when the value first
/// reaches `target` (seconds since `start`).
struct Probe {
  double target = -std::numeric_limits<double>::infinity();
  Clock::time_point start;
  double reached_s = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  double best = std::numeric_limits<double>::infinity();
  void reset(double t) {
    target = t;
    start = Clock::now();
    reached_s = std::numeric_limits<double>::infinity();
    evaluations = 0;
    best = std::numeric_limits<double>::infinity();
  }
  void see(double f) {
    ++evaluations;
    if (f < best) best = f;
    if (f <= target && !std::isfinite(reached_s))
      reached_s = Clock::now() - start;
  }
};

struct Outcome {
  std::string solver, status;
  int iterations = 0, evaluations = 0;
  double final_value = 0, seconds_to_target = 0;
};

// ---- the test problems ----

template <class S>
struct Rosenbrock {
  template <class V>
  S operator()(const V& x, V& g) const {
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

struct Quadratic {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  Quadratic(int n, double cond, std::uint64_t seed) {
    Rng rng(seed);
    Eigen::MatrixXd M(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) M(i, j) = rng.normal();
    const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(M).householderQ();
    Eigen::VectorXd d(n);
    for (int i = 0; i < n; ++i) d[i] = std::pow(cond, double(i) / (n - 1));
    A = Q * d.asDiagonal() * Q.transpose();
    b.resize(n);
    for (int i = 0; i < n; ++i) b[i] = rng.normal();
  }
  double operator()(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
    g.noalias() = A * x - b;
    return 0.5 * x.dot(g - b);
  }
};

// ---- drivers ----

/// Runs `solve(probe)` `repeats` times; returns the outcome of the last run
/// with the median time to target.
template <class Solve>
Outcome timed(const std::string& name, int repeats, double target, Solve&& solve) {
  Probe probe;
  std::vector<double> times;
  Outcome o;
  for (int r = 0; r < repeats; ++r) {
    probe.reset(target);
    o = solve(probe);
    times.push_back(probe.reached_s);
  }
  o.solver = name;
  o.evaluations = probe.evaluations;
  o.seconds_to_target = median(times);
  return o;
}

template <class S, class F>
Outcome run_hamon(Probe& probe, F f, Eigen::Matrix<S, Eigen::Dynamic, 1> x0, S gtol) {
  optim::BfgsOptions<S> o;
  o.max_iterations = 2000;
  o.gradient_tolerance = gtol;
  const optim::Bfgs<S> bfgs(o);
  auto wrapped = [&](const Eigen::Matrix<S, Eigen::Dynamic, 1>& x, Eigen::Matrix<S, Eigen::Dynamic, 1>& g) {
    const S v = f(x, g);
    probe.see(double(v));
    return v;
  };
  const auto r = bfgs.minimize(wrapped, x0);
  return {"", optim::to_string(r.status), r.iterations, r.evaluations, double(r.value), 0};
}

template <class S, template <class> class LS, class F>
Outcome run_lbfgspp(Probe& probe, F f, Eigen::Matrix<S, Eigen::Dynamic, 1> x, S gtol, int linesearch) {
  LBFGSpp::LBFGSParam<S> p;
  p.epsilon = gtol;
  p.epsilon_rel = 0;
  p.max_iterations = 2000;
  p.linesearch = linesearch;
  LBFGSpp::LBFGSSolver<S, LS> solver(p);
  auto wrapped = [&](const Eigen::Matrix<S, Eigen::Dynamic, 1>& xx, Eigen::Matrix<S, Eigen::Dynamic, 1>& g) {
    const S v = f(xx, g);
    probe.see(double(v));
    return v;
  };
  S fx = 0;
  Outcome o;
  try {
    o.iterations = solver.minimize(wrapped, x, fx);
    o.status = "ok";
  } catch (const std::exception& e) {
    o.status = std::string("threw: ") + e.what();
    fx = S(probe.best);
  }
  o.final_value = double(fx);
  return o;
}

struct Row {
  std::string problem;
  std::vector<Outcome> outcomes;  // hamon first, then the LBFGS++ variants
  double ratio = 0;
};

void print(const Row& row) {
  for (const auto& o : row.outcomes)
    std::printf("%-22s %-28s %-44.44s %6d %6d %14.6e %12.1f\n", row.problem.c_str(), o.solver.c_str(), o.status.c_str(),
                o.iterations, o.evaluations, o.final_value, o.seconds_to_target * 1e6);
  std::printf("%-22s speedup (best LBFGS++ time / hamon time) = %.2f\n\n", row.problem.c_str(), row.ratio);
}

/// Both solvers on a vector problem: a first pass finds the final values,
/// the timed pass measures the time to the worse of them.
template <class S, class F>
Row compare(const std::string& name, F f, const Eigen::Matrix<S, Eigen::Dynamic, 1>& x0, S gtol, int repeats) {
  Probe dry;
  dry.reset(-std::numeric_limits<double>::infinity());
  const double fh = run_hamon<S>(dry, f, x0, gtol).final_value;
  dry.reset(-std::numeric_limits<double>::infinity());
  const double fl1 = run_lbfgspp<S, LBFGSpp::LineSearchBacktracking>(dry, f, x0, gtol, LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_STRONG_WOLFE).final_value;
  dry.reset(-std::numeric_limits<double>::infinity());
  const double fl2 = run_lbfgspp<S, LBFGSpp::LineSearchNocedalWright>(dry, f, x0, gtol, LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_STRONG_WOLFE).final_value;
  auto finite_or_inf = [](double v) { return std::isfinite(v) ? v : std::numeric_limits<double>::infinity(); };
  const double target = std::max({finite_or_inf(fh), std::min(finite_or_inf(fl1), finite_or_inf(fl2))});
  Row row{name, {}, 0};
  row.outcomes.push_back(timed("hamon Bfgs (StrongWolfe)", repeats, target, [&](Probe& p) { return run_hamon<S>(p, f, x0, gtol); }));
  row.outcomes.push_back(timed("LBFGS++ m=6 Backtracking", repeats, target, [&](Probe& p) {
    return run_lbfgspp<S, LBFGSpp::LineSearchBacktracking>(p, f, x0, gtol, LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_STRONG_WOLFE);
  }));
  row.outcomes.push_back(timed("LBFGS++ m=6 NocedalWright", repeats, target, [&](Probe& p) {
    return run_lbfgspp<S, LBFGSpp::LineSearchNocedalWright>(p, f, x0, gtol, LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_STRONG_WOLFE);
  }));
  const double peer = std::min(row.outcomes[1].seconds_to_target, row.outcomes[2].seconds_to_target);
  row.ratio = peer / row.outcomes[0].seconds_to_target;
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench-optim: hamon's BFGS against LBFGS++ (time to the same final value)"};
  int repeats = 21, tracker_repeats = 11, tracker_points = 1500;
  std::uint64_t seed = 1;
  app.add_option("--repeats", repeats, "timed runs per solver and analytic problem (median)")->check(CLI::PositiveNumber);
  app.add_option("--tracker-repeats", tracker_repeats, "timed runs of the tracker-like problem")->check(CLI::PositiveNumber);
  app.add_option("--tracker-points", tracker_points, "observed points of the tracker problem (the tracker default is 1500)")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of the random problems");
  CLI11_PARSE(app, argc, argv);

  std::printf("%-22s %-28s %-44s %6s %6s %14s %12s\n", "problem", "solver", "status", "iter", "evals", "final value",
              "cpu_us_to_tgt");
  std::vector<Row> rows;
  {
    Eigen::VectorXd x0(2);
    x0 << -1.2, 1.0;
    rows.push_back(compare<double>("rosenbrock-2d-double", Rosenbrock<double>{}, x0, 1e-6, repeats));
    Eigen::VectorXf x0f(2);
    x0f << -1.2f, 1.0f;
    rows.push_back(compare<float>("rosenbrock-2d-float", Rosenbrock<float>{}, x0f, 1e-4f, repeats));
    rows.push_back(compare<double>("rosenbrock-10d-double", Rosenbrock<double>{}, Eigen::VectorXd::Zero(10).eval(), 1e-6, repeats));
    rows.push_back(compare<double>("rosenbrock-100d-double", Rosenbrock<double>{}, Eigen::VectorXd::Zero(100).eval(), 1e-6, repeats));
    const Quadratic q20(20, 1e6, seed + 20);
    rows.push_back(compare<double>("quadratic-20d-cond1e6", std::cref(q20), Eigen::VectorXd::Zero(20).eval(), 1e-6, repeats));
    const Quadratic q6(6, 1e3, seed + 6);
    rows.push_back(compare<double>("quadratic-6d-cond1e3", std::cref(q6), Eigen::VectorXd::Zero(6).eval(), 1e-6, repeats));
  }
  for (const auto& r : rows) print(r);

  // ---- the tracker's own energy: track::ArticulatedEnergy of a rendered Human10 ----
  // One noisy QVGA frame of a waving person; the start is the true pose moved
  // by 4 cm and 0.12 rad per part, as between two frames of a fast motion.
  static const body::Human10 human;
  auto rig = std::make_shared<const body::BodyRig<body::Human10>>(human);
  const auto build0 = Clock::now();
  const track::TrackerModel<body::Human10> model(rig);
  const double build_s = Clock::now() - build0;
  const auto mb = body::MotionBody::of(*rig, 1.0);
  const body::Motion motion = body::placed(body::motions::wave(mb, 4), 2.7, 0.0, 1.8);
  render::SequenceOptions so;
  so.camera.tilt_rad = 0.25;
  so.frames = 1;
  so.start_time_s = 1.0;
  const auto frame = render::SyntheticSequence([&](double t) { return body::pose_body(*rig, motion(t)); }, so).frame(0);
  track::ObservationOptions oo;
  oo.max_points = tracker_points;
  const auto obs = track::Observation::from_depth(frame.depth_mm.view(), frame.mask.view(), frame.intrinsics, oo);
  using TPose = track::TrackerModel<body::Human10>::Pose;
  using TTangent = TPose::Tangent;
  const Transformd cw = so.camera.world_T_camera().inverse();
  TPose truth = motion(so.start_time_s);
  truth.translation = cw * truth.translation;
  truth.rotations[0] = cw.rotation * truth.rotations[0];
  TTangent d0;
  {
    Rng r(seed + 99);
    for (int k = 0; k < TPose::tangent_dim; ++k) d0(k) = k < 3 ? r.uniform(-0.04, 0.04) : r.uniform(-0.12, 0.12);
    d0(TPose::scale_index) = 0;
  }
  const TPose start = truth.retract(d0);
  const track::ArticulatedEnergy<body::Human10> energy(model, obs);
  std::printf("tracker energy: Human10, %ld observed points, 10 part SDFs (built in %.2f s), reciprocal term lambda 0.2\n",
              long(obs.points.cols()), build_s);
  const double gtol = 1e-9;
  // hamon: BFGS on the pose manifold through TreePose::retract (the tracker's solver settings)
  auto hamon_tracker = [&](Probe& probe) {
    optim::BfgsOptions<double> o;
    o.max_iterations = 200;
    o.gradient_tolerance = gtol;
    o.value_tolerance = 1e-9;
    o.first_step_length = 0.02;
    o.max_step_length = 0.25;
    const optim::Bfgs<double, TPose::tangent_dim> bfgs(o);
    auto f = [&](const TPose& x, TTangent& g) {
      const double v = energy(x, g);
      probe.see(v);
      return v;
    };
    const auto r = bfgs.minimize(f, start, [](const TPose& x, const TTangent& d) { return x.retract(d); });
    Outcome out{"", optim::to_string(r.status), r.iterations, r.evaluations, r.value, 0};
    return std::make_pair(out, r.x);
  };
  // LBFGS++ has no manifold support: it works on the tangent vector delta of
  // start.retract(delta), whose gradient is the energy's tangent gradient
  // transported to start (exact at delta = 0, first order elsewhere).
  auto lbfgs_tracker = [&](Probe& probe, bool nocedal) {
    LBFGSpp::LBFGSParam<double> p;
    p.epsilon = gtol;
    p.epsilon_rel = 0;
    p.max_iterations = 200;
    p.past = 1;
    p.delta = 1e-9;
    p.linesearch = LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_STRONG_WOLFE;
    Eigen::VectorXd v = Eigen::VectorXd::Zero(TPose::tangent_dim);
    auto f = [&](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
      const TPose pose = start.retract(TTangent(x));
      TTangent gt;
      const double e = energy(pose, gt);
      // d/d delta of E(start.retract(delta)): the tangent gradient at `pose`
      // pulled back through the retraction, by central differences of the
      // retraction only (cheap: no energy evaluation)
      Eigen::Matrix<double, TPose::tangent_dim, TPose::tangent_dim> J;
      const double h = 1e-7;
      for (int k = 0; k < TPose::tangent_dim; ++k) {
        TTangent dx = TTangent(x);
        dx(k) += h;
        const TTangent up = pose.local(start.retract(dx));
        dx(k) -= 2 * h;
        const TTangent dn = pose.local(start.retract(dx));
        J.col(k) = (up - dn) / (2 * h);
      }
      g = J.transpose() * gt;
      probe.see(e);
      return e;
    };
    double fx = 0;
    Outcome o;
    try {
      if (nocedal) {
        LBFGSpp::LBFGSSolver<double, LBFGSpp::LineSearchNocedalWright> s(p);
        o.iterations = s.minimize(f, v, fx);
      } else {
        LBFGSpp::LBFGSSolver<double, LBFGSpp::LineSearchBacktracking> s(p);
        o.iterations = s.minimize(f, v, fx);
      }
      o.status = "ok";
    } catch (const std::exception& e) {
      o.status = std::string("threw: ") + e.what();
      fx = probe.best;
    }
    o.final_value = fx;
    return std::make_pair(o, start.retract(TTangent(v)));
  };
  Probe dry;
  dry.reset(-std::numeric_limits<double>::infinity());
  const auto [h0, hx] = hamon_tracker(dry);
  dry.reset(-std::numeric_limits<double>::infinity());
  const auto [l1, lx1] = lbfgs_tracker(dry, false);
  dry.reset(-std::numeric_limits<double>::infinity());
  const auto [l2, lx2] = lbfgs_tracker(dry, true);
  const double target = std::max(h0.final_value, std::min(l1.final_value, l2.final_value));
  Row tr{"tracker-human10", {}, 0};
  tr.outcomes.push_back(timed("hamon Bfgs<double,34> retract", tracker_repeats, target, [&](Probe& p) { return hamon_tracker(p).first; }));
  tr.outcomes.push_back(timed("LBFGS++ m=6 Backtracking", tracker_repeats, target, [&](Probe& p) { return lbfgs_tracker(p, false).first; }));
  tr.outcomes.push_back(timed("LBFGS++ m=6 NocedalWright", tracker_repeats, target, [&](Probe& p) { return lbfgs_tracker(p, true).first; }));
  tr.ratio = std::min(tr.outcomes[1].seconds_to_target, tr.outcomes[2].seconds_to_target) / tr.outcomes[0].seconds_to_target;
  print(tr);
  auto joint_err = [&](const TPose& x) {
    const auto a = rig->joints(model.tree().forward(x)), b = rig->joints(model.tree().forward(truth));
    double e = 0;
    for (std::size_t j = 0; j < kJointCount; ++j) e += (a.positions[j] - b.positions[j]).norm() / double(kJointCount);
    return e;
  };
  const double eh = joint_err(hx), el = joint_err(l1.final_value <= l2.final_value ? lx1 : lx2);
  std::printf("tracker joint error after the solve: hamon %.4f m, LBFGS++ %.4f m (start %.4f m)\n\n", eh, el, joint_err(start));

  std::vector<double> ratios;
  for (const auto& r : rows) ratios.push_back(r.ratio);
  ratios.push_back(tr.ratio);
  std::printf("RESULT speedup_vs_lbfgspp=%.3f tracker_speedup_vs_lbfgspp=%.3f tracker_ms=%.3f tracker_evals=%d tracker_err_m=%.4f\n",
              median(ratios), tr.ratio, tr.outcomes[0].seconds_to_target * 1e3, tr.outcomes[0].evaluations, eh);
  return 0;
}
