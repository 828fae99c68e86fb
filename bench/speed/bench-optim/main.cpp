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
#include "hamon/sdf.hpp"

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

/// Tracker-like energy: observed points fitted to the SDFs of 10 rigid
/// capsule parts of a human stand-in, with a rigid pose (quaternion +
/// translation). Each point is assigned to its part of least distance (seed
/// 5.3.1.2, "Data association"); E = 1/2 sum d^2.
struct TrackerEnergy {
  struct Part {
    sdf::SdfGridf grid;
    Eigen::Matrix3f part_R_model;
    Eigen::Vector3f part_t_model;
  };
  std::vector<Part> parts;
  Eigen::Matrix3Xf points;  // camera frame, m
  mutable std::vector<int> last_part;  // per point: the part found nearest last time (a search order hint only)

  /// E at model_T_cam = (R, t) and its gradient w.r.t. (omega, t) for the
  /// left perturbation R <- exp(omega) R (omega first).
  float energy(const Eigen::Matrix3f& R, const Eigen::Vector3f& t, Eigen::Matrix<float, 6, 1>& grad) const {
    float e = 0;
    Eigen::Vector3f gw = Eigen::Vector3f::Zero(), gt = Eigen::Vector3f::Zero();
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      const Eigen::Vector3f rp = R * points.col(i);
      const Eigen::Vector3f y = rp + t;
      float best = std::numeric_limits<float>::infinity();
      Eigen::Vector3f best_g = Eigen::Vector3f::Zero();
      // Exact nearest part: try this point's last nearest part first, then
      // skip every part whose cheap lower bound cannot beat the best so far.
      const int first = last_part[std::size_t(i)];
      for (int n = -1; n < int(parts.size()); ++n) {
        const int k = n < 0 ? first : n;
        if (n == first) continue;
        const auto& p = parts[std::size_t(k)];
        const Eigen::Vector3f x = p.part_R_model * y + p.part_t_model;
        if (p.grid.abs_lower_bound(x) >= std::abs(best)) continue;
        Eigen::Vector3f g;
        const float d = p.grid.value_and_gradient(x, g);
        if (std::abs(d) < std::abs(best)) {
          best = d;
          best_g = p.part_R_model.transpose() * g;
          last_part[std::size_t(i)] = k;
        }
      }
      e += 0.5f * best * best;
      gt += best * best_g;
      gw += best * rp.cross(best_g);
    }
    grad << gw, gt;
    return e;
  }
};

struct Pose {
  Eigen::Quaternionf q = Eigen::Quaternionf::Identity();
  Eigen::Vector3f t = Eigen::Vector3f::Zero();
};

Pose retract(const Pose& x, const Eigen::Matrix<float, 6, 1>& d) {
  const Eigen::Vector3f w = d.head<3>();
  const float th = w.norm();
  const Eigen::Quaternionf e = th < 1e-9f ? Eigen::Quaternionf(1, 0.5f * w.x(), 0.5f * w.y(), 0.5f * w.z())
                                          : Eigen::Quaternionf(Eigen::AngleAxisf(th, w / th));
  return {(e * x.q).normalized(), x.t + d.tail<3>()};
}

TrackerEnergy make_tracker_problem(int n_points, std::uint64_t seed, double& build_s, Pose& truth, Pose& start) {
  struct Spec {
    float r, hl;
    Eigen::Vector3f at;
    Eigen::Vector3f axis;  // capsule axis in the model frame
  };
  // Torso, head, upper arms, forearms, thighs, shins (metres, model frame: y up).
  const std::vector<Spec> specs = {
      {0.15f, 0.15f, {0, 0.0f, 0}, {0, 1, 0}},      {0.10f, 0.0f, {0, 0.42f, 0}, {0, 1, 0}},
      {0.045f, 0.12f, {-0.24f, 0.12f, 0}, {0, 1, 0}}, {0.045f, 0.12f, {0.24f, 0.12f, 0}, {0, 1, 0}},
      {0.04f, 0.12f, {-0.24f, -0.18f, 0.06f}, {0, 0.9f, 0.44f}}, {0.04f, 0.12f, {0.24f, -0.18f, 0.06f}, {0, 0.9f, 0.44f}},
      {0.07f, 0.18f, {-0.1f, -0.52f, 0}, {0, 1, 0}},  {0.07f, 0.18f, {0.1f, -0.52f, 0}, {0, 1, 0}},
      {0.05f, 0.18f, {-0.1f, -0.95f, 0}, {0, 1, 0}},  {0.05f, 0.18f, {0.1f, -0.95f, 0}, {0, 1, 0}}};
  TrackerEnergy te;
  Rng rng(seed);
  std::vector<Eigen::Vector3f> model_points;
  const auto t0 = Clock::now();
  for (const auto& s : specs) {
    const auto mesh = sdf::make_capsule_mesh(s.r, s.hl, 32, 8, 8);
    TrackerEnergy::Part p;
    p.grid = sdf::mesh_to_sdf(mesh);
    // model_T_part maps the capsule's z axis onto s.axis at s.at.
    const Eigen::Matrix3f model_R_part =
        Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitZ(), s.axis.normalized()).toRotationMatrix();
    p.part_R_model = model_R_part.transpose();
    p.part_t_model = -(p.part_R_model * s.at);
    te.parts.push_back(std::move(p));
  }
  build_s = Clock::now() - t0;
  // Points sampled uniformly on the part surfaces facing the camera (which
  // sits at -z in the model frame), with 3 mm noise.
  std::vector<sdf::detail::PreparedTriangle<float>> faces;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const auto& s = specs[k];
    const Eigen::Matrix3f R = Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitZ(), s.axis.normalized()).toRotationMatrix();
    auto mesh = sdf::make_capsule_mesh(s.r, s.hl, 32, 8, 8);
    for (Eigen::Index v = 0; v < mesh.vertex_count(); ++v) mesh.vertices.col(v) = R * mesh.vertices.col(v) + s.at;
    for (const auto& t : sdf::detail::prepare_triangles<float>(mesh, 1e-6))
      if (t.normal.z() < -0.1f) faces.push_back(t);
  }
  std::vector<double> cumulative;
  double area = 0;
  for (const auto& t : faces) cumulative.push_back(area += 0.5 * double((t.b - t.a).cross(t.c - t.a).norm()));
  for (int i = 0; i < n_points; ++i) {
    const double pick = rng.uniform(0, area);
    const auto& t = faces[std::size_t(std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin())];
    float u = float(rng.uniform()), w = float(rng.uniform());
    if (u + w > 1) u = 1 - u, w = 1 - w;
    Eigen::Vector3f m = t.a + u * (t.b - t.a) + w * (t.c - t.a);
    m += 0.003f * Eigen::Vector3f(float(rng.normal()), float(rng.normal()), float(rng.normal()));
    model_points.push_back(m);
  }
  // The person 2.5 m in front of the camera, turned 20 degrees.
  truth.q = Eigen::Quaternionf(Eigen::AngleAxisf(0.35f, Eigen::Vector3f(0.1f, 1, 0.05f).normalized()));
  truth.t = Eigen::Vector3f(0.1f, -0.2f, -2.5f);  // model_T_cam
  te.points.resize(3, Eigen::Index(model_points.size()));
  te.last_part.assign(model_points.size(), 0);
  const Eigen::Matrix3f Rinv = truth.q.toRotationMatrix().transpose();
  for (std::size_t i = 0; i < model_points.size(); ++i) te.points.col(Eigen::Index(i)) = Rinv * (model_points[i] - truth.t);
  // Start 10 degrees and 6 cm away, as after a fast inter-frame motion.
  start.q = (Eigen::Quaternionf(Eigen::AngleAxisf(0.17f, Eigen::Vector3f(0.3f, 0.9f, -0.3f).normalized())) * truth.q).normalized();
  start.t = truth.t + Eigen::Vector3f(0.04f, -0.03f, 0.03f);
  return te;
}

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
  int repeats = 21, tracker_repeats = 11, tracker_points = 3000;
  std::uint64_t seed = 1;
  app.add_option("--repeats", repeats, "timed runs per solver and analytic problem (median)")->check(CLI::PositiveNumber);
  app.add_option("--tracker-repeats", tracker_repeats, "timed runs of the tracker-like problem")->check(CLI::PositiveNumber);
  app.add_option("--tracker-points", tracker_points, "observed points of the tracker-like problem")->check(CLI::PositiveNumber);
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

  // ---- tracker-like energy: rigid pose of 10 capsule parts ----
  double build_s = 0;
  Pose truth, start;
  const TrackerEnergy te = make_tracker_problem(tracker_points, seed, build_s, truth, start);
  std::printf("tracker-like problem: %ld points x %zu parts (%ld SDF lookups per evaluation), SDFs built in %.3f s\n",
              long(te.points.cols()), te.parts.size(), long(te.points.cols() * Eigen::Index(te.parts.size())), build_s);
  const float gtol = 1e-4f;
  // hamon: the pose is (quaternion, translation) updated by the retraction.
  auto hamon_tracker = [&](Probe& probe) {
    optim::BfgsOptions<float> o;
    o.max_iterations = 100;
    o.gradient_tolerance = gtol;
    o.value_tolerance = 1e-6f;  // relative
    o.first_step_length = 0.05f;  // m / rad: the first step is steepest descent of unknown scale
    o.max_step_length = 0.5f;
    const optim::Bfgs<float, 6> bfgs(o);
    auto f = [&](const Pose& x, Eigen::Matrix<float, 6, 1>& g) {
      const float v = te.energy(x.q.toRotationMatrix(), x.t, g);
      probe.see(v);
      return v;
    };
    const auto r = bfgs.minimize(f, start, retract);
    Outcome out{"", optim::to_string(r.status), r.iterations, r.evaluations, double(r.value), 0};
    return std::make_pair(out, r.x);
  };
  // LBFGS++: plain 7-vector (q raw, t); the objective normalises q and maps
  // the gradient through the normalisation (no manifold support there).
  auto lbfgs_objective = [&](Probe& probe) {
    return [&](const Eigen::VectorXf& v, Eigen::VectorXf& g) {
      const Eigen::Quaternionf qr(v[0], v[1], v[2], v[3]);
      const float qn = qr.norm();
      const Eigen::Quaternionf q(qr.coeffs() / qn);
      Eigen::Matrix<float, 6, 1> gl;
      const float val = te.energy(q.toRotationMatrix(), v.tail<3>(), gl);
      // Left perturbation: dq = 1/2 (0, omega) q, so omega = 2 vec(dq q*).
      Eigen::Vector4f gq;  // (w, x, y, z)
      const Eigen::Vector4f qv(q.w(), q.x(), q.y(), q.z());
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector4f e = Eigen::Vector4f::Zero();
        e[k] = 1;
        const Eigen::Quaternionf dq(e[0], e[1], e[2], e[3]);
        const Eigen::Vector3f omega = 2.f * (dq * q.conjugate()).vec();
        gq[k] = gl.head<3>().dot(omega);
      }
      gq = (gq - qv * qv.dot(gq)) / qn;  // through q / |q|
      g.resize(7);
      g << gq, gl.tail<3>();
      probe.see(val);
      return val;
    };
  };
  Eigen::VectorXf v0(7);
  v0 << start.q.w(), start.q.x(), start.q.y(), start.q.z(), start.t;
  auto lbfgs_tracker = [&](Probe& probe, bool nocedal) {
    LBFGSpp::LBFGSParam<float> p;
    p.epsilon = gtol;
    p.epsilon_rel = 0;
    p.max_iterations = 100;
    p.past = 1;
    p.delta = 1e-6f;
    p.linesearch = LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_STRONG_WOLFE;
    Eigen::VectorXf v = v0;
    float fx = 0;
    Outcome o;
    auto f = lbfgs_objective(probe);
    try {
      if (nocedal) {
        LBFGSpp::LBFGSSolver<float, LBFGSpp::LineSearchNocedalWright> s(p);
        o.iterations = s.minimize(f, v, fx);
      } else {
        LBFGSpp::LBFGSSolver<float, LBFGSpp::LineSearchBacktracking> s(p);
        o.iterations = s.minimize(f, v, fx);
      }
      o.status = "ok";
    } catch (const std::exception& e) {
      o.status = std::string("threw: ") + e.what();
      fx = float(probe.best);
    }
    o.final_value = fx;
    Pose x;
    x.q = Eigen::Quaternionf(v[0], v[1], v[2], v[3]).normalized();
    x.t = v.tail<3>();
    return std::make_pair(o, x);
  };
  Probe dry;
  dry.reset(-std::numeric_limits<double>::infinity());
  const auto [h0, hx] = hamon_tracker(dry);
  dry.reset(-std::numeric_limits<double>::infinity());
  const auto [l1, lx1] = lbfgs_tracker(dry, false);
  dry.reset(-std::numeric_limits<double>::infinity());
  const auto [l2, lx2] = lbfgs_tracker(dry, true);
  const double target = std::max(h0.final_value, std::min(l1.final_value, l2.final_value));
  Row tr{"tracker-rigid-10parts", {}, 0};
  tr.outcomes.push_back(timed("hamon Bfgs<float,6> retract", tracker_repeats, target, [&](Probe& p) { return hamon_tracker(p).first; }));
  tr.outcomes.push_back(timed("LBFGS++ m=6 Backtracking", tracker_repeats, target, [&](Probe& p) { return lbfgs_tracker(p, false).first; }));
  tr.outcomes.push_back(timed("LBFGS++ m=6 NocedalWright", tracker_repeats, target, [&](Probe& p) { return lbfgs_tracker(p, true).first; }));
  tr.ratio = std::min(tr.outcomes[1].seconds_to_target, tr.outcomes[2].seconds_to_target) / tr.outcomes[0].seconds_to_target;
  print(tr);
  auto pose_error = [&](const Pose& x) {
    return std::make_pair(double(x.q.angularDistance(truth.q)) * 180 / M_PI, double((x.t - truth.t).norm()) * 100);
  };
  const auto [eh_deg, eh_cm] = pose_error(hx);
  const auto [el_deg, el_cm] = pose_error(l1.final_value <= l2.final_value ? lx1 : lx2);
  std::printf("tracker pose error: hamon %.2f deg %.2f cm; LBFGS++ %.2f deg %.2f cm (start: %.1f deg, %.1f cm)\n\n",
              eh_deg, eh_cm, el_deg, el_cm, double(start.q.angularDistance(truth.q)) * 180 / M_PI,
              double((start.t - truth.t).norm()) * 100);

  std::vector<double> ratios;
  for (const auto& r : rows) ratios.push_back(r.ratio);
  ratios.push_back(tr.ratio);
  std::printf("RESULT speedup_vs_lbfgspp=%.3f tracker_speedup_vs_lbfgspp=%.3f tracker_ms=%.3f tracker_evals=%d tracker_err_deg=%.3f\n",
              median(ratios), tr.ratio, tr.outcomes[0].seconds_to_target * 1e3, tr.outcomes[0].evaluations, eh_deg);
  return 0;
}
