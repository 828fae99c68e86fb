#pragma once
/// \file
/// hamon sdf (seed 5.3.1.2, 5.3.1.3): dense per-part signed distance grids
/// built from triangle meshes, trilinear value+gradient lookup, versioned
/// files, and exact 2D distance transforms of silhouettes (Eigen only).
#include "hamon/sdf/distance_transform_2d.hpp"
#include "hamon/sdf/mesh_sdf.hpp"
#include "hamon/sdf/primitive_mesh.hpp"
#include "hamon/sdf/sdf_file.hpp"
#include "hamon/sdf/sdf_grid.hpp"
