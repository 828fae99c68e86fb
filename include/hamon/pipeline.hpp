#pragma once
/// \file
/// Umbrella of hamon's pipeline module: the integrated loops composed from
/// the other modules (seed 3.7 detection, 4.4 identification, 5.4 tracking,
/// and the whole system: ActivityMonitor, with the HomeScenario test scene).
#include "hamon/pipeline/detection_loop.hpp"
#include "hamon/pipeline/forest_orientation.hpp"
#include "hamon/pipeline/identification_loop.hpp"
#include "hamon/pipeline/tracking_loop.hpp"
#include "hamon/pipeline/activity_monitor.hpp"
#include "hamon/pipeline/home_scenario.hpp"
