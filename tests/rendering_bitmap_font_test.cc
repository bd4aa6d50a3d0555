// The compiled-in 5x7 bitmap font.
#include <gtest/gtest.h>

#include <bitset>
#include <set>
#include <string>

#include "rendering/bitmap_font.h"

namespace spine {
namespace {

int Bits(const GlyphRows& g) {
  int n = 0;
  for (std::uint8_t row : g) n += static_cast<int>(std::bitset<8>(row).count());
  return n;
}

int CountPainted(const RgbaImage& image) {
  int n = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) n += image.At(x, y) != Rgba8{255, 255, 255, 255};
  }
  return n;
}

TEST(RenderBitmapFont, EveryLetterAndDigitHasItsOwnDistinctGlyph) {
  const std::string chars = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  std::set<GlyphRows> seen;
  for (char c : chars) {
    EXPECT_TRUE(HasGlyph(c)) << c;
    const GlyphRows g = Glyph(c);
    EXPECT_GT(Bits(g), 5) << c;
    for (std::uint8_t row : g) EXPECT_LT(row, 32) << c;  // 5 columns only
    EXPECT_TRUE(seen.insert(g).second) << "glyph of '" << c << "' duplicates another";
  }
  for (char c : std::string(".,:-+=/()[]<>%_'*#!?| ")) EXPECT_TRUE(HasGlyph(c)) << c;
  EXPECT_EQ(Glyph('t'), Glyph('T'));
  EXPECT_FALSE(HasGlyph('~'));
  EXPECT_NE(Glyph('~'), Glyph('O'));  // the hollow box, not a letter
}

TEST(RenderBitmapFont, MeasureCountsGlyphsWithSpacing) {
  EXPECT_EQ(MeasureText("T12", 1).width_px, 3 * 6 - 1);
  EXPECT_EQ(MeasureText("T12", 3).width_px, 3 * (3 * 6 - 1));
  EXPECT_EQ(MeasureText("T12", 3).height_px, 21);
  EXPECT_EQ(MeasureText("12\xC2\xB0", 1).width_px,
            3 * 6 - 1);  // "12°": the degree sign is one glyph
  EXPECT_EQ(MeasureText("", 2).width_px, 0);
}

TEST(RenderBitmapFont, DrawPaintsEveryGlyphBitAsAScaledBlock) {
  const int scale = 3;
  RgbaImage image(200, 60, Rgba8{255, 255, 255, 255});
  DrawText("L5", 10, 10, scale, Rgba{0, 0, 0, 1}, &image);
  EXPECT_EQ(CountPainted(image), (Bits(Glyph('L')) + Bits(Glyph('5'))) * scale * scale);
  // Top-left anchor: the "L" stem starts at (10, 10).
  EXPECT_EQ(image.At(10, 10), (Rgba8{0, 0, 0, 255}));
  EXPECT_EQ(image.At(9, 10), (Rgba8{255, 255, 255, 255}));

  RgbaImage upward(60, 200, Rgba8{255, 255, 255, 255});
  DrawText("L5", 30, 100, scale, Rgba{0, 0, 0, 1}, &upward, TextAnchor::kCentre,
           TextDirection::kUpward);
  EXPECT_EQ(CountPainted(upward), CountPainted(image));
  // Rotated counterclockwise: the "L" (first glyph) is at the bottom; its
  // stem (left column) is at the box's left edge, its foot to the right.
  int min_x = 1000, max_x = -1, min_y = 1000, max_y = -1;
  for (int y = 0; y < upward.height; ++y) {
    for (int x = 0; x < upward.width; ++x) {
      if (upward.At(x, y) == Rgba8{255, 255, 255, 255}) continue;
      min_x = std::min(min_x, x);
      max_x = std::max(max_x, x);
      min_y = std::min(min_y, y);
      max_y = std::max(max_y, y);
    }
  }
  EXPECT_EQ(max_x - min_x + 1, 7 * scale);
  EXPECT_EQ(max_y - min_y + 1, (2 * 6 - 1) * scale);
  // The L's stem (its left column, all 7 rows) becomes the box's bottom row.
  for (int x = min_x; x <= max_x; ++x)
    EXPECT_NE(upward.At(x, max_y), (Rgba8{255, 255, 255, 255})) << x;
}

}  // namespace
}  // namespace spine
