// SPDX-License-Identifier: MIT
// PNG files through libpng: 8-bit RGB, fixed zlib level and filters, no time or text chunks, so
// the same pixels always give the same bytes.
#pragma once

#include <string>

#include "render/image.h"

namespace bp2d::render {

// Written to path.tmp, every write checked, then renamed over path. Throws OutputError
// ("<path>: <strerror>") when it cannot be written, and leaves neither file then.
void write_png(const std::string& path, const Image& im);

struct PngInfo {
  int width = 0, height = 0, channels = 0, bit_depth = 0;
};
// reads an 8-bit PNG back (grey, grey+alpha, RGB or RGBA become RGB); info gets what the file
// holds. Throws std::runtime_error when the file is not a PNG that libpng reads.
Image read_png(const std::string& path, PngInfo* info = nullptr);

}  // namespace bp2d::render
