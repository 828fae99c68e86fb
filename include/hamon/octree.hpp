#pragma once
/// \file
/// Umbrella of the octree module (Eigen only): a linear Morton-code octree
/// and the two-sided change detector of seed 3.3 / 7.3.
#include "hamon/octree/morton.hpp"
#include "hamon/octree/octree.hpp"
#include "hamon/octree/octree_diff.hpp"
