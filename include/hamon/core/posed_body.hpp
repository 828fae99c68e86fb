#pragma once
/// \file
/// A body posed in the world: the exchange type between body templates and
/// motions (module body) and rendering and synthetic sequences (module render).
///
/// World frame: x and y on the floor, z up, floor at z = 0, metres.
/// Cameras are placed by `world_T_camera` (camera frame x right, y down, z forward).
#include <cstdint>
#include <vector>

#include "hamon/core/mesh.hpp"
#include "hamon/core/skeleton.hpp"

namespace hamon {

/// A skinned body mesh after posing, in world coordinates.
struct PosedBody {
  TriangleMeshf mesh;                    ///< posed skin, world frame
  std::vector<std::uint8_t> vertex_part; ///< rigid part (0-based, body template order) of each vertex's dominant bone
  Skeleton joints;                       ///< the 15 ground-truth joints, world frame
};

}  // namespace hamon
