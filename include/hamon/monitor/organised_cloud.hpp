#pragma once
/// \file
/// A depth image as an organised cloud (seed 7.2 works on organised Kinect
/// clouds): column v * width + u of the 3xN result is pixel (u, v) in the
/// camera frame (metres), NaN where there is no reading. Keeping pixel order
/// lets a person `Mask` of the same size remove the person (workspace.hpp,
/// floor_monitor.hpp). Built on core's back_project(), which gives the
/// valid points with their pixel indices; this only scatters them.
#include <limits>

#include "hamon/core/cloud.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"

namespace hamon::monitor {

/// The organised cloud of `depth_mm` (uint16 millimetres, 0 = no reading)
/// seen with intrinsics `K` (same size; HAMON_ASSERT otherwise).
template <class Scalar = float>
[[nodiscard]] Cloud<Scalar> organised_cloud(DepthViewMm depth_mm, const Intrinsics& K) {
  const auto pc = back_project<Scalar>(depth_mm, K);
  Cloud<Scalar> out = Cloud<Scalar>::Constant(3, Eigen::Index(depth_mm.width()) * depth_mm.height(),
                                              std::numeric_limits<Scalar>::quiet_NaN());
  for (std::size_t k = 0; k < pc.pixels.size(); ++k) out.col(pc.pixels[k]) = pc.points.col(Eigen::Index(k));
  return out;
}

}  // namespace hamon::monitor
