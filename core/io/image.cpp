// Image: construction and channel access (no file formats; those are in image_io.cpp).
#include "core/io/image_io.h"

namespace surf4 {

Image Image::make(int width, int height, Format format) {
  Image im;
  im.width = width;
  im.height = height;
  im.format = format;
  const std::size_t n = 4 * im.pixels();
  if (format == Format::RGBA8)
    im.rgba8.assign(n, 0);
  else
    im.rgbaf.assign(n, 0.0f);
  return im;
}

float Image::channel(int x, int y, int c) const {
  const std::size_t i = 4 * (static_cast<std::size_t>(y) * width + x) + c;
  return format == Format::RGBA8 ? rgba8[i] / 255.0f : rgbaf[i];
}

}  // namespace surf4
