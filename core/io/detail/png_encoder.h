// PNG files written by surf4 itself (zlib's deflate), without OpenImageIO: loading OpenImageIO
// costs more than a whole one-shot render (docs/DESIGN.md §9). Reading stays OpenImageIO's.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/io/image_io.h"

namespace surf4::detail {

// The bytes of an 8-bit RGBA PNG of `image` (flipped: the file's first row is the image's
// top), with the text chunks OpenImageIO writes for the same metadata (Software, Description
// for the command line, surf4:<name> per parameter), so that read_image() reads them back
// alike. RGBAF32 images are rounded to 8 bits as OpenImageIO rounds them. Throws
// ImageFileError for an empty image or a metadata name PNG cannot hold.
std::vector<uint8_t> encode_png(const Image& image, const std::string& path, const ImageMetadata& meta);

}  // namespace surf4::detail
