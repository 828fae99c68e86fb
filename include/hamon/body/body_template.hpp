#pragma once
/// \file
/// Body templates (seed 5.3.1.1): the `BodyTemplate` concept over
/// `body_traits<B>`. A user makes any type a body - including a type they do
/// not own - by specialising `hamon::body::body_traits` for it:
///
/// ```
/// template <> struct hamon::body::body_traits<MyBody> {
///   static constexpr std::size_t part_count = ...;            // rigid parts
///   static constexpr std::array<int, part_count> parents;       // parents[0] = -1, parents[i] < i
///   static constexpr std::array<std::string_view, part_count> part_names;
///   static constexpr std::array<int, hamon::kJointCount> joint_parts; // part carrying each Skeleton joint
///   static constexpr std::array<int, 4> leg_parts;              // L thigh, L shin, R thigh, R shin (seed 5.3.1.3)
///   static Eigen::Vector3f rest_origin(const MyBody&, std::size_t part);     // proximal joint, template frame
///   static Eigen::Quaternionf rest_rotation(const MyBody&, std::size_t part); // template_R_part at rest
///   static Eigen::Vector3f joint_position(const MyBody&, hamon::Joint);      // rest, template frame
///   static const hamon::TriangleMeshf& skin(const MyBody&);                  // closed rest skin, template frame
///   static const SkinWeights& skin_weights(const MyBody&);                   // <= 4 parts per vertex
///   static hamon::TriangleMeshf part_mesh(const MyBody&, std::size_t part);  // rigid part geometry, part frame
///   static std::array<LegSphere, 7> leg_spheres(const MyBody&, std::size_t slot); // part frame of leg_parts[slot]
/// };
/// ```
/// Template frame: metres at g = 1, x to the body's right, y forward, z up,
/// soles on z = 0. The rest rotation of a part maps its canonical frame (the
/// zero pose: torso and head bones pointing up, limbs pointing straight down,
/// every frame parallel to the torso's) to its orientation in the rest mesh.
/// Optional: `static hamon::kinematics::JointLimits<part_count, double> joint_limits(const MyBody&)`.
///
/// A body type that has these functions as const members (as `Human10` and
/// `MakeHuman10` do) needs no forwarding code: derive the specialisation from
/// `member_body_traits<MyBody, MyLayout>`, where MyLayout holds the five
/// static tables. `joint_limits` is forwarded too when the type has it.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <type_traits>

#include "hamon/core/mesh.hpp"
#include "hamon/core/skeleton.hpp"
#include "hamon/kinematics/kinematic_tree.hpp"

namespace hamon::body {

/// Specialise for a body type (see the file comment). The primary template is
/// deliberately empty so that an unspecialised type fails `BodyTemplate`.
template <class B>
struct body_traits {};

/// Linear-blend skinning weights: up to 4 (part, weight) pairs per vertex,
/// weights >= 0 summing to 1; unused slots have weight 0.
struct SkinWeights {
  Eigen::Matrix<std::uint8_t, 4, Eigen::Dynamic> parts;
  Eigen::Matrix<float, 4, Eigen::Dynamic> weights;
  [[nodiscard]] Eigen::Index vertex_count() const noexcept { return weights.cols(); }
  /// The part of largest weight of vertex v.
  [[nodiscard]] std::uint8_t dominant(Eigen::Index v) const {
    Eigen::Index k;
    weights.col(v).maxCoeff(&k);
    return parts(k, v);
  }
};

/// A sphere fixed on a part (centre in the part frame, template units) for the
/// leg-crossing term of seed 5.3.1.3.
struct LegSphere {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  float radius = 0;
};

inline constexpr std::size_t kSpheresPerLegPart = 7;

/// body_traits for a type B whose geometry is in its own const member
/// functions of the traits' names (`b.rest_origin(i)`, `b.skin()`, ...);
/// Layout supplies part_count, parents, part_names, joint_parts and
/// leg_parts. Use: `template <> struct body_traits<MyBody> :
/// member_body_traits<MyBody, MyLayout> {};`
template <class B, class Layout>
struct member_body_traits : Layout {
  static Eigen::Vector3f rest_origin(const B& b, std::size_t part) { return b.rest_origin(part); }
  static Eigen::Quaternionf rest_rotation(const B& b, std::size_t part) { return b.rest_rotation(part); }
  static Eigen::Vector3f joint_position(const B& b, Joint j) { return b.joint_position(j); }
  static const TriangleMeshf& skin(const B& b) { return b.skin(); }
  static const SkinWeights& skin_weights(const B& b) { return b.skin_weights(); }
  static TriangleMeshf part_mesh(const B& b, std::size_t part) { return b.part_mesh(part); }
  static std::array<LegSphere, kSpheresPerLegPart> leg_spheres(const B& b, std::size_t slot) {
    return b.leg_spheres(slot);
  }
  static auto joint_limits(const B& b)
    requires requires(const B& x) { x.joint_limits(); }
  {
    return b.joint_limits();
  }
};

namespace detail {
template <class T>
using traits_t = body_traits<std::remove_cvref_t<T>>;

template <class B>
concept has_topology = kinematics::detail::has_parents<body_traits<B>>;

template <class B>
constexpr bool topology_ok() {
  if constexpr (has_topology<B>) return kinematics::valid_parents(body_traits<B>::parents);
  else return false;
}
template <class B>
concept has_tables = has_topology<B> && requires {
  requires std::same_as<std::remove_cvref_t<decltype(body_traits<B>::part_names)>,
                        std::array<std::string_view, std::size_t(body_traits<B>::part_count)>>;
  requires std::same_as<std::remove_cvref_t<decltype(body_traits<B>::joint_parts)>, std::array<int, kJointCount>>;
  requires std::same_as<std::remove_cvref_t<decltype(body_traits<B>::leg_parts)>, std::array<int, 4>>;
};
template <class B>
constexpr bool tables_ok() {
  if constexpr (has_tables<B>) {
    using T = body_traits<B>;
    for (int p : T::joint_parts)
      if (p < 0 || p >= int(T::part_count)) return false;
    for (int p : T::leg_parts)
      if (p < 0 || p >= int(T::part_count)) return false;
    return T::part_count <= 255;  // vertex_part is one byte
  } else {
    return false;
  }
}
template <class B>
concept has_geometry = requires(const B& b, std::size_t i, Joint j) {
  { body_traits<B>::rest_origin(b, i) } -> std::convertible_to<Eigen::Vector3f>;
  { body_traits<B>::rest_rotation(b, i) } -> std::convertible_to<Eigen::Quaternionf>;
  { body_traits<B>::joint_position(b, j) } -> std::convertible_to<Eigen::Vector3f>;
  { body_traits<B>::skin(b) } -> std::convertible_to<const TriangleMeshf&>;
  { body_traits<B>::skin_weights(b) } -> std::convertible_to<const SkinWeights&>;
  { body_traits<B>::part_mesh(b, i) } -> std::convertible_to<TriangleMeshf>;
  { body_traits<B>::leg_spheres(b, i) } -> std::convertible_to<std::array<LegSphere, kSpheresPerLegPart>>;
};
}  // namespace detail

/// A body type whose `body_traits` specialisation is complete and consistent.
template <class B>
concept BodyTemplate = detail::has_topology<B> && (detail::topology_ok<B>()) && detail::has_tables<B> &&
                       (detail::tables_ok<B>()) && detail::has_geometry<B>;

/// Checks a body with one readable message per broken requirement; call it
/// (it is called by BodyRig) to get those messages instead of a concept dump.
template <class B>
consteval bool check_body_template() {
  static_assert(detail::has_topology<B>,
                "hamon: body_traits<B> is missing or incomplete: it must define `static constexpr std::size_t "
                "part_count` and `static constexpr std::array<int, part_count> parents` (specialise "
                "hamon::body::body_traits for your body type)");
  static_assert(detail::topology_ok<B>(),
                "hamon: body_traits<B>::parents must be topological: parents[0] == -1 and 0 <= parents[i] < i");
  static_assert(detail::has_tables<B>,
                "hamon: body_traits<B> must define part_names (std::array<std::string_view, part_count>), "
                "joint_parts (std::array<int, 15>) and leg_parts (std::array<int, 4>)");
  static_assert(detail::tables_ok<B>(),
                "hamon: body_traits<B>::joint_parts and leg_parts must name parts in [0, part_count), and "
                "part_count must be <= 255");
  static_assert(detail::has_geometry<B>,
                "hamon: body_traits<B> must provide rest_origin, rest_rotation, joint_position, skin, "
                "skin_weights, part_mesh and leg_spheres with the signatures of body_template.hpp");
  return BodyTemplate<B>;
}

}  // namespace hamon::body
