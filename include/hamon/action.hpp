#pragma once
/// \file
/// hamon::action: action recognition from skeleton sequences (seed section 6):
/// eigenJoints + NBNN (with the seed's next-frame feature), HOJ3D + HMM, the
/// MSR Action3D reader and stream segmentation driven by object events,
/// motion rules and geometric criteria. Needs Eigen; FLANN and nanoflann
/// backends need the hamon::flann component.
#include "hamon/action/joint_sequence.hpp"
#include "hamon/action/msr_action3d.hpp"
#include "hamon/action/eigen_joints.hpp"
#include "hamon/action/nearest_neighbour.hpp"
#include "hamon/action/nbnn.hpp"
#include "hamon/action/eigen_joints_classifier.hpp"
#include "hamon/action/hoj3d.hpp"
#include "hamon/action/fourier_pyramid.hpp"
#include "hamon/action/object_event.hpp"
#include "hamon/action/action_stream.hpp"
#include "hamon/action/model_io.hpp"
#include "hamon/action/model_selection.hpp"
