#pragma once
/// \file
/// Clothing colours of a rendered person: an `Outfit` (one colour per
/// clothing role) turned into a per-part palette by telling which role each
/// body part plays. The renderer knows parts only by index, so the body
/// template (or the caller) says e.g. "part 0 is the torso: top".
/// Colour histograms of persons (seed 4.2, HSV re-identification) need
/// persons with distinct, plausible clothing; `Outfit::random` draws them.
#include <cmath>
#include <cstdint>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/random.hpp"

namespace hamon::render {

/// What covers a body part.
enum class ClothingRole : std::uint8_t { skin, hair, top, sleeve, bottom, shoes };

/// One colour per clothing role (8-bit sRGB).
struct Outfit {
  Rgb8 skin{224, 172, 138};
  Rgb8 hair{60, 40, 30};
  Rgb8 top{40, 80, 160};
  Rgb8 sleeve{40, 80, 160};
  Rgb8 bottom{50, 50, 60};
  Rgb8 shoes{30, 30, 30};

  [[nodiscard]] Rgb8 operator[](ClothingRole r) const noexcept {
    switch (r) {
      case ClothingRole::skin: return skin;
      case ClothingRole::hair: return hair;
      case ClothingRole::top: return top;
      case ClothingRole::sleeve: return sleeve;
      case ClothingRole::bottom: return bottom;
      case ClothingRole::shoes: return shoes;
    }
    return top;
  }

  /// A plausible random outfit: skin from a range of human skin tones, a
  /// saturated or neutral top, long or short sleeves, darker trousers.
  static Outfit random(std::uint64_t seed) {
    Rng rng(seed);
    auto u8 = [](double x) { return std::uint8_t(x < 0 ? 0 : x > 255 ? 255 : x + 0.5); };
    auto hsv = [&](double h_deg, double s, double v) {
      const double c = v * s, hp = h_deg / 60.0, x = c * (1 - std::abs(std::fmod(hp, 2.0) - 1));
      double r = 0, g = 0, b = 0;
      if (hp < 1) r = c, g = x; else if (hp < 2) r = x, g = c; else if (hp < 3) g = c, b = x;
      else if (hp < 4) g = x, b = c; else if (hp < 5) r = x, b = c; else r = c, b = x;
      const double m = v - c;
      return Rgb8{u8(255 * (r + m)), u8(255 * (g + m)), u8(255 * (b + m))};
    };
    Outfit o;
    const double tone = rng.uniform();  // dark to light skin
    o.skin = hsv(rng.uniform(15, 30), 0.35 + 0.25 * (1 - tone), 0.35 + 0.55 * tone);
    o.hair = hsv(rng.uniform(15, 40), rng.uniform(0.3, 0.7), rng.uniform(0.08, 0.5));
    const bool neutral_top = rng.bernoulli(0.3);
    o.top = neutral_top ? hsv(0, 0, rng.uniform(0.15, 0.9)) : hsv(rng.uniform(0, 360), rng.uniform(0.45, 0.9), rng.uniform(0.35, 0.9));
    o.sleeve = rng.bernoulli(0.3) ? o.skin : o.top;
    o.bottom = rng.bernoulli(0.5) ? hsv(rng.uniform(200, 235), rng.uniform(0.3, 0.7), rng.uniform(0.2, 0.55))
                                  : hsv(rng.uniform(0, 360), rng.uniform(0.0, 0.5), rng.uniform(0.12, 0.6));
    o.shoes = hsv(rng.uniform(0, 40), rng.uniform(0.0, 0.5), rng.uniform(0.05, 0.35));
    return o;
  }
};

/// Per-part colours of one person (index = 0-based body part).
struct PartPalette {
  std::vector<Rgb8> colors;

  /// The colours of `outfit` for parts playing `roles` (one role per part).
  static PartPalette from_outfit(const std::vector<ClothingRole>& roles, const Outfit& outfit) {
    PartPalette p;
    p.colors.reserve(roles.size());
    for (auto r : roles) p.colors.push_back(outfit[r]);
    return p;
  }
  /// One colour for every part (e.g. a mannequin).
  static PartPalette uniform(int parts, Rgb8 c) {
    if (parts < 0) throw ConfigError("PartPalette::uniform parts", "a count >= 0");
    return {std::vector<Rgb8>(std::size_t(parts), c)};
  }
};

}  // namespace hamon::render
