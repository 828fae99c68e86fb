#pragma once
/// \file
/// hamon io: frame sources, file readers and writers, pictures. Each header
/// names the component it needs; this umbrella includes those this build links.
#include "hamon/core.hpp"
#include "hamon/io/ply.hpp"
#include "hamon/io/synthetic_source.hpp"
#if defined(HAMON_HAVE_OPENCV)
#include "hamon/io/image_file.hpp"
#include "hamon/io/image_sequence.hpp"
#include "hamon/io/intrinsics_file.hpp"
#include "hamon/io/json_lines.hpp"
#include "hamon/io/opencv_image.hpp"
#include "hamon/io/pictures.hpp"
#endif
#if defined(HAMON_HAVE_PCL)
#include "hamon/io/pcl_cloud.hpp"
#endif
#if defined(HAMON_HAVE_OPENNI2)
#include "hamon/io/openni2_source.hpp"
#endif
