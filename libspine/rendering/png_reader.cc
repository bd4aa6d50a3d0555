#include "rendering/png_reader.h"

#include <png.h>

#include <cstring>

#include "core/error.h"
#include "core/input_file.h"

namespace spine {

RgbaImage DecodePng(const std::string& bytes, const std::string& source) {
  png_image png;
  std::memset(&png, 0, sizeof(png));
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, bytes.data(), bytes.size())) {
    throw InputError(source, "", std::string("not a valid PNG: ") + png.message);
  }
  png.format = PNG_FORMAT_RGBA;
  RgbaImage image(static_cast<int>(png.width), static_cast<int>(png.height), Rgba8{});
  if (!png_image_finish_read(&png, nullptr, image.pixels.data(), 0, nullptr)) {
    const std::string message = png.message;
    png_image_free(&png);
    throw InputError(source, "", "cannot decode PNG: " + message);
  }
  return image;
}

RgbaImage ReadPng(const std::string& path) {
  return DecodePng(ReadInputFile(path, kMaxImageFileBytes), path);
}

}  // namespace spine
