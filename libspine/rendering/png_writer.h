#pragma once
// PNG encoding and writing (libpng), deterministic: 8-bit RGBA, no
// ancillary chunks (no time stamp, text, gamma or physical size), zlib level
// 6 and the Paeth filter on every row. The same image gives the same bytes
// with the same zlib build.

#include <string>

#include "rendering/image.h"

namespace spine {

/// The PNG file of `image`, as bytes. @throws std::invalid_argument for an
/// empty image or a pixel buffer of the wrong size; std::runtime_error if
/// libpng fails.
std::string EncodePng(const RgbaImage& image);

/// Writes EncodePng(image) to `path` whole or not at all: into a hidden
/// temporary file in the same folder, renamed onto `path` when complete.
/// @throws InputError (file `path`) if the file cannot be written.
void WritePng(const RgbaImage& image, const std::string& path);

}  // namespace spine
