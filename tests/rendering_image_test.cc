// RgbaImage, compositing and downsampling.
#include <gtest/gtest.h>

#include "rendering/image.h"

namespace spine {
namespace {

int CountColour(const RgbaImage& image, Rgba8 colour) {
  int n = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) n += image.At(x, y) == colour;
  }
  return n;
}

TEST(RenderImage, SetAtAndBoundsIgnoreOutside) {
  RgbaImage image(4, 3, Rgba8{1, 2, 3, 4});
  EXPECT_EQ(image.pixels.size(), 4u * 3u * 4u);
  image.Set(3, 2, Rgba8{9, 8, 7, 6});
  EXPECT_EQ(image.At(3, 2), (Rgba8{9, 8, 7, 6}));
  EXPECT_EQ(image.At(0, 0), (Rgba8{1, 2, 3, 4}));
  image.Set(4, 0, Rgba8{0, 0, 0, 0});  // outside: ignored
  image.Set(-1, 0, Rgba8{0, 0, 0, 0});
  EXPECT_EQ(CountColour(image, Rgba8{1, 2, 3, 4}), 11);
}

TEST(RenderImage, BlendIsSourceOverWithStraightAlpha) {
  RgbaImage image(1, 1, Rgba8{0, 0, 255, 255});
  image.Blend(0, 0, Rgba{1.0, 0.0, 0.0, 0.25});
  // 0.25 red over opaque blue: (64, 0, 191, 255) after rounding.
  EXPECT_EQ(image.At(0, 0), (Rgba8{64, 0, 191, 255}));
  image.Blend(0, 0, Rgba{0.0, 1.0, 0.0, 1.0});
  EXPECT_EQ(image.At(0, 0), (Rgba8{0, 255, 0, 255}));
}

TEST(RenderImage, DownsampleAveragesBlocks) {
  RgbaImage image(4, 2, Rgba8{0, 0, 0, 255});
  image.Set(0, 0, Rgba8{255, 255, 255, 255});  // one of four white in the left block
  image.Set(2, 0, Rgba8{200, 0, 0, 255});
  image.Set(3, 0, Rgba8{200, 0, 0, 255});
  image.Set(2, 1, Rgba8{200, 0, 0, 255});
  image.Set(3, 1, Rgba8{200, 0, 0, 255});
  const RgbaImage small = Downsample(image, 2);
  ASSERT_EQ(small.width, 2);
  ASSERT_EQ(small.height, 1);
  EXPECT_EQ(small.At(0, 0), (Rgba8{64, 64, 64, 255}));  // 255 / 4 = 63.75
  EXPECT_EQ(small.At(1, 0), (Rgba8{200, 0, 0, 255}));
  EXPECT_THROW(Downsample(image, 3), std::invalid_argument);
}

}  // namespace
}  // namespace spine
