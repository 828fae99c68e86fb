#pragma once
/// \file
/// The umbrella header: every module whose dependencies this build has.
/// Modules needing OpenCV, PCL, FLANN or OpenNI2 come in only when the
/// matching hamon:: component is linked (it defines HAMON_HAVE_<DEP>).
#include "hamon/core.hpp"
#include "hamon/optim.hpp"
#include "hamon/kinematics.hpp"
#include "hamon/sdf.hpp"
#include "hamon/body.hpp"
#include "hamon/render.hpp"
#include "hamon/octree.hpp"
#include "hamon/forest.hpp"
#include "hamon/track.hpp"
#include "hamon/detect.hpp"
#if defined(HAMON_HAVE_FLANN)
#include "hamon/action.hpp"
#endif
#if defined(HAMON_HAVE_OPENCV)
#include "hamon/identify.hpp"
#endif
#if defined(HAMON_HAVE_PCL)
#include "hamon/monitor.hpp"
#endif
#include "hamon/io.hpp"
#if defined(HAMON_HAVE_OPENCV)
#include "hamon/pipeline.hpp"
#endif
