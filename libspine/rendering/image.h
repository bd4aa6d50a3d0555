#pragma once
// An 8-bit RGBA image in memory: what the renderer and the plots produce.

#include <cstdint>
#include <vector>

#include "rendering/colour.h"

namespace spine {

/// Pixel (x, y) covers [x, x + 1) x [y, y + 1) in image coordinates: x to the
/// right, y down, origin at the top-left corner (the PNG row order).
struct RgbaImage {
  int width = 0;
  int height = 0;
  /// Row-major, top row first, 4 bytes (R, G, B, A) per pixel.
  std::vector<std::uint8_t> pixels;

  RgbaImage() = default;
  /// A width x height image filled with `fill`. Precondition: sizes >= 0.
  RgbaImage(int width, int height, Rgba8 fill);

  bool Contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  /// Precondition: Contains(x, y).
  Rgba8 At(int x, int y) const;
  /// Sets the pixel; no-op outside the image.
  void Set(int x, int y, Rgba8 colour);
  /// Composites `colour` over the pixel (straight alpha, "over"); no-op
  /// outside the image. The result is rounded to 8 bits deterministically.
  void Blend(int x, int y, const Rgba& colour);
};

/// The image shrunk by an integer `factor` (box filter over factor x factor
/// blocks, rounded to nearest). Precondition: factor >= 1 divides both sizes.
RgbaImage Downsample(const RgbaImage& image, int factor);

}  // namespace spine
