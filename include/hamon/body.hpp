#pragma once
/// \file
/// hamon body (seed 5.3.1.1): body templates through `body_traits<B>` and the
/// `BodyTemplate` concept, the procedural 10-part Human10, the MakeHuman
/// loader, linear-blend skinning with scale g and width s, BVH motions with
/// retargeting and procedural motions (Eigen only; the MakeHuman loader
/// needs nlohmann_json and is included separately from hamon/body/makehuman.hpp).
#include "hamon/body/body_rig.hpp"
#include "hamon/body/body_template.hpp"
#include "hamon/body/human10.hpp"
#include "hamon/body/human10_layout.hpp"
#include "hamon/body/bvh.hpp"
#include "hamon/body/motion.hpp"
#include "hamon/body/procedural_motion.hpp"
