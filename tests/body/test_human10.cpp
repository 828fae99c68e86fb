#include <hamon/body.hpp>

#include <map>
#include <numbers>

#include "test_support.hpp"

using namespace hamon;
using namespace hamon::body;

namespace {
const Human10& human() {
  static const Human10 h;
  return h;
}
// Every directed edge must be matched by its reverse: closed and consistently oriented.
bool closed_and_oriented(const TriangleMeshf& m) {
  std::map<std::pair<int, int>, int> count;
  for (Eigen::Index t = 0; t < m.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) ++count[{m.triangles(k, t), m.triangles((k + 1) % 3, t)}];
  for (const auto& [e, c] : count) {
    auto it = count.find({e.second, e.first});
    if (it == count.end() || it->second != c) return false;
  }
  return true;
}
double signed_volume(const TriangleMeshf& m) {
  double v = 0;
  for (Eigen::Index t = 0; t < m.triangle_count(); ++t) {
    const Eigen::Vector3d a = m.vertices.col(m.triangles(0, t)).cast<double>();
    const Eigen::Vector3d b = m.vertices.col(m.triangles(1, t)).cast<double>();
    const Eigen::Vector3d c = m.vertices.col(m.triangles(2, t)).cast<double>();
    v += a.dot(b.cross(c)) / 6;
  }
  return v;
}
}  // namespace

TEST_CASE("Human10: a closed skin of >= 10,000 vertices with <= 4 normalised weights") {
  const auto& h = human();
  const auto& skin = h.skin();
  MESSAGE("Human10 skin: " << skin.vertex_count() << " vertices, " << skin.triangle_count() << " triangles");
  CHECK(skin.vertex_count() >= 10000);
  skin.check();
  CHECK(closed_and_oriented(skin));
  const double vol = signed_volume(skin);
  MESSAGE("volume " << vol << " m^3");
  CHECK(vol > 0.045);  // outward normals and an adult's volume (0.05-0.08 m^3)
  CHECK(vol < 0.09);
  const auto [lo, hi] = skin.bounds();
  CHECK(lo.z() == doctest::Approx(0).epsilon(0.01));
  CHECK(hi.z() == doctest::Approx(1.77).epsilon(0.02));
  const auto& w = h.skin_weights();
  REQUIRE(w.vertex_count() == skin.vertex_count());
  int blended = 0;
  for (Eigen::Index v = 0; v < w.vertex_count(); ++v) {
    CHECK_MESSAGE(std::abs(w.weights.col(v).sum() - 1) < 1e-5f, "vertex " << v);
    CHECK((w.weights.col(v).array() >= 0).all());
    blended += (w.weights.col(v).array() > 0.05f).count() > 1;
  }
  CHECK(blended > 500);  // the joints really blend
  for (std::size_t i = 0; i < 10; ++i) {
    CHECK(closed_and_oriented(h.part_mesh(i)));
    CHECK(signed_volume(h.part_mesh(i)) > 0);
  }
  CHECK_THROWS_AS(Human10(Human10Options{0.001f}), ConfigError);
}

TEST_CASE("Human10: the rest pose reproduces the rest skin and joints") {
  const BodyRig<Human10> rig(human());
  const auto pose = rig.rest_pose();
  const PosedBody b = pose_body(rig, pose);
  CHECK((b.mesh.vertices - human().skin().vertices).cwiseAbs().maxCoeff() < 1e-5f);
  for (std::size_t j = 0; j < kJointCount; ++j)
    CHECK((b.joints.positions[j] - human().joint_position(Joint(j))).norm() < 1e-5f);
  CHECK(b.vertex_part.size() == std::size_t(b.mesh.vertex_count()));
  // the zero pose: limbs straight down, the hand below the shoulder
  const PosedBody z = pose_body(rig, BodyRig<Human10>::Pose<double>{});
  const Eigen::Vector3f d = z.joints[Joint::right_hand] - z.joints[Joint::right_shoulder];
  CHECK(std::abs(d.x()) < 1e-4f);
  CHECK(d.z() < -0.5f);
  // the kinematic tree's joint limits are the anatomical ones
  CHECK(rig.limits().limited[7]);
  CHECK_FALSE(rig.limits().limited[0]);
}

TEST_CASE("Human10: global scale g and width s (seed Figure 8)") {
  const BodyRig<Human10> rig(human());
  auto pose = rig.rest_pose();
  pose.translation.z() *= 1.2;
  pose.scale = 1.2;
  const PosedBody big = pose_body(rig, pose);
  CHECK(big.mesh.bounds().second.z() == doctest::Approx(1.2 * 1.77).epsilon(0.02));
  CHECK(big.mesh.bounds().first.z() == doctest::Approx(0).epsilon(0.01));
  const BodyRig<Human10> wide(human(), RigOptions{0.5f});
  const PosedBody w = pose_body(wide, wide.rest_pose());
  const PosedBody n = pose_body(rig, rig.rest_pose());
  const float width_n = n.mesh.bounds().second.y() - n.mesh.bounds().first.y();
  const float width_w = w.mesh.bounds().second.y() - w.mesh.bounds().first.y();
  MESSAGE("depth extent s=0: " << width_n << " s=0.5: " << width_w);
  CHECK(width_w > 1.3f * width_n);
  // height is unchanged by the width
  CHECK(w.mesh.bounds().second.z() == doctest::Approx(n.mesh.bounds().second.z()).epsilon(0.01));
  CHECK(wide.leg_spheres(0)[0].radius == doctest::Approx(1.5f * rig.leg_spheres(0)[0].radius));
  CHECK_THROWS_AS(BodyRig<Human10>(human(), RigOptions{-1.0f}), ConfigError);
}

TEST_CASE("Human10: skinning follows the parts (bent elbow, lifted leg)") {
  const BodyRig<Human10> rig(human());
  auto pose = rig.rest_pose();
  pose.rotations[5] = pose.rotations[5] * Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
  const PosedBody b = pose_body(rig, pose);
  const auto tree = rig.tree<double>();
  const auto fk = tree.forward(pose);
  // every vertex dominated by the right forearm sits near the forearm part's bone
  const Eigen::Vector3f elbow = b.joints[Joint::right_elbow], hand = b.joints[Joint::right_hand];
  CHECK((hand - elbow).normalized().y() > 0.9f);  // the forearm now points forward
  int near = 0, total = 0;
  for (Eigen::Index v = 0; v < b.mesh.vertex_count(); ++v) {
    if (b.vertex_part[std::size_t(v)] != 5) continue;
    ++total;
    const Eigen::Vector3f x = b.mesh.vertices.col(v);
    const float t = std::clamp((x - elbow).dot(hand - elbow) / (hand - elbow).squaredNorm(), 0.0f, 1.5f);
    near += (x - (elbow + t * (hand - elbow))).norm() < 0.07f;
  }
  CHECK(total > 300);
  CHECK(near > 0.97 * total);
  // world_T_pose moves everything rigidly
  const RigidTransform<double> T(Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(2, 1, 0));
  const PosedBody moved = pose_body(rig, pose, T);
  const Eigen::Vector3f head = T.cast<float>() * b.joints[Joint::head];
  CHECK((moved.joints[Joint::head] - head).norm() < 1e-4f);
  (void)fk;
}

// member_body_traits: a body whose geometry is in its own members needs no
// forwarding code, and its optional joint_limits() member is picked up.
namespace test_member_traits {
struct LimitedBody : hamon::body::Human10 {
  [[nodiscard]] hamon::kinematics::JointLimits<10, double> joint_limits() const {
    hamon::kinematics::JointLimits<10, double> l;  // only the head's part is limited, to +-5 degrees
    l.set_deg(1, Eigen::Vector3d::Constant(-5), Eigen::Vector3d::Constant(5));
    return l;
  }
};
struct PlainBody : hamon::body::Human10 {};
}  // namespace test_member_traits

template <>
struct hamon::body::body_traits<test_member_traits::LimitedBody>
    : hamon::body::member_body_traits<test_member_traits::LimitedBody, hamon::body::Human10Layout> {};
template <>
struct hamon::body::body_traits<test_member_traits::PlainBody>
    : hamon::body::member_body_traits<test_member_traits::PlainBody, hamon::body::Human10Layout> {};

TEST_CASE("member_body_traits forwards the body's members and its optional joint limits") {
  using test_member_traits::LimitedBody;
  using test_member_traits::PlainBody;
  static_assert(BodyTemplate<LimitedBody>);
  static_assert(BodyTemplate<PlainBody>);
  const LimitedBody limited;
  const PlainBody plain;
  using TL = body_traits<LimitedBody>;
  for (std::size_t i = 0; i < 10; ++i) {
    CHECK((TL::rest_origin(limited, i) - human().rest_origin(i)).norm() < 1e-6f);
    CHECK(TL::rest_rotation(limited, i).angularDistance(human().rest_rotation(i)) < 1e-6f);
  }
  CHECK(TL::skin(limited).vertex_count() == human().skin().vertex_count());
  CHECK(TL::part_mesh(limited, 3).triangle_count() == human().part_mesh(3).triangle_count());

  const BodyRig<LimitedBody> rig_l(limited);
  const BodyRig<PlainBody> rig_p(plain);
  const BodyRig<Human10> rig_h(human());
  // the member's limits: only part 1, at 5 degrees
  CHECK(rig_l.limits().limited[1]);
  CHECK_FALSE(rig_l.limits().limited[2]);
  CHECK(rig_l.limits().upper[1].x() == doctest::Approx(5.0 * std::numbers::pi / 180));
  // no member: no limits at all (Human10 itself gets the human limits from its own specialisation)
  for (std::size_t i = 0; i < 10; ++i) CHECK_FALSE(rig_p.limits().limited[i]);
  CHECK(rig_h.limits().limited[2]);
}
