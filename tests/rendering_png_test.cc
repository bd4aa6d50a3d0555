// PNG encoding: valid, deterministic, lossless; files written whole or not at all.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/error.h"
#include "rendering/png_reader.h"
#include "rendering/png_writer.h"
#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;

std::uint32_t BigEndian32(const std::string& bytes, size_t at) {
  std::uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

RgbaImage Gradient(int w, int h) {
  RgbaImage image(w, h, Rgba8{});
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      image.Set(
          x, y,
          Rgba8{static_cast<std::uint8_t>(x * 7), static_cast<std::uint8_t>(y * 5),
                static_cast<std::uint8_t>((x * y) & 0xff), static_cast<std::uint8_t>(255 - x)});
    }
  }
  return image;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(RenderPng, SignatureIhdrAndOnlyCriticalChunks) {
  const std::string png = EncodePng(Gradient(37, 23));
  ASSERT_GT(png.size(), 33u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  // First chunk: length 13, "IHDR", width, height, bit depth 8, colour type 6 (RGBA).
  EXPECT_EQ(BigEndian32(png, 8), 13u);
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  EXPECT_EQ(BigEndian32(png, 16), 37u);
  EXPECT_EQ(BigEndian32(png, 20), 23u);
  EXPECT_EQ(static_cast<int>(png[24]), 8);
  EXPECT_EQ(static_cast<int>(png[25]), 6);
  // Walk the chunks: no time stamp or text, nothing that could vary.
  size_t at = 8;
  std::vector<std::string> types;
  while (at + 8 <= png.size()) {
    const std::uint32_t length = BigEndian32(png, at);
    types.push_back(png.substr(at + 4, 4));
    at += 12 + length;
  }
  EXPECT_EQ(at, png.size());
  ASSERT_GE(types.size(), 3u);
  EXPECT_EQ(types.front(), "IHDR");
  EXPECT_EQ(types.back(), "IEND");
  for (size_t i = 1; i + 1 < types.size(); ++i) EXPECT_EQ(types[i], "IDAT");
}

TEST(RenderPng, SameImageSameBytesAndLosslessRoundTrip) {
  const RgbaImage image = Gradient(64, 48);
  const std::string a = EncodePng(image);
  const std::string b = EncodePng(image);
  EXPECT_EQ(a, b);
  const RgbaImage decoded = DecodePng(a);
  EXPECT_EQ(decoded.width, 64);
  EXPECT_EQ(decoded.height, 48);
  EXPECT_EQ(decoded.pixels, image.pixels);
  RgbaImage changed = image;
  changed.Set(10, 10, Rgba8{1, 2, 3, 4});
  EXPECT_NE(EncodePng(changed), a);
}

TEST(RenderPng, RejectsEmptyImagesAndCorruptData) {
  EXPECT_THROW(EncodePng(RgbaImage()), std::invalid_argument);
  EXPECT_THROW(DecodePng("not a png", "x.png"), InputError);
  std::string png = EncodePng(Gradient(8, 8));
  png.resize(png.size() / 2);
  EXPECT_THROW(DecodePng(png, "half.png"), InputError);
}

TEST(RenderPng, WriteReplacesWholeFileAndLeavesNoTemporary) {
  const std::string dir = testing::MakeTempDir("png");
  const std::string path = dir + "/image.png";
  { std::ofstream(path) << "old contents"; }
  WritePng(Gradient(16, 16), path);
  EXPECT_EQ(ReadAll(path), EncodePng(Gradient(16, 16)));
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1);
  EXPECT_EQ(ReadPng(path).pixels, Gradient(16, 16).pixels);
  fs::remove_all(dir);
}

TEST(RenderPng, WriteIntoMissingFolderThrowsInputErrorNamingThePath) {
  const std::string dir = testing::MakeTempDir("png");
  const std::string path = dir + "/missing/image.png";
  try {
    WritePng(Gradient(4, 4), path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
  }
  EXPECT_FALSE(fs::exists(dir + "/missing"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace spine
