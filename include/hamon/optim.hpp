#pragma once
/// \file
/// hamon optim (seed 5.3.1.2): dense BFGS with strong-Wolfe line search and
/// manifold retractions, returning a status (Eigen only).
#include "hamon/optim/bfgs.hpp"
#include "hamon/optim/strong_wolfe.hpp"
