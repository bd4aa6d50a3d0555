#include "rendering/canvas.h"

#include <algorithm>
#include <cmath>

namespace spine {
namespace {

// Pixel index range whose centres lie in [lo, hi].
int FirstPixel(double lo) { return static_cast<int>(std::ceil(lo - 0.5)); }
int LastPixel(double hi) { return static_cast<int>(std::floor(hi - 0.5)); }

}  // namespace

void FillRect(const PixelRect& rect, const Rgba& colour, RgbaImage* image) {
  const double x0 = std::min(rect.x0, rect.x1), x1 = std::max(rect.x0, rect.x1);
  const double y0 = std::min(rect.y0, rect.y1), y1 = std::max(rect.y0, rect.y1);
  const int i0 = std::max(0, FirstPixel(x0)), i1 = std::min(image->width - 1, LastPixel(x1));
  const int j0 = std::max(0, FirstPixel(y0)), j1 = std::min(image->height - 1, LastPixel(y1));
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) image->Blend(i, j, colour);
  }
}

void StrokeRect(const PixelRect& rect, double width_px, const Rgba& colour, RgbaImage* image) {
  const double x0 = std::min(rect.x0, rect.x1), x1 = std::max(rect.x0, rect.x1);
  const double y0 = std::min(rect.y0, rect.y1), y1 = std::max(rect.y0, rect.y1);
  const double w = std::min({width_px, 0.5 * (x1 - x0), 0.5 * (y1 - y0)});
  FillRect({x0, y0, x1, y0 + w}, colour, image);
  FillRect({x0, y1 - w, x1, y1}, colour, image);
  FillRect({x0, y0 + w, x0 + w, y1 - w}, colour, image);
  FillRect({x1 - w, y0 + w, x1, y1 - w}, colour, image);
}

void DrawLine(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double width_px,
              const Rgba& colour, RgbaImage* image) {
  const double r = 0.5 * std::max(width_px, 1.0);
  const Eigen::Vector2d lo = a.cwiseMin(b).array() - r;
  const Eigen::Vector2d hi = a.cwiseMax(b).array() + r;
  const int i0 = std::max(0, FirstPixel(lo.x())),
            i1 = std::min(image->width - 1, LastPixel(hi.x()));
  const int j0 = std::max(0, FirstPixel(lo.y())),
            j1 = std::min(image->height - 1, LastPixel(hi.y()));
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      const Eigen::Vector2d p(i + 0.5, j + 0.5);
      const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      if ((p - (a + t * ab)).squaredNorm() <= r * r) image->Blend(i, j, colour);
    }
  }
}

void FillDisc(const Eigen::Vector2d& c, double radius_px, const Rgba& colour, RgbaImage* image) {
  const int i0 = std::max(0, FirstPixel(c.x() - radius_px));
  const int i1 = std::min(image->width - 1, LastPixel(c.x() + radius_px));
  const int j0 = std::max(0, FirstPixel(c.y() - radius_px));
  const int j1 = std::min(image->height - 1, LastPixel(c.y() + radius_px));
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      if ((Eigen::Vector2d(i + 0.5, j + 0.5) - c).squaredNorm() <= radius_px * radius_px) {
        image->Blend(i, j, colour);
      }
    }
  }
}

void DrawCross(const Eigen::Vector2d& c, double half_px, double width_px, const Rgba& colour,
               RgbaImage* image) {
  const double w = 0.5 * width_px;
  FillRect({c.x() - half_px, c.y() - w, c.x() + half_px, c.y() + w}, colour, image);
  // The vertical bar without its middle, so translucent colours do not double.
  FillRect({c.x() - w, c.y() - half_px, c.x() + w, c.y() - w - 1e-9}, colour, image);
  FillRect({c.x() - w, c.y() + w + 1e-9, c.x() + w, c.y() + half_px}, colour, image);
}

}  // namespace spine
