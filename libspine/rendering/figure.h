#pragma once
// A 2D figure drawn once and written as PNG, SVG or PDF: the plots' and the
// snapshots' overlays' drawing surface. Backed by a Cairo recording surface
// (cairo stays private to rendering/figure.cc); text is set in DejaVu Sans
// (fonts-dejavu-core) through FreeType, unhinted and anti-aliased, so the
// same drawing gives the same bytes on every machine with those packages.
//
// Coordinates are pixels of the raster output: x right, y down, origin at
// the top-left corner; pixel (i, j) covers [i, i + 1) x [j, j + 1). Vector
// outputs use 1 px = 1 pt.
//
// Text is UTF-8 (°, α, β, χ², ± directly) with two markups: "_{...}" sets
// a subscript and "^{...}" a superscript (0.7 of the size, lowered by 0.2
// or raised by 0.35 of it); a '_' or '^' not followed by '{' is literal.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "rendering/colour.h"
#include "rendering/image.h"

namespace spine {

/// An axis-aligned rectangle in pixel coordinates, x0 <= x1, y0 <= y1.
struct PixelRect {
  double x0 = 0.0;
  double y0 = 0.0;
  double x1 = 0.0;
  double y1 = 0.0;

  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
  bool Contains(const Eigen::Vector2d& p) const {
    return p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1;
  }
};

/// Which point of the text's box is placed at the anchor position. The box
/// spans the font's ascent above the baseline and its descent below.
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

struct Font {
  double size_px = 16.0;  ///< em size, > 0
  bool bold = false;
};

/// The unrotated box of a text: advance width and ascent + descent, px.
struct TextBox {
  double width_px = 0.0;
  double height_px = 0.0;
};

/// The box `text` occupies in `font` (markup applied).
/// @throws std::runtime_error if the DejaVu fonts cannot be loaded (names the
///   file and the package).
TextBox MeasureText(std::string_view text, const Font& font);

/// The box of `text` drawn at (x, y) with `anchor` and `direction`, px.
PixelRect TextRect(std::string_view text, double x, double y, const Font& font, TextAnchor anchor,
                   TextDirection direction = TextDirection::kHorizontal);

class Figure {
 public:
  /// A width x height px figure filled with `background`. Precondition:
  /// sizes in [1, 16384].
  Figure(int width_px, int height_px, const Rgba& background);
  /// A figure whose background is `image` (e.g. a 3D render to annotate).
  explicit Figure(const RgbaImage& image);
  ~Figure();
  Figure(Figure&&) noexcept;
  Figure& operator=(Figure&&) noexcept;
  Figure(const Figure&) = delete;
  Figure& operator=(const Figure&) = delete;

  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }

  void FillRect(const PixelRect& rect, const Rgba& colour);
  /// The outline of `rect`, `width_px` wide, inside the rectangle.
  void StrokeRect(const PixelRect& rect, double width_px, const Rgba& colour);
  /// A segment, `width_px` wide with round caps.
  void DrawLine(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double width_px,
                const Rgba& colour);
  /// Connected segments through `points` (round joins and caps); a NaN point
  /// breaks the line (a gap).
  void DrawPolyline(const std::vector<Eigen::Vector2d>& points, double width_px,
                    const Rgba& colour);
  /// Same, dashed: `dash_px` on, `dash_px` off.
  void DrawDashedPolyline(const std::vector<Eigen::Vector2d>& points, double width_px,
                          double dash_px, const Rgba& colour);
  void FillDisc(const Eigen::Vector2d& centre, double radius_px, const Rgba& colour);
  /// The polygon through `points`, closed and filled (e.g. an arrowhead).
  void FillPolygon(const std::vector<Eigen::Vector2d>& points, const Rgba& colour);
  /// An upright cross "+" of half-size `half_px` and stroke `width_px`.
  void DrawCross(const Eigen::Vector2d& centre, double half_px, double width_px,
                 const Rgba& colour);
  /// Draws `text` with the `anchor` point of its box (after rotation) at (x, y).
  void DrawText(std::string_view text, double x, double y, const Font& font, const Rgba& colour,
                TextAnchor anchor = TextAnchor::kTopLeft,
                TextDirection direction = TextDirection::kHorizontal);
  /// `image` scaled by `scale` with its top-left corner at (x, y).
  void DrawImage(const RgbaImage& image, double x, double y, double scale = 1.0);
  /// `other`'s drawing scaled by `scale` with its top-left corner at (x, y):
  /// vectors stay vectors in SVG and PDF (e.g. a chart on a summary page).
  void DrawFigure(const Figure& other, double x, double y, double scale = 1.0);

  /// The figure rasterised at `scale` pixels per unit: round(width_px *
  /// scale) x round(height_px * scale). Precondition: scale in (0, 16].
  RgbaImage Rasterise(double scale = 1.0) const;
  /// PNG bytes of Rasterise(scale).
  std::string EncodePng(double scale = 1.0) const;
  /// An SVG document (UTF-8), element ids numbered from 1 in document order.
  std::string EncodeSvg() const;
  /// A one-page PDF, 1 px = 1 pt, without a creation date (so the bytes
  /// depend on the drawing only).
  std::string EncodePdf() const;

 private:
  friend std::string EncodePdf(const std::vector<const Figure*>& pages);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_px_ = 0;
  int height_px_ = 0;
};

/// Several pages of figures as one PDF (e.g. a patient's summary), each page
/// of its figure's size, without a creation date. Precondition: non-empty.
std::string EncodePdf(const std::vector<const Figure*>& pages);

}  // namespace spine
