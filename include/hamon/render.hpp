#pragma once
/// \file
/// Module render: z-buffer rendering of persons and home scenes, a
/// Kinect/Xtion sensor model and deterministic synthetic RGB-D sequences
/// with ground truth (Eigen only). See docs/render.md.
#include "hamon/render/appearance.hpp"
#include "hamon/render/camera_placement.hpp"
#include "hamon/render/labels.hpp"
#include "hamon/render/rasterizer.hpp"
#include "hamon/render/renderer.hpp"
#include "hamon/render/scene.hpp"
#include "hamon/render/sensor_model.hpp"
#include "hamon/render/stick_figure.hpp"
#include "hamon/render/synthetic_sequence.hpp"
