#pragma once
// A compiled-in 5x7 bitmap font: A-Z, 0-9, space and . , : - + = / ( ) [ ]
// < > % _ ' * # ! ? | and the degree sign (UTF-8 "°"). Lowercase letters are
// drawn as capitals; any other character as a hollow box.

#include <array>
#include <cstdint>
#include <string_view>

#include "rendering/colour.h"
#include "rendering/image.h"

namespace spine {

inline constexpr int kGlyphWidth = 5;    ///< font units (pixels at scale 1)
inline constexpr int kGlyphHeight = 7;   ///< font units
inline constexpr int kGlyphAdvance = 6;  ///< glyph width plus one unit of spacing

/// Rows of a glyph, top first; bit 4 of a row is its leftmost column.
using GlyphRows = std::array<std::uint8_t, kGlyphHeight>;

/// The glyph of one ASCII character (lowercase maps to uppercase; an
/// unknown character to the hollow box).
GlyphRows Glyph(char c);
/// True if `c` has a glyph of its own (not the hollow box).
bool HasGlyph(char c);
/// The glyph of the degree sign.
GlyphRows DegreeGlyph();

struct TextSize {
  int width_px = 0;
  int height_px = 0;
};

/// Size of `text` (UTF-8; "°" is one glyph) drawn horizontally at integer
/// `scale` >= 1: (n * 6 - 1) * scale wide, 7 * scale high; 0 x 0 if empty.
TextSize MeasureText(std::string_view text, int scale);

/// Which point of the text's box is placed at the anchor position.
enum class TextAnchor {
  kTopLeft,
  kTopCentre,
  kTopRight,
  kCentreLeft,
  kCentre,
  kCentreRight,
  kBottomLeft,
  kBottomCentre,
  kBottomRight,
};

enum class TextDirection {
  kHorizontal,
  kUpward,  ///< rotated 90 degrees counterclockwise: reads bottom to top (y-axis titles)
};

/// Draws `text` with the `anchor` point of its box (after rotation) at
/// (x, y) px; the box's corner is rounded to whole pixels. Each font unit is
/// a scale x scale block of pixels painted with `colour` (blended).
void DrawText(std::string_view text, double x, double y, int scale, const Rgba& colour,
              RgbaImage* image, TextAnchor anchor = TextAnchor::kTopLeft,
              TextDirection direction = TextDirection::kHorizontal);

}  // namespace spine
