#pragma once
/// \file
/// hamon kinematics (seed 5.3.1.1): quaternion kinematic trees over a
/// compile-time parent table, pose vectors with a retraction for optimisers,
/// forward kinematics, analytic point Jacobians and joint limits (Eigen only).
#include "hamon/kinematics/joint_limits.hpp"
#include "hamon/kinematics/kinematic_tree.hpp"
#include "hamon/kinematics/tree_pose.hpp"
