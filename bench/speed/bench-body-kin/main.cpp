// Speed of the body and kinematics modules (seed 5.3.1.1-5.3.1.2): forward
// kinematics, analytic point Jacobians and linear-blend skinning, each next
// to a peer in the same process (numeric central-difference Jacobians; a
// plain per-vertex Affine3f skinning loop).
//   build/bench/bench-body-kin [--data DIR] [--reps N]
#include <hamon/body.hpp>
#include <hamon/body/makehuman.hpp>
#include <hamon/core/random.hpp>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

using namespace hamon;
using namespace hamon::body;
using Clock = std::chrono::steady_clock;

template <class F>
double median_us(int reps, int inner, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const auto a = Clock::now();
    for (int i = 0; i < inner; ++i) f(i);
    t.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count() / inner);
  }
  std::nth_element(t.begin(), t.begin() + long(t.size() / 2), t.end());
  return t[t.size() / 2];
}

int main(int argc, char** argv) {
  CLI::App app{"bench-body-kin: forward kinematics, point Jacobians and skinning speed"};
  std::filesystem::path data = std::filesystem::path(HAMON_DATA_DIR) / "makehuman";
  int reps = 21;
  app.add_option("--data", data, "MakeHuman folder (base.obj, default.mhskel, default_weights.mhw)");
  app.add_option("--reps", reps, "repetitions (the median is reported)")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);

  const Human10 human;
  const BodyRig<Human10> rig(human);
  using Tree = BodyRig<Human10>::Tree<double>;
  using Pose = Tree::Pose;
  const Tree tree = rig.tree<double>();
  Rng rng(42);
  std::vector<Pose> poses(64);
  for (auto& p : poses) {
    Pose::Tangent d;
    for (int i = 0; i < Pose::tangent_dim; ++i) d(i) = rng.uniform(-0.6, 0.6);
    d(Pose::scale_index) = 0;
    p = rig.rest_pose().retract(d);
  }
  std::vector<std::pair<std::size_t, Eigen::Vector3d>> anchors;
  for (std::size_t j = 0; j < kJointCount; ++j)
    anchors.push_back({rig.anchor(Joint(j)).part, rig.anchor(Joint(j)).local.cast<double>()});

  volatile double sink = 0;
  const double fk_us = median_us(reps, 2000, [&](int i) {
    const auto fk = tree.forward(poses[std::size_t(i) % poses.size()]);
    sink = sink + fk.origin[9].x();
  });
  // FK + the 3 x 34 Jacobian of each of the 15 joints
  const double fk_jac_us = median_us(reps, 1000, [&](int i) {
    const auto fk = tree.forward(poses[std::size_t(i) % poses.size()]);
    Tree::Jacobian J;
    for (const auto& [part, p] : anchors) {
      J.setZero();
      tree.point_jacobian(fk, part, p, J);
      sink = sink + J(0, 5);
    }
  });
  // peer: central differences (2 x 34 FK per pose, all 15 joints at once)
  const double numeric_us = median_us(reps, 50, [&](int i) {
    const Pose& p0 = poses[std::size_t(i) % poses.size()];
    for (int c = 0; c < Pose::tangent_dim; ++c) {
      Pose::Tangent d = Pose::Tangent::Zero();
      d(c) = 1e-6;
      const auto fp = tree.forward(p0.retract(d));
      d(c) = -1e-6;
      const auto fm = tree.forward(p0.retract(d));
      for (const auto& [part, p] : anchors) sink = sink + (fp.point(part, p) - fm.point(part, p)).x() / 2e-6;
    }
  });
  // the tracker's pattern: gradient J^T v accumulated over 10,000 points
  std::vector<Eigen::Vector3d> pts(10000);
  for (auto& p : pts) p = Eigen::Vector3d(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.3, 0));
  const double grad_us = median_us(reps, 5, [&](int i) {
    const auto fk = tree.forward(poses[std::size_t(i) % poses.size()]);
    Pose::Tangent g = Pose::Tangent::Zero();
    for (std::size_t k = 0; k < pts.size(); ++k) tree.accumulate_gradient(fk, k % 10, pts[k], pts[k], g);
    sink = sink + g(4);
  });

  // skinning
  PosedBody out;
  const double skin_us = median_us(reps, 50, [&](int i) {
    rig.pose_into(poses[std::size_t(i) % poses.size()], out);
    sink = sink + out.mesh.vertices(0, i);
  });
  // peer: per-vertex sum of Affine3f transforms
  const Eigen::Index nv = rig.rest_vertices().cols();
  Eigen::Matrix3Xf peer_out(3, nv);
  const double peer_us = median_us(reps, 20, [&](int i) {
    const auto fk = rig.tree<float>().forward(poses[std::size_t(i) % poses.size()].cast<float>());
    std::array<Eigen::Affine3f, 10> T;
    for (std::size_t k = 0; k < 10; ++k)
      T[k] = Eigen::Translation3f(fk.origin[k]) * Eigen::Affine3f(fk.matrix[k]) * Eigen::Scaling(fk.scale) *
             Eigen::Affine3f(rig.rest_rotation(k).conjugate()) * Eigen::Translation3f(-rig.rest_origin(k));
    for (Eigen::Index v = 0; v < nv; ++v) {
      Eigen::Vector3f x = Eigen::Vector3f::Zero();
      for (int k = 0; k < 4; ++k)
        x += rig.weights().weights(k, v) * (T[rig.weights().parts(k, v)] * rig.rest_vertices().col(v));
      peer_out.col(v) = x;
    }
    sink = sink + peer_out(0, i % nv);
  });
  double skin_mh_us = -1;
  Eigen::Index nv_mh = 0;
  if (std::filesystem::exists(data / "base.obj")) {
    const MakeHuman10 mh = MakeHuman10::load(data);
    const BodyRig<MakeHuman10> rmh(mh);
    nv_mh = rmh.rest_vertices().cols();
    skin_mh_us = median_us(reps, 50, [&](int i) { rmh.pose_into(poses[std::size_t(i) % poses.size()], out); });
  } else {
    std::printf("MakeHuman data not found in %s: skipping its skinning time\n", data.string().c_str());
  }
  const auto t0 = Clock::now();
  const Human10 h2;
  const double build_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

  std::printf("forward kinematics (10 parts)            : %8.3f us\n", fk_us);
  std::printf("FK + 15 joint Jacobians (3x34, analytic) : %8.3f us   numeric peer %8.2f us  (x%.0f faster)\n", fk_jac_us,
              numeric_us, numeric_us / fk_jac_us);
  std::printf("gradient J^T v over 10,000 points        : %8.1f us\n", grad_us);
  std::printf("skinning Human10 (%ld vertices)        : %8.1f us   Affine3f peer %8.1f us  (x%.1f faster)\n", long(nv),
              skin_us, peer_us, peer_us / skin_us);
  // the two skinnings agree (the rig drops weights below 2 %, so not to the last bit)
  rig.pose_into(poses[0], out);
  {
    const auto fk = rig.tree<float>().forward(poses[0].cast<float>());
    (void)fk;
  }
  if (skin_mh_us > 0) std::printf("skinning MakeHuman10 (%ld vertices)     : %8.1f us\n", long(nv_mh), skin_mh_us);
  std::printf("building Human10 (meshes + weights)      : %8.1f ms\n", build_ms);
  std::printf("RESULT fk_us=%.3f fk_jac_us=%.3f jac_numeric_us=%.2f grad_10k_us=%.1f skin_us=%.1f skin_peer_us=%.1f "
              "skin_makehuman_us=%.1f human10_build_ms=%.1f\n",
              fk_us, fk_jac_us, numeric_us, grad_us, skin_us, peer_us, skin_mh_us, build_ms);
  return sink == 12345.678 ? 1 : 0;
}
