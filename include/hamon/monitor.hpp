#pragma once
/// \file
/// Umbrella of the monitor module (seed 7; component hamon::pcl): the
/// hierarchical semantic map, workspaces and small-object clusters, key-frame
/// events, fallen objects and path changes, articulated large objects.
/// (to_action_event.hpp is included on its own: it depends on the action module.)
#include "hamon/monitor/articulated_object.hpp"
#include "hamon/monitor/door_monitor.hpp"
#include "hamon/monitor/floor_monitor.hpp"
#include "hamon/monitor/keyframe_tracker.hpp"
#include "hamon/monitor/primitive_scene.hpp"
#include "hamon/monitor/semantic_map.hpp"
#include "hamon/monitor/workspace.hpp"
#include "hamon/monitor/workspace_event.hpp"
