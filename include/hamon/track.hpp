#pragma once
/// \file
/// Umbrella of the track module (seed 5.3): the DART-style articulated SDF
/// tracker with its complementary terms, initialisation and failure
/// detection. Eigen only.
#include "hamon/track/energy.hpp"
#include "hamon/track/initialise.hpp"
#include "hamon/track/model.hpp"
#include "hamon/track/observation.hpp"
#include "hamon/track/shape.hpp"
#include "hamon/track/tracker.hpp"
