#pragma once
// Colours of the renderer and the plots, and the palette of docs/rendering.md.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace spine {

/// A colour with straight (not premultiplied) alpha, each channel in [0, 1].
/// a = 1 is opaque; a < 1 is drawn translucent (after opaque geometry).
struct Rgba {
  double r = 0.0;
  double g = 0.0;
  double b = 0.0;
  double a = 1.0;

  bool IsOpaque() const { return a >= 1.0; }
  bool IsValid() const {
    for (double c : {r, g, b, a}) {
      if (!(c >= 0.0 && c <= 1.0)) return false;
    }
    return true;
  }
};

/// One 8-bit RGBA pixel.
struct Rgba8 {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  std::uint8_t a = 255;

  friend bool operator==(const Rgba8& x, const Rgba8& y) {
    return x.r == y.r && x.g == y.g && x.b == y.b && x.a == y.a;
  }
  friend bool operator!=(const Rgba8& x, const Rgba8& y) { return !(x == y); }
};

/// Rounds each channel to the nearest of 0..255 (clamped).
inline std::uint8_t ToByte(double c) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(c, 0.0, 1.0) * 255.0));
}
inline Rgba8 ToRgba8(const Rgba& c) { return {ToByte(c.r), ToByte(c.g), ToByte(c.b), ToByte(c.a)}; }

/// The palette (docs/rendering.md lists it with its meaning).
namespace colours {
inline constexpr Rgba kBackground{1.0, 1.0, 1.0, 1.0};        ///< white
inline constexpr Rgba kBone{0.90, 0.84, 0.70, 1.0};           ///< the primary (bent) spine
inline constexpr Rgba kOverlaySpine{0.25, 0.45, 0.85, 0.45};  ///< the overlaid (standing) spine
inline constexpr Rgba kPelvis{0.78, 0.74, 0.64, 1.0};
inline constexpr Rgba kSkin{0.93, 0.76, 0.65, 0.25};           ///< translucent body surface
inline constexpr Rgba kMeasuredMarker{0.85, 0.10, 0.10, 1.0};  ///< red
inline constexpr Rgba kModelMarker{0.10, 0.35, 0.90, 1.0};     ///< blue
inline constexpr Rgba kMarkerPair{0.30, 0.30, 0.30, 1.0};      ///< measured-model lines
inline constexpr Rgba kJointCentre{0.05, 0.55, 0.15, 1.0};     ///< green crosses
inline constexpr Rgba kText{0.10, 0.10, 0.10, 1.0};
inline constexpr Rgba kGrid{0.88, 0.88, 0.88, 1.0};
/// Plot series, in order (Okabe-Ito, distinguishable with colour blindness).
inline constexpr std::array<Rgba, 6> kSeries = {{{0.00, 0.45, 0.70, 1.0},
                                                 {0.90, 0.62, 0.00, 1.0},
                                                 {0.00, 0.62, 0.45, 1.0},
                                                 {0.80, 0.40, 0.00, 1.0},
                                                 {0.80, 0.47, 0.65, 1.0},
                                                 {0.34, 0.71, 0.91, 1.0}}};
}  // namespace colours

}  // namespace spine
