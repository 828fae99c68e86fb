#include <hamon/hamon.hpp>  // the umbrella compiles in an outside project
#include <hamon/io/pictures.hpp>

int main() {
  const auto K = hamon::Intrinsics::kinect_qvga();
  hamon::DepthImageMm d(K.width, K.height, 1500);
  const auto pc = hamon::back_project(d.view(), K);
  const auto pic = hamon::io::depth_colormap(d.view());
  return pc.points.cols() == K.width * K.height && pic.width() == K.width ? 0 : 1;
}
