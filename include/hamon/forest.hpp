#pragma once
/// \file
/// Module `forest` (seed 3.5, 5.2): generic randomized decision forests,
/// split objectives, the vector and depth-comparison feature families, and
/// the PCL gpu/people tree reader (which needs libbz2).
#include "hamon/forest/depth_feature.hpp"
#include "hamon/forest/forest.hpp"
#include "hamon/forest/objectives.hpp"
#include "hamon/forest/pcl_people_forest.hpp"
#include "hamon/forest/train.hpp"
#include "hamon/forest/vector_feature.hpp"
