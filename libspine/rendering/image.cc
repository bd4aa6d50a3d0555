#include "rendering/image.h"

#include <stdexcept>

namespace spine {

RgbaImage::RgbaImage(int w, int h, Rgba8 fill) : width(w), height(h) {
  if (w < 0 || h < 0) throw std::invalid_argument("RgbaImage: negative size");
  pixels.resize(static_cast<size_t>(w) * static_cast<size_t>(h) * 4);
  for (size_t i = 0; i < pixels.size(); i += 4) {
    pixels[i] = fill.r;
    pixels[i + 1] = fill.g;
    pixels[i + 2] = fill.b;
    pixels[i + 3] = fill.a;
  }
}

Rgba8 RgbaImage::At(int x, int y) const {
  const size_t i =
      (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * 4;
  return {pixels[i], pixels[i + 1], pixels[i + 2], pixels[i + 3]};
}

void RgbaImage::Set(int x, int y, Rgba8 c) {
  if (!Contains(x, y)) return;
  const size_t i =
      (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)) * 4;
  pixels[i] = c.r;
  pixels[i + 1] = c.g;
  pixels[i + 2] = c.b;
  pixels[i + 3] = c.a;
}

void RgbaImage::Blend(int x, int y, const Rgba& c) {
  if (!Contains(x, y)) return;
  if (c.a >= 1.0) {
    Set(x, y, ToRgba8(c));
    return;
  }
  const Rgba8 d = At(x, y);
  const double da = d.a / 255.0;
  const double out_a = c.a + da * (1.0 - c.a);
  if (out_a <= 0.0) {
    Set(x, y, Rgba8{0, 0, 0, 0});
    return;
  }
  auto channel = [&](double src, std::uint8_t dst) {
    return (src * c.a + dst / 255.0 * da * (1.0 - c.a)) / out_a;
  };
  Set(x, y, ToRgba8({channel(c.r, d.r), channel(c.g, d.g), channel(c.b, d.b), out_a}));
}

RgbaImage Downsample(const RgbaImage& image, int factor) {
  if (factor < 1 || image.width % factor != 0 || image.height % factor != 0) {
    throw std::invalid_argument("Downsample: factor must be >= 1 and divide the image size");
  }
  if (factor == 1) return image;
  RgbaImage out(image.width / factor, image.height / factor, Rgba8{});
  const int n = factor * factor;
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      int sum[4] = {0, 0, 0, 0};
      for (int dy = 0; dy < factor; ++dy) {
        const size_t row = static_cast<size_t>(y * factor + dy) * static_cast<size_t>(image.width);
        for (int dx = 0; dx < factor; ++dx) {
          const size_t i = (row + static_cast<size_t>(x * factor + dx)) * 4;
          for (int c = 0; c < 4; ++c) sum[c] += image.pixels[i + c];
        }
      }
      const size_t o =
          (static_cast<size_t>(y) * static_cast<size_t>(out.width) + static_cast<size_t>(x)) * 4;
      for (int c = 0; c < 4; ++c)
        out.pixels[o + c] = static_cast<std::uint8_t>((sum[c] + n / 2) / n);
    }
  }
  return out;
}

}  // namespace spine
