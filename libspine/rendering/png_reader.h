#pragma once
// PNG decoding (libpng), for checking written images.

#include <string>

#include "rendering/image.h"

namespace spine {

/// Decodes PNG `bytes` of any colour type to 8-bit RGBA. `source` names the
/// data in errors. @throws InputError (file `source`) if it is not a valid PNG.
RgbaImage DecodePng(const std::string& bytes, const std::string& source = "PNG data");

/// Reads and decodes the PNG file `path`. @throws InputError naming `path`.
RgbaImage ReadPng(const std::string& path);

}  // namespace spine
