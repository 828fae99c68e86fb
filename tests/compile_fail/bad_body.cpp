// Bodies that must NOT compile (each HAMON_BAD_* case), and one that must
// (HAMON_BAD_CASE == 0, the control proving the failures come from the
// checks, not from a broken test set-up). Built by tests/compile_fail/CMakeLists.txt.
#include <hamon/body.hpp>

struct MyBody {};  // a type we "do not own"

#if HAMON_BAD_CASE == 2
// no body_traits specialisation at all
#else
template <>
struct hamon::body::body_traits<MyBody> {
  static constexpr std::size_t part_count = 3;
#if HAMON_BAD_CASE == 1
  static constexpr std::array<int, 3> parents = {-1, 2, 0};  // child before parent
#else
  static constexpr std::array<int, 3> parents = {-1, 0, 1};
#endif
  static constexpr std::array<std::string_view, 3> part_names = {"trunk", "upper", "lower"};
  static constexpr std::array<int, hamon::kJointCount> joint_parts = {0, 0, 0, 1, 2, 2, 1, 2, 2, 0, 0, 0, 0, 0, 0};
#if HAMON_BAD_CASE == 3
  static constexpr std::array<int, 4> leg_parts = {0, 1, 2, 3};  // part 3 does not exist
#else
  static constexpr std::array<int, 4> leg_parts = {0, 1, 2, 1};
#endif
  static Eigen::Vector3f rest_origin(const MyBody&, std::size_t i) { return Eigen::Vector3f(0, 0, 1.0f - 0.3f * float(i)); }
  static Eigen::Quaternionf rest_rotation(const MyBody&, std::size_t) { return Eigen::Quaternionf::Identity(); }
  static Eigen::Vector3f joint_position(const MyBody&, hamon::Joint) { return Eigen::Vector3f::Zero(); }
  static const hamon::TriangleMeshf& skin(const MyBody&) {
    static hamon::TriangleMeshf m;
    return m;
  }
  static const hamon::body::SkinWeights& skin_weights(const MyBody&) {
    static hamon::body::SkinWeights w;
    return w;
  }
  static hamon::TriangleMeshf part_mesh(const MyBody&, std::size_t) { return {}; }
  static std::array<hamon::body::LegSphere, 7> leg_spheres(const MyBody&, std::size_t) { return {}; }
};
#endif

int main() {
  const MyBody body;
  const hamon::body::BodyRig<MyBody> rig(body);
  return int(rig.part_count) - 3;
}
