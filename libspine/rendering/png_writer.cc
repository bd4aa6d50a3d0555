#include "rendering/png_writer.h"

#include <png.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/error.h"

namespace spine {
namespace {

// Fixed encoder settings: part of the determinism guarantee.
constexpr int kZlibLevel = 6;
constexpr int kRowFilter = PNG_FILTER_PAETH;
constexpr size_t kErrorSize = 256;

void OnError(png_structp png, png_const_charp message) {
  char* buffer = static_cast<char*>(png_get_error_ptr(png));
  std::snprintf(buffer, kErrorSize, "%s", message);
  png_longjmp(png, 1);
}
void OnWarning(png_structp, png_const_charp) {}

void OnWrite(png_structp png, png_bytep data, png_size_t length) {
  static_cast<std::string*>(png_get_io_ptr(png))
      ->append(reinterpret_cast<const char*>(data), length);
}
void OnFlush(png_structp) {}

// Only plain C data lives across setjmp here (libpng's error model).
bool Encode(const RgbaImage& image, std::string* out, char* error) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, error, OnError, OnWarning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, out, OnWrite, OnFlush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, kZlibLevel);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, kRowFilter);
  png_write_info(png, info);
  const size_t stride = static_cast<size_t>(image.width) * 4;
  for (int y = 0; y < image.height; ++y) {
    png_write_row(png,
                  const_cast<png_bytep>(image.pixels.data() + stride * static_cast<size_t>(y)));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

std::string EncodePng(const RgbaImage& image) {
  if (image.width <= 0 || image.height <= 0) throw std::invalid_argument("EncodePng: empty image");
  if (image.pixels.size() !=
      static_cast<size_t>(image.width) * static_cast<size_t>(image.height) * 4) {
    throw std::invalid_argument("EncodePng: pixel buffer does not match the image size");
  }
  std::string out;
  char error[kErrorSize] = "out of memory";
  if (!Encode(image, &out, error))
    throw std::runtime_error(std::string("EncodePng: libpng: ") + error);
  return out;
}

void WritePng(const RgbaImage& image, const std::string& path) {
  WriteFileAtomically(path, EncodePng(image));
}

}  // namespace spine
