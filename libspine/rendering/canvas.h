#pragma once
// 2D drawing on an RgbaImage in pixel coordinates (x right, y down, pixel
// (i, j) covers [i, i + 1) x [j, j + 1)). A pixel is painted when its centre
// (i + 0.5, j + 0.5) lies inside the shape: no anti-aliasing, so the result
// depends only on the input (deterministic) and a shape's colour is exact.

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

/// Fills `rect` (corners in any order).
void FillRect(const PixelRect& rect, const Rgba& colour, RgbaImage* image);
/// The outline of `rect`, `width_px` wide, inside the rectangle.
void StrokeRect(const PixelRect& rect, double width_px, const Rgba& colour, RgbaImage* image);
/// A segment from `a` to `b`, `width_px` wide with round caps.
void DrawLine(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double width_px,
              const Rgba& colour, RgbaImage* image);
/// A filled disc.
void FillDisc(const Eigen::Vector2d& centre, double radius_px, const Rgba& colour,
              RgbaImage* image);
/// An upright cross "+" of half-size `half_px` and stroke `width_px`.
void DrawCross(const Eigen::Vector2d& centre, double half_px, double width_px, const Rgba& colour,
               RgbaImage* image);

}  // namespace spine
