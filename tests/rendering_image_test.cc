// RgbaImage, compositing, downsampling and the 2D canvas.
#include <gtest/gtest.h>

#include "rendering/canvas.h"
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

TEST(RenderCanvas, FillRectPaintsPixelsWhoseCentresAreInside) {
  RgbaImage image(20, 20, Rgba8{255, 255, 255, 255});
  FillRect({2.0, 3.0, 7.0, 5.0}, Rgba{0, 0, 0, 1}, &image);  // centres 2.5..6.5 x 3.5..4.5
  EXPECT_EQ(CountColour(image, Rgba8{0, 0, 0, 255}), 5 * 2);
  EXPECT_EQ(image.At(2, 3), (Rgba8{0, 0, 0, 255}));
  EXPECT_EQ(image.At(7, 3), (Rgba8{255, 255, 255, 255}));
}

TEST(RenderCanvas, LinesDiscsAndCrossesCoverTheirArea) {
  RgbaImage image(100, 100, Rgba8{255, 255, 255, 255});
  const Rgba8 black{0, 0, 0, 255};
  DrawLine({10.0, 50.5}, {90.0, 50.5}, 3.0, Rgba{0, 0, 0, 1}, &image);
  // A 3 px wide horizontal line of length 80 with round caps: 3 rows x 81..83 px.
  const int line = CountColour(image, black);
  EXPECT_GE(line, 3 * 80);
  EXPECT_LE(line, 3 * 84);
  RgbaImage disc(100, 100, Rgba8{255, 255, 255, 255});
  FillDisc({50.0, 50.0}, 10.0, Rgba{0, 0, 0, 1}, &disc);
  // Pixel-centre sampling of a disc of area 314 px: within 3 % (a 10 px
  // radius disc's lattice count error is a few pixels along its rim).
  EXPECT_NEAR(CountColour(disc, black), 314.16, 0.03 * 314.16);
  RgbaImage cross(20, 20, Rgba8{255, 255, 255, 255});
  DrawCross({10.0, 10.0}, 4.0, 2.0, Rgba{0, 0, 0, 0.5}, &cross);
  // Translucent: the centre is painted once, like the arms.
  EXPECT_EQ(cross.At(9, 9), cross.At(9, 7));
  EXPECT_EQ(cross.At(9, 9), cross.At(7, 9));
}

}  // namespace
}  // namespace spine
