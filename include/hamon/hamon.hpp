#pragma once
/// \file
/// The umbrella header: every module whose dependencies this build has.
/// Modules needing OpenCV, PCL, FLANN or OpenNI2 come in only when the
/// matching hamon:: component is linked (it defines HAMON_HAVE_<DEP>).
#include "hamon/core.hpp"
