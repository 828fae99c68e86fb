#pragma once
/// \file
/// Label ranges of rendered label images and a palette to look at them.
///
/// A rendered `LabelImage` holds, per pixel:
///   - 0: background (no surface within the far plane);
///   - 1..127 (`kFirstPartLabel`..`kLastPartLabel`): body part `p` (0-based,
///     body template order) of any person as `p + 1`; which person it is is
///     in the separate person-index image;
///   - 128..254 (`kFirstSceneLabel`..`kLastSceneLabel`): scene objects; the
///     built-in classes are `SceneClass`, users may use any value in the range;
///   - 255: reserved (never written by the renderer).
/// Body part classifiers (seed 5.2) train on labels 1..P; everything else is
/// "not a person".
#include <array>
#include <cstdint>

#include "hamon/core/image.hpp"

namespace hamon::render {

inline constexpr std::uint8_t kBackgroundLabel = 0;
inline constexpr std::uint8_t kFirstPartLabel = 1;
inline constexpr std::uint8_t kLastPartLabel = 127;
inline constexpr std::uint8_t kFirstSceneLabel = 128;
inline constexpr std::uint8_t kLastSceneLabel = 254;
/// The largest part count a body may have (labels 1..127).
inline constexpr int kMaxBodyParts = kLastPartLabel - kFirstPartLabel + 1;

/// Built-in scene object classes (values are labels in the scene range).
enum class SceneClass : std::uint8_t {
  floor = 128, wall, table, chair, cupboard, bed, cup, pillbox, occluder, other,
};

[[nodiscard]] constexpr std::uint8_t label_of(SceneClass c) noexcept { return static_cast<std::uint8_t>(c); }
/// Label of body part `part` (0-based).
[[nodiscard]] constexpr std::uint8_t part_label(int part) noexcept { return std::uint8_t(kFirstPartLabel + part); }
[[nodiscard]] constexpr bool is_part_label(std::uint8_t l) noexcept { return l >= kFirstPartLabel && l <= kLastPartLabel; }
[[nodiscard]] constexpr bool is_scene_label(std::uint8_t l) noexcept {
  return l >= kFirstSceneLabel && l <= kLastSceneLabel;
}
/// 0-based part of a part label (-1 for other labels).
[[nodiscard]] constexpr int part_of_label(std::uint8_t l) noexcept { return is_part_label(l) ? l - kFirstPartLabel : -1; }

/// A fixed colour per label for pictures: saturated, well separated hues
/// for body parts; muted greys/browns for scene objects; black background.
[[nodiscard]] inline Rgb8 label_color(std::uint8_t l) noexcept {
  static constexpr std::array<Rgb8, 16> parts = {{{230, 25, 75},   {60, 180, 75},  {255, 225, 25}, {0, 130, 200},
                                                  {245, 130, 48},  {145, 30, 180}, {70, 240, 240}, {240, 50, 230},
                                                  {210, 245, 60},  {250, 190, 212}, {0, 128, 128}, {220, 190, 255},
                                                  {170, 110, 40},  {255, 250, 200}, {128, 0, 0},   {170, 255, 195}}};
  if (l == kBackgroundLabel) return {0, 0, 0};
  if (is_part_label(l)) return parts[std::size_t(l - kFirstPartLabel) % parts.size()];
  if (l == label_of(SceneClass::floor)) return {90, 90, 90};
  if (l == label_of(SceneClass::wall)) return {60, 60, 70};
  // Other scene labels: muted, distinct per label.
  const unsigned h = (unsigned(l) * 2654435761u) >> 24;
  return {std::uint8_t(70 + (h & 63)), std::uint8_t(60 + ((h >> 2) & 63)), std::uint8_t(50 + ((h >> 4) & 63))};
}

/// A label image as a colour picture (see label_color()).
[[nodiscard]] inline ColorImage colorize_labels(ImageView<const std::uint8_t> labels) {
  ColorImage out(labels.width(), labels.height());
  for (int v = 0; v < labels.height(); ++v)
    for (int u = 0; u < labels.width(); ++u) out(u, v) = label_color(labels(u, v));
  return out;
}

}  // namespace hamon::render
