#include <hamon/body.hpp>
#include <hamon/body/makehuman.hpp>

#include <fstream>

#include "test_support.hpp"

using namespace hamon;
using namespace hamon::body;

namespace {
// Checks that hold for any 10-part human through the generic interface.
template <BodyTemplate B>
void check_generic_human(const B& body) {
  const BodyRig<B> rig(body);
  // rest pose reproduces the template
  const PosedBody rest = pose_body(rig, rig.rest_pose());
  CHECK((rest.mesh.vertices - body_traits<B>::skin(body).vertices).cwiseAbs().maxCoeff() < 1e-4f);
  // zero pose: straight limbs hanging down, left on -x, facing +y
  const PosedBody z = pose_body(rig, typename BodyRig<B>::template Pose<double>{});
  const auto& J = z.joints;
  CHECK(J[Joint::left_shoulder].x() < -0.1f);
  CHECK(J[Joint::right_shoulder].x() > 0.1f);
  CHECK(J[Joint::head].z() > J[Joint::neck].z());
  CHECK(J[Joint::neck].z() > J[Joint::torso].z());
  CHECK(std::abs(J[Joint::left_hand].x() - J[Joint::left_shoulder].x()) < 1e-3f);
  CHECK(std::abs(J[Joint::left_foot].x() - J[Joint::left_hip].x()) < 1e-3f);
  // the feet point forward: the toes (lowest skin vertices of the shin) lie ahead of the ankle
  float toe_y = -1;
  for (Eigen::Index v = 0; v < z.mesh.vertex_count(); ++v)
    if (z.vertex_part[std::size_t(v)] == 7) toe_y = std::max(toe_y, z.mesh.vertices(1, v) - J[Joint::left_foot].y());
  CHECK(toe_y > 0.08f);
  // a squat-like pose: knees flexed 90 degrees bend the shins back
  auto p = typename BodyRig<B>::template Pose<double>{};
  p.rotations[6] = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
  p.rotations[7] = Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()));
  CHECK(rig.limits().contains(p));
  const PosedBody s = pose_body(rig, p);
  CHECK(s.joints[Joint::left_knee].y() > 0.3f);                                   // thigh forward
  CHECK(s.joints[Joint::left_foot].z() < s.joints[Joint::left_knee].z() - 0.3f);  // shin down
  // leg spheres sit inside their part: no skin vertex of that part is closer than the radius
  const auto fk0 = rig.template tree<float>().forward(typename BodyRig<B>::template Pose<float>{});
  for (std::size_t slot = 0; slot < 4; ++slot) {
    const std::size_t part = rig.leg_part(slot);
    for (const auto& sp : rig.leg_spheres(slot)) {
      CHECK(sp.radius > 0.01f);
      const Eigen::Vector3f c = fk0.point(part, sp.centre);
      float dmin = 1e9f;
      for (Eigen::Index v = 0; v < z.mesh.vertex_count(); ++v)
        if (z.vertex_part[std::size_t(v)] == part) dmin = std::min(dmin, (z.mesh.vertices.col(v) - c).norm());
      CHECK(dmin > sp.radius);
    }
  }
}
}  // namespace

TEST_CASE("MakeHuman10: loads the real MakeHuman files into the 10-part template") {
  HAMON_REQUIRE_DATA(dir, "makehuman");
  const MakeHuman10 mh = MakeHuman10::load(dir);
  const auto& skin = mh.skin();
  MESSAGE("MakeHuman skin: " << skin.vertex_count() << " vertices, " << skin.triangle_count() << " triangles");
  CHECK(skin.vertex_count() == 13380);
  const auto [lo, hi] = skin.bounds();
  CHECK(lo.z() == doctest::Approx(0).epsilon(1e-6));
  CHECK(hi.z() > 1.55f);
  CHECK(hi.z() < 1.85f);
  // joint centres agree with the joint-* helper groups
  CHECK((mh.joint_position(Joint::left_knee) - mh.helper_centre("joint-l-knee")).norm() < 0.005f);
  CHECK((mh.joint_position(Joint::right_elbow) - mh.helper_centre("joint-r-elbow")).norm() < 0.005f);
  CHECK(mh.joint_position(Joint::left_knee).x() < 0);  // body's left is -x
  // bones folded into parts
  CHECK(mh.bone_parts().at("finger3-2.L") == 3);
  CHECK(mh.bone_parts().at("toe1-1.R") == 9);
  CHECK(mh.bone_parts().at("jaw") == 1);
  CHECK(mh.bone_parts().at("clavicle.R") == 0);
  const auto& w = mh.skin_weights();
  for (Eigen::Index v = 0; v < w.vertex_count(); ++v) CHECK(std::abs(w.weights.col(v).sum() - 1) < 1e-5f);
  // part meshes: capped cuts leave (almost) no open boundary
  std::size_t open = 0;
  for (std::size_t i = 0; i < 10; ++i) {
    CHECK(mh.part_mesh(i).vertex_count() > 200);
    open += hamon::body::detail::boundary_edge_count(mh.part_mesh(i));
  }
  MESSAGE("open boundary edges left over all part meshes: " << open);
  check_generic_human(mh);
}

TEST_CASE("Human10 and MakeHuman10 through the same interface") {
  check_generic_human(Human10{});
}

TEST_CASE("MakeHuman10: missing and malformed files give FileError") {
  CHECK_THROWS_AS(MakeHuman10::load("/nonexistent/makehuman"), FileError);
  HAMON_REQUIRE_DATA(dir, "makehuman");
  const auto tmp = test::temp_dir("makehuman-bad");
  std::filesystem::copy_file(dir / "base.obj", tmp / "base.obj");
  std::filesystem::copy_file(dir / "default_weights.mhw", tmp / "default_weights.mhw");
  std::ofstream(tmp / "default.mhskel") << "{ \"bones\": { ";  // truncated JSON
  try {
    (void)MakeHuman10::load(tmp);
    FAIL("no error");
  } catch (const FileError& e) {
    CHECK(e.file() == tmp / "default.mhskel");
    CHECK(std::string(e.what()).find("malformed JSON") != std::string::npos);
  }
  std::ofstream(tmp / "default.mhskel") << "{ \"bones\": {}, \"joints\": {} }";
  CHECK_THROWS_AS((void)MakeHuman10::load(tmp), FileError);
  // A weight out of range (1e300 would not even fit a float) is named.
  std::filesystem::copy_file(dir / "default.mhskel", tmp / "default.mhskel", std::filesystem::copy_options::overwrite_existing);
  std::ofstream(tmp / "default_weights.mhw", std::ios::trunc) << R"({"weights": {"root": [[0, 1e300]]}})";
  CHECK_THROWS_WITH_AS((void)MakeHuman10::load(tmp), doctest::Contains("is not in [0, 1e6]"), FileError);
  std::ofstream(tmp / "default_weights.mhw", std::ios::trunc) << R"({"weights": {"root": [[0, -0.5]]}})";
  CHECK_THROWS_WITH_AS((void)MakeHuman10::load(tmp), doctest::Contains("is not in [0, 1e6]"), FileError);
  std::ofstream(tmp / "base.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\ng body\nf 1 2 7\n";
  try {
    (void)MakeHuman10::load(tmp);
    FAIL("no error");
  } catch (const FileError& e) {
    CHECK(std::string(e.what()).find("line 5") != std::string::npos);
  }
}
