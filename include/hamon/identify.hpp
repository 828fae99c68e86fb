#pragma once
/// \file
/// Umbrella of hamon's identify module (seed section 4, component
/// hamon::opencv): face identification with a CNN embedding (4.2) and
/// body-based re-identification from anthropometrics and clothing colour (4.3).
#include "hamon/identify/anthropometrics.hpp"
#include "hamon/identify/body_colour.hpp"
#include "hamon/identify/body_reidentifier.hpp"
#include "hamon/identify/face_aligner.hpp"
#include "hamon/identify/face_database.hpp"
#include "hamon/identify/face_detector.hpp"
#include "hamon/identify/face_encoder.hpp"
#include "hamon/identify/face_landmark_net.hpp"
#include "hamon/identify/face_recognition_net.hpp"
#include "hamon/identify/hsv_histogram.hpp"
#include "hamon/identify/identity_fusion.hpp"
#include "hamon/identify/tfjs_weights.hpp"
