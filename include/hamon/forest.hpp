#pragma once
/// \file
/// Module `forest` (seed 3.5, 5.2): generic randomized decision forests,
/// split objectives, the vector and depth-comparison feature families
/// (Eigen only); the body-part classifier with mean-shift joints and the
/// orientation estimator (seed 3.5, 5.2.1). The PCL gpu/people tree reader needs libbz2 and is included
/// on its own: `#include <hamon/forest/pcl_people_forest.hpp>`, link `BZip2::BZip2`.
#include "hamon/forest/body_parts.hpp"
#include "hamon/forest/depth_feature.hpp"
#include "hamon/forest/forest.hpp"
#include "hamon/forest/mean_shift.hpp"
#include "hamon/forest/objectives.hpp"
#include "hamon/forest/orientation.hpp"
#include "hamon/forest/train.hpp"
#include "hamon/forest/vector_feature.hpp"
