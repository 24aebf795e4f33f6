// Image files by extension (PNG, EXR, TIFF). PNG files are encoded here (core/io/detail/
// png_encoder.h); OpenImageIO encodes the others and decodes all, in the module that
// core/io/oiio_module.h loads on first use; this file decides formats and names, and
// AtomicFile writes the bytes.
#include "core/io/image_io.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/io/detail/png_encoder.h"
#include "core/io/oiio_module.h"

namespace surf4 {
namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// The pixel format a name asks for; ImageFileError for an extension surf4 does not write.
Image::Format format_by_extension(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".png" || ext == ".tif" || ext == ".tiff") return Image::Format::RGBA8;
  if (ext == ".exr") return Image::Format::RGBAF32;
  throw ImageFileError("cannot write image '" + path + "': unsupported extension '" + ext +
                       "' (use .png, .exr or .tif)");
}

bool is_png(const std::string& path) { return lower_extension(path) == ".png"; }

std::vector<uint8_t> encode(const Image& image, const std::string& path, Image::Format file_format,
                            const ImageMetadata& meta) {
  if (is_png(path)) return detail::encode_png(image, path, meta);
  return oiio_module().encode_image(image, path, file_format, meta);
}

}  // namespace

Image::Format prepare_image_output(const std::string& path) {
  const Image::Format format = format_by_extension(path);
  if (!is_png(path)) preload_oiio_module();
  return format;
}

Image::Format file_format_for(const std::string& path) {
  const Image::Format format = format_by_extension(path);
  if (!is_png(path) && !oiio_module().can_write(path))
    throw ImageFileError("cannot write image '" + path + "': this OpenImageIO has no writer for '" +
                         lower_extension(path) + "'");
  return format;
}

void write_image(const Image& image, AtomicFile& out, const ImageMetadata& meta) {
  const Image::Format file_format = file_format_for(out.path());
  const std::vector<uint8_t> bytes = encode(image, out.path(), file_format, meta);
  out.write(bytes.data(), bytes.size());
}

void write_image(const Image& image, const std::string& path, const ImageMetadata& meta) {
  const Image::Format file_format = file_format_for(path);
  // Encoded before the temporary exists: an encoding error leaves no file to remove.
  const std::vector<uint8_t> bytes = encode(image, path, file_format, meta);
  AtomicFile out(path);
  out.write(bytes.data(), bytes.size());
  out.commit();
}

Image read_image(const std::string& path, ImageMetadata* meta) { return oiio_module().read_image(path, meta); }

Image contact_sheet(const std::vector<const Image*>& images, const std::vector<std::string>& captions,
                    int columns, int tile, const float background[4]) {
  return oiio_module().contact_sheet(images, captions, columns, tile, background);
}

}  // namespace surf4
