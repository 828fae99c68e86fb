#pragma once
/// \file
/// hamon detect: human detection in depth (seed 3.2-3.4) — motion-based and
/// map-based background removal, the single-image top-down head detector with
/// verification and graph segmentation, fallen-person detection, and the
/// laser leg detector and tracker (seed 3.6). Eigen only.
#include "hamon/detect/components.hpp"
#include "hamon/detect/fallen_person.hpp"
#include "hamon/detect/graph_segmentation.hpp"
#include "hamon/detect/ground_plane.hpp"
#include "hamon/detect/head_detector.hpp"
#include "hamon/detect/head_verifier.hpp"
#include "hamon/detect/human_blob.hpp"
#include "hamon/detect/leg_detector.hpp"
#include "hamon/detect/leg_features.hpp"
#include "hamon/detect/leg_scan.hpp"
#include "hamon/detect/leg_tracker.hpp"
#include "hamon/detect/map_background.hpp"
#include "hamon/detect/motion_background.hpp"
#include "hamon/detect/person.hpp"
#include "hamon/detect/planes.hpp"
#include "hamon/detect/single_image_detector.hpp"
