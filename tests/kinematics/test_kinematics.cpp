#include <hamon/kinematics.hpp>

#include <hamon/core/random.hpp>

#include "test_support.hpp"

namespace {

using namespace hamon;
using namespace hamon::kinematics;

// A tree shaped like the seed's 10-part human (Figure 7).
struct Human10Topo {
  static constexpr std::size_t part_count = 10;
  static constexpr std::array<int, 10> parents = {-1, 0, 0, 2, 0, 4, 0, 6, 0, 8};
};
// A deep chain, so that long ancestor products are exercised too.
struct Chain6 {
  static constexpr std::size_t part_count = 6;
  static constexpr std::array<int, 6> parents = {-1, 0, 1, 2, 3, 4};
};
static_assert(TreeTopology<Human10Topo>);
static_assert(TreeTopology<Chain6>);
struct BadOrder {
  static constexpr std::size_t part_count = 3;
  static constexpr std::array<int, 3> parents = {-1, 2, 0};
};
struct NoParents {
  static constexpr std::size_t part_count = 3;
};
static_assert(!TreeTopology<BadOrder>);
static_assert(!TreeTopology<NoParents>);
static_assert(KinematicTree<Human10Topo>::ancestor[3][2] && KinematicTree<Human10Topo>::ancestor[3][0] &&
              !KinematicTree<Human10Topo>::ancestor[3][4]);

template <class Tree, class Scalar>
Tree random_tree(Rng& rng) {
  std::array<Eigen::Matrix<Scalar, 3, 1>, Tree::part_count> off;
  for (auto& o : off) o = Eigen::Matrix<Scalar, 3, 1>(Scalar(rng.uniform(-0.3, 0.3)), Scalar(rng.uniform(-0.3, 0.3)),
                                                      Scalar(rng.uniform(-0.4, 0.4)));
  return Tree(off);
}

template <class Pose>
Pose random_pose(Rng& rng) {
  using S = typename Pose::Vec3::Scalar;
  typename Pose::Tangent d;
  for (int i = 0; i < Pose::tangent_dim; ++i) d(i) = S(rng.uniform(-1.5, 1.5));
  d(Pose::scale_index) = S(rng.uniform(-0.3, 0.3));
  Pose p;
  p.translation = typename Pose::Vec3(S(rng.uniform(-2, 2)), S(rng.uniform(-2, 2)), S(rng.uniform(0, 2)));
  return p.retract(d);
}

template <class Topo, class Scalar>
void check_jacobians(std::uint64_t seed, Scalar h, Scalar tol) {
  using Tree = KinematicTree<Topo, Scalar>;
  using Pose = typename Tree::Pose;
  using Vec3 = typename Tree::Vec3;
  Rng rng(seed);
  const Tree tree = random_tree<Tree, Scalar>(rng);
  double worst = 0;
  for (int trial = 0; trial < 8; ++trial) {
    const Pose pose = random_pose<Pose>(rng);
    const auto fk = tree.forward(pose);
    for (std::size_t k = 0; k < Tree::part_count; ++k) {
      const Vec3 p(Scalar(rng.uniform(-0.2, 0.2)), Scalar(rng.uniform(-0.2, 0.2)), Scalar(rng.uniform(-0.3, 0.3)));
      const auto J = tree.point_jacobian(fk, k, p);
      for (int c = 0; c < Tree::tangent_dim; ++c) {
        typename Pose::Tangent d = Pose::Tangent::Zero();
        d(c) = h;
        const Vec3 xp = tree.forward(pose.retract(d)).point(k, p);
        d(c) = -h;
        const Vec3 xm = tree.forward(pose.retract(d)).point(k, p);
        const Vec3 num = (xp - xm) / (2 * h);
        const double err = double((num - J.col(c)).norm());
        worst = std::max(worst, err);
        if (err > double(tol)) {
          FAIL_CHECK("part " << k << " column " << c << " analytic " << J.col(c).transpose() << " numeric "
                             << num.transpose());
        }
      }
      // J^T v without forming J
      const Vec3 v(Scalar(rng.normal()), Scalar(rng.normal()), Scalar(rng.normal()));
      Eigen::Matrix<Scalar, Tree::tangent_dim, 1> g = Eigen::Matrix<Scalar, Tree::tangent_dim, 1>::Zero();
      tree.accumulate_gradient(fk, k, p, v, g);
      CHECK(double((g - J.transpose() * v).norm()) < double(tol));
    }
  }
  MESSAGE("worst Jacobian error " << worst);
}

}  // namespace

TEST_CASE("kinematics: analytic point Jacobians match central differences (double)") {
  check_jacobians<Human10Topo, double>(1, 1e-6, 1e-6);
  check_jacobians<Chain6, double>(2, 1e-6, 1e-6);
}

TEST_CASE("kinematics: analytic point Jacobians match central differences (float)") {
  check_jacobians<Human10Topo, float>(3, 2e-3f, 3e-3f);
  check_jacobians<Chain6, float>(4, 2e-3f, 3e-3f);
}

TEST_CASE("kinematics: forward kinematics composes T_i = T_parent T_i") {
  using Tree = KinematicTree<Human10Topo, double>;
  Rng rng(7);
  const Tree tree = random_tree<Tree, double>(rng);
  const auto pose = random_pose<Tree::Pose>(rng);
  const auto fk = tree.forward(pose);
  // build the chain explicitly with 4x4 similarity matrices
  for (std::size_t i = 0; i < 10; ++i) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    std::vector<std::size_t> chain;
    for (int j = int(i); j >= 0; j = Tree::parents[std::size_t(j)]) chain.insert(chain.begin(), std::size_t(j));
    for (std::size_t j : chain) {
      Eigen::Matrix4d L = Eigen::Matrix4d::Identity();
      L.topLeftCorner<3, 3>() = pose.rotations[j].toRotationMatrix();
      L.topRightCorner<3, 1>() = j == 0 ? pose.translation : Eigen::Vector3d(pose.scale * tree.offsets()[j]);
      T = T * L;
    }
    CHECK((T.topRightCorner<3, 1>() - fk.origin[i]).norm() < 1e-12);
    CHECK((T.topLeftCorner<3, 3>() - fk.matrix[i]).norm() < 1e-12);
    const Eigen::Vector3d p(0.1, -0.2, 0.05);
    const Eigen::Vector3d x = fk.point(i, p);
    CHECK((fk.to_part(i, x) - p).norm() < 1e-12);
    CHECK((fk.world_T_part(i) * (pose.scale * p) - x).norm() < 1e-12);
  }
  // a zero pose puts each origin at the accumulated offsets
  const auto fk0 = tree.forward(Tree::Pose{});
  CHECK((fk0.origin[3] - (tree.offsets()[2] + tree.offsets()[3])).norm() < 1e-12);
}

TEST_CASE("kinematics: pose vector layout, retraction and its inverse") {
  using Pose = TreePose<10, double>;
  static_assert(Pose::ambient_dim == 44 && Pose::tangent_dim == 34);
  Rng rng(11);
  const Pose a = random_pose<Pose>(rng);
  const Pose b = Pose::from_vector(a.vector());
  CHECK((a.vector() - b.vector()).norm() < 1e-12);
  CHECK(a.vector()(3) == doctest::Approx(a.rotations[0].w()));
  CHECK(a.vector()(43) == doctest::Approx(a.scale));
  const Pose c = random_pose<Pose>(rng);
  const auto d = a.local(c);
  const Pose c2 = a.retract(d);
  CHECK((c2.translation - c.translation).norm() < 1e-12);
  CHECK(std::abs(c2.scale - c.scale) < 1e-12);
  for (std::size_t i = 0; i < 10; ++i) CHECK(c2.rotations[i].angularDistance(c.rotations[i]) < 1e-9);
  // many random steps never leave the unit sphere
  Pose p = a;
  for (int s = 0; s < 1000; ++s) {
    Pose::Tangent step;
    for (int i = 0; i < Pose::tangent_dim; ++i) step(i) = rng.normal(0, 0.5);
    p = p.retract(step);
  }
  for (const auto& q : p.rotations) CHECK(std::abs(q.norm() - 1) < 1e-12);
  CHECK(p.scale > 0);
  // broken vectors are refused
  auto v = a.vector();
  v.segment<4>(7).setZero();
  CHECK_THROWS_AS((void)Pose::from_vector(v), AssertionError);
  v = a.vector();
  v(43) = -1;
  CHECK_THROWS_AS((void)Pose::from_vector(v), AssertionError);
}

TEST_CASE("kinematics: exp/log maps") {
  Rng rng(5);
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3d w(rng.normal(), rng.normal(), rng.normal());
    w *= rng.uniform(0, 3.1) / w.norm();
    CHECK((quat_log(quat_exp(w)) - w).norm() < 1e-9);
    const Eigen::AngleAxisd aa(w.norm(), w.normalized());
    CHECK(quat_exp(w).angularDistance(Eigen::Quaterniond(aa)) < 1e-12);
  }
  CHECK(quat_log(quat_exp(Eigen::Vector3d(1e-9, 0, 0))).x() == doctest::Approx(1e-9));
}

TEST_CASE("kinematics: joint limits clamp into the box and keep poses inside untouched") {
  using Pose = TreePose<3, double>;
  JointLimits<3, double> lim;
  lim.set_deg(1, {-10, -20, -30}, {150, 20, 30});
  lim.set_deg(2, {-150, -5, -5}, {0, 5, 5});
  Pose p;
  p.rotations[1] = quat_exp(Eigen::Vector3d(170.0 * M_PI / 180, 0, 0));
  p.rotations[2] = quat_exp(Eigen::Vector3d(0.5, 0, 0));  // knee bent the wrong way
  p.rotations[0] = quat_exp(Eigen::Vector3d(3, 0, 0));    // the root is free
  CHECK_FALSE(lim.contains(p));
  const Pose c = lim.clamp(p);
  CHECK(lim.contains(c));
  CHECK(quat_log(c.rotations[1]).x() == doctest::Approx(150.0 * M_PI / 180));
  CHECK(quat_log(c.rotations[2]).norm() == doctest::Approx(0).epsilon(1e-9));
  CHECK(c.rotations[0].angularDistance(p.rotations[0]) < 1e-12);
  Pose in;
  in.rotations[1] = quat_exp(Eigen::Vector3d(1.0, 0.1, -0.2));
  CHECK(lim.contains(in));
  CHECK(lim.clamp(in).rotations[1].angularDistance(in.rotations[1]) < 1e-12);
  CHECK_THROWS_AS(lim.set_deg(1, {10, 0, 0}, {0, 0, 0}), AssertionError);
}
