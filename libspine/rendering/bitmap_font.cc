#include "rendering/bitmap_font.h"

#include <cctype>
#include <cmath>
#include <vector>

namespace spine {
namespace {

struct GlyphSource {
  char c;
  const char* rows[kGlyphHeight];  // '#' = painted
};

// clang-format off
constexpr GlyphSource kGlyphs[] = {
  {'0', {".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###."}},
  {'1', {"..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."}},
  {'2', {".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####"}},
  {'3', {"#####", "...#.", "..#..", "...#.", "....#", "#...#", ".###."}},
  {'4', {"...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#."}},
  {'5', {"#####", "#....", "####.", "....#", "....#", "#...#", ".###."}},
  {'6', {"..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###."}},
  {'7', {"#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#..."}},
  {'8', {".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###."}},
  {'9', {".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##.."}},
  {'A', {".###.", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"}},
  {'B', {"####.", "#...#", "#...#", "####.", "#...#", "#...#", "####."}},
  {'C', {".###.", "#...#", "#....", "#....", "#....", "#...#", ".###."}},
  {'D', {"###..", "#..#.", "#...#", "#...#", "#...#", "#..#.", "###.."}},
  {'E', {"#####", "#....", "#....", "####.", "#....", "#....", "#####"}},
  {'F', {"#####", "#....", "#....", "####.", "#....", "#....", "#...."}},
  {'G', {".###.", "#...#", "#....", "#.###", "#...#", "#...#", ".####"}},
  {'H', {"#...#", "#...#", "#...#", "#####", "#...#", "#...#", "#...#"}},
  {'I', {".###.", "..#..", "..#..", "..#..", "..#..", "..#..", ".###."}},
  {'J', {"..###", "...#.", "...#.", "...#.", "...#.", "#..#.", ".##.."}},
  {'K', {"#...#", "#..#.", "#.#..", "##...", "#.#..", "#..#.", "#...#"}},
  {'L', {"#....", "#....", "#....", "#....", "#....", "#....", "#####"}},
  {'M', {"#...#", "##.##", "#.#.#", "#.#.#", "#...#", "#...#", "#...#"}},
  {'N', {"#...#", "#...#", "##..#", "#.#.#", "#..##", "#...#", "#...#"}},
  {'O', {".###.", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."}},
  {'P', {"####.", "#...#", "#...#", "####.", "#....", "#....", "#...."}},
  {'Q', {".###.", "#...#", "#...#", "#...#", "#.#.#", "#..#.", ".##.#"}},
  {'R', {"####.", "#...#", "#...#", "####.", "#.#..", "#..#.", "#...#"}},
  {'S', {".####", "#....", "#....", ".###.", "....#", "....#", "####."}},
  {'T', {"#####", "..#..", "..#..", "..#..", "..#..", "..#..", "..#.."}},
  {'U', {"#...#", "#...#", "#...#", "#...#", "#...#", "#...#", ".###."}},
  {'V', {"#...#", "#...#", "#...#", "#...#", "#...#", ".#.#.", "..#.."}},
  {'W', {"#...#", "#...#", "#...#", "#.#.#", "#.#.#", "#.#.#", ".#.#."}},
  {'X', {"#...#", "#...#", ".#.#.", "..#..", ".#.#.", "#...#", "#...#"}},
  {'Y', {"#...#", "#...#", ".#.#.", "..#..", "..#..", "..#..", "..#.."}},
  {'Z', {"#####", "....#", "...#.", "..#..", ".#...", "#....", "#####"}},
  {' ', {".....", ".....", ".....", ".....", ".....", ".....", "....."}},
  {'.', {".....", ".....", ".....", ".....", ".....", ".##..", ".##.."}},
  {',', {".....", ".....", ".....", ".....", ".##..", "..#..", ".#..."}},
  {':', {".....", ".##..", ".##..", ".....", ".##..", ".##..", "....."}},
  {'-', {".....", ".....", ".....", "#####", ".....", ".....", "....."}},
  {'+', {".....", "..#..", "..#..", "#####", "..#..", "..#..", "....."}},
  {'=', {".....", ".....", "#####", ".....", "#####", ".....", "....."}},
  {'/', {".....", "....#", "...#.", "..#..", ".#...", "#....", "....."}},
  {'(', {"...#.", "..#..", ".#...", ".#...", ".#...", "..#..", "...#."}},
  {')', {".#...", "..#..", "...#.", "...#.", "...#.", "..#..", ".#..."}},
  {'[', {".###.", ".#...", ".#...", ".#...", ".#...", ".#...", ".###."}},
  {']', {".###.", "...#.", "...#.", "...#.", "...#.", "...#.", ".###."}},
  {'<', {"...#.", "..#..", ".#...", "#....", ".#...", "..#..", "...#."}},
  {'>', {".#...", "..#..", "...#.", "....#", "...#.", "..#..", ".#..."}},
  {'%', {"##...", "##..#", "...#.", "..#..", ".#...", "#..##", "...##"}},
  {'_', {".....", ".....", ".....", ".....", ".....", ".....", "#####"}},
  {'\'', {"..#..", "..#..", ".#...", ".....", ".....", ".....", "....."}},
  {'*', {".....", "..#..", "#.#.#", ".###.", "#.#.#", "..#..", "....."}},
  {'#', {".#.#.", ".#.#.", "#####", ".#.#.", "#####", ".#.#.", ".#.#."}},
  {'!', {"..#..", "..#..", "..#..", "..#..", "..#..", ".....", "..#.."}},
  {'?', {".###.", "#...#", "....#", "...#.", "..#..", ".....", "..#.."}},
  {'|', {"..#..", "..#..", "..#..", "..#..", "..#..", "..#..", "..#.."}},
};
constexpr const char* kDegreeRows[kGlyphHeight] = {".##..", "#..#.", "#..#.", ".##..", ".....", ".....", "....."};
constexpr const char* kBoxRows[kGlyphHeight] = {"#####", "#...#", "#...#", "#...#", "#...#", "#...#", "#####"};
// clang-format on

GlyphRows Encode(const char* const rows[kGlyphHeight]) {
  GlyphRows out{};
  for (int r = 0; r < kGlyphHeight; ++r) {
    for (int c = 0; c < kGlyphWidth; ++c) {
      if (rows[r][c] == '#') out[r] |= static_cast<std::uint8_t>(1u << (kGlyphWidth - 1 - c));
    }
  }
  return out;
}

const GlyphSource* Find(char c) {
  const char upper = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (const GlyphSource& g : kGlyphs) {
    if (g.c == upper) return &g;
  }
  return nullptr;
}

// UTF-8 text as glyphs: ASCII bytes map to their glyph, "°" (C2 B0) to the
// degree sign, any other multi-byte sequence to one hollow box.
std::vector<GlyphRows> Layout(std::string_view text) {
  std::vector<GlyphRows> glyphs;
  for (size_t i = 0; i < text.size(); ++i) {
    const auto byte = static_cast<unsigned char>(text[i]);
    if (byte < 0x80) {
      glyphs.push_back(Glyph(text[i]));
      continue;
    }
    const bool degree =
        byte == 0xC2 && i + 1 < text.size() && static_cast<unsigned char>(text[i + 1]) == 0xB0;
    glyphs.push_back(degree ? DegreeGlyph() : Encode(kBoxRows));
    while (i + 1 < text.size() && (static_cast<unsigned char>(text[i + 1]) & 0xC0) == 0x80) ++i;
  }
  return glyphs;
}

}  // namespace

GlyphRows Glyph(char c) {
  const GlyphSource* g = Find(c);
  return Encode(g ? g->rows : kBoxRows);
}

bool HasGlyph(char c) { return Find(c) != nullptr; }

GlyphRows DegreeGlyph() { return Encode(kDegreeRows); }

TextSize MeasureText(std::string_view text, int scale) {
  const int n = static_cast<int>(Layout(text).size());
  if (n == 0 || scale < 1) return {};
  return {(n * kGlyphAdvance - 1) * scale, kGlyphHeight * scale};
}

void DrawText(std::string_view text, double x, double y, int scale, const Rgba& colour,
              RgbaImage* image, TextAnchor anchor, TextDirection direction) {
  if (scale < 1) return;
  const std::vector<GlyphRows> glyphs = Layout(text);
  if (glyphs.empty()) return;
  const int text_w = (static_cast<int>(glyphs.size()) * kGlyphAdvance - 1) * scale;
  const int text_h = kGlyphHeight * scale;
  const bool upward = direction == TextDirection::kUpward;
  const int box_w = upward ? text_h : text_w;
  const int box_h = upward ? text_w : text_h;
  double fx = 0.0, fy = 0.0;  // anchor position inside the box, fraction of its size
  switch (anchor) {
    case TextAnchor::kTopLeft:
      break;
    case TextAnchor::kTopCentre:
      fx = 0.5;
      break;
    case TextAnchor::kTopRight:
      fx = 1.0;
      break;
    case TextAnchor::kCentreLeft:
      fy = 0.5;
      break;
    case TextAnchor::kCentre:
      fx = 0.5;
      fy = 0.5;
      break;
    case TextAnchor::kCentreRight:
      fx = 1.0;
      fy = 0.5;
      break;
    case TextAnchor::kBottomLeft:
      fy = 1.0;
      break;
    case TextAnchor::kBottomCentre:
      fx = 0.5;
      fy = 1.0;
      break;
    case TextAnchor::kBottomRight:
      fx = 1.0;
      fy = 1.0;
      break;
  }
  const int bx = static_cast<int>(std::lround(x - fx * box_w));
  const int by = static_cast<int>(std::lround(y - fy * box_h));
  for (size_t g = 0; g < glyphs.size(); ++g) {
    for (int r = 0; r < kGlyphHeight; ++r) {
      for (int c = 0; c < kGlyphWidth; ++c) {
        if (!(glyphs[g][r] & (1u << (kGlyphWidth - 1 - c)))) continue;
        // (u, v): the font unit's top-left pixel in the unrotated text box.
        const int u = (static_cast<int>(g) * kGlyphAdvance + c) * scale;
        const int v = r * scale;
        for (int dv = 0; dv < scale; ++dv) {
          for (int du = 0; du < scale; ++du) {
            if (upward) {
              image->Blend(bx + v + dv, by + text_w - 1 - (u + du), colour);
            } else {
              image->Blend(bx + u + du, by + v + dv, colour);
            }
          }
        }
      }
    }
  }
}

}  // namespace spine
