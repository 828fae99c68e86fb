#pragma once
/// \file
/// What the articulated tracker knows about a body (seed 5.3.1.1-5.3.1.3):
/// the rig (kinematic tree, joint anchors, limits, skin), one signed distance
/// grid per rigid part, surface samples per part for the 2D reciprocal term,
/// and the 7 spheres per leg part of the leg-crossing test. Built once per
/// body shape (width s) from any BodyTemplate, so Human10 and MakeHuman10
/// are tracked by the same code.
///
/// All geometry is in part frames, template units (metres at g = 1). A
/// point p of part i sits at origin_i + g R_i p (kinematic_tree.hpp); its
/// world distance to the part is g * sdf_i(p).
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "hamon/body/body_rig.hpp"
#include "hamon/core/error.hpp"
#include "hamon/sdf/mesh_sdf.hpp"
#include "hamon/sdf/sdf_file.hpp"
#include "hamon/sdf/sdf_grid.hpp"

namespace hamon::track {

/// Options of a TrackerModel.
struct ModelOptions {
  sdf::MeshSdfOptions sdf;          ///< voxel 5 mm, padding 10 cm by default (seed: precomputed per part)
  int surface_samples_per_part = 120;  ///< vertices per part used by the reciprocal term, >= 1
  void validate() const {
    sdf.validate();
    if (surface_samples_per_part < 1) throw ConfigError("ModelOptions::surface_samples_per_part", ">= 1");
  }
};

/// The tracker's body model over a rig of body B.
template <class B>
class TrackerModel {
 public:
  using Rig = body::BodyRig<B>;
  static constexpr std::size_t part_count = Rig::part_count;
  using Tree = typename Rig::template Tree<double>;
  using Pose = typename Rig::template Pose<double>;
  using FK = typename Tree::FK;

  /// Builds the part SDFs from the rig's part meshes (a few tens of ms per
  /// part at 5 mm). `sdf_cache`, when given, is a folder: grids are read from
  /// it when present and valid for these meshes and options, else built and
  /// written there.
  explicit TrackerModel(std::shared_ptr<const Rig> rig, ModelOptions options = {},
                        const std::filesystem::path& sdf_cache = {})
      : rig_(std::move(rig)), options_(options) {
    HAMON_ASSERT(rig_ != nullptr, "TrackerModel needs a rig");
    options_.validate();
    tree_ = rig_->template tree<double>();
    for (std::size_t i = 0; i < part_count; ++i) {
      const TriangleMeshf& mesh = rig_->part_mesh(i);
      sdfs_[i] = load_or_build(mesh, i, sdf_cache);
      // evenly strided vertices: the part meshes are regular grids of
      // vertices, so a stride keeps the coverage uniform
      const Eigen::Index n = mesh.vertex_count();
      const Eigen::Index k = std::min<Eigen::Index>(n, options_.surface_samples_per_part);
      surface_[i].resize(3, k);
      for (Eigen::Index s = 0; s < k; ++s) surface_[i].col(s) = mesh.vertices.col((s * n) / k);
    }
  }

  [[nodiscard]] const Rig& rig() const noexcept { return *rig_; }
  [[nodiscard]] std::shared_ptr<const Rig> rig_ptr() const noexcept { return rig_; }
  [[nodiscard]] const Tree& tree() const noexcept { return tree_; }
  [[nodiscard]] const sdf::SdfGridf& sdf(std::size_t i) const { return sdfs_.at(i); }
  /// Surface samples of part i (part frame, template units), 3 x k.
  [[nodiscard]] const Eigen::Matrix3Xf& surface(std::size_t i) const { return surface_.at(i); }
  [[nodiscard]] const ModelOptions& options() const noexcept { return options_; }

  /// The part a leaf part's visibility is judged by its endpoint (seed
  /// 5.3.1.3: "for the body parts without any children, visibility is
  /// determined by the position of the body part's endpoint, while for the
  /// rest the midpoint is used"). Point in part frame, template units.
  [[nodiscard]] Eigen::Vector3d visibility_point(std::size_t i) const {
    bool leaf = true;
    Eigen::Vector3d child = Eigen::Vector3d::Zero();
    for (std::size_t c = i + 1; c < part_count; ++c)
      if (std::size_t(Rig::parents[c]) == i) {
        leaf = false;
        child = tree_.offsets()[c];
        break;
      }
    if (!leaf) return 0.5 * child;
    // the farthest joint the part carries (hand, foot, head top)
    Eigen::Vector3d tip = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const auto& a = rig_->anchor(Joint(j));
      if (a.part == i && a.local.norm() > tip.norm()) tip = a.local.template cast<double>();
    }
    if (tip.norm() < 1e-6) {  // no joint: the centre of its surface samples
      tip = surface_[i].rowwise().mean().template cast<double>();
    }
    return tip;
  }

 private:
  sdf::SdfGridf load_or_build(const TriangleMeshf& mesh, std::size_t i, const std::filesystem::path& cache) const {
    if (cache.empty()) return sdf::mesh_to_sdf<float>(mesh, options_.sdf);
    std::filesystem::create_directories(cache);
    // the key names the geometry and the options, so a changed body shape
    // never reads a stale grid
    std::uint64_t h = sdf::detail::fnv1a(mesh.vertices.data(), sizeof(float) * std::size_t(mesh.vertices.size()));
    h = sdf::detail::fnv1a(mesh.triangles.data(), sizeof(std::int32_t) * std::size_t(mesh.triangles.size()), h);
    const double opts[3] = {options_.sdf.voxel_size, options_.sdf.padding, double(options_.sdf.band_voxels)};
    h = sdf::detail::fnv1a(opts, sizeof opts, h);
    char name[64];
    std::snprintf(name, sizeof name, "part%02zu_%016llx.sdf", i, static_cast<unsigned long long>(h));
    const auto path = cache / name;
    if (std::filesystem::exists(path)) {
      try {
        return sdf::load_sdf<float>(path);
      } catch (const Error&) {
        // a damaged cache entry is rebuilt below
      }
    }
    auto grid = sdf::mesh_to_sdf<float>(mesh, options_.sdf);
    sdf::save_sdf(path, grid);
    return grid;
  }

  std::shared_ptr<const Rig> rig_;
  ModelOptions options_;
  Tree tree_;
  std::array<sdf::SdfGridf, part_count> sdfs_;
  std::array<Eigen::Matrix3Xf, part_count> surface_;
};

}  // namespace hamon::track
