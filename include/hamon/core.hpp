#pragma once
/// \file
/// hamon core: errors, assertions, intrinsics, images, clouds, skeletons,
/// rigid transforms, random numbers and progress reporting (Eigen only).
#include "hamon/core/assert.hpp"
#include "hamon/core/cloud.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/frame.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/core/linalg.hpp"
#include "hamon/core/mesh.hpp"
#include "hamon/core/pose.hpp"
#include "hamon/core/posed_body.hpp"
#include "hamon/core/progress.hpp"
#include "hamon/core/random.hpp"
#include "hamon/core/skeleton.hpp"
