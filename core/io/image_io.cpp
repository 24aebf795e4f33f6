// OpenImageIO-backed image files. The flip between GL's bottom-left origin and the files'
// top-left one happens here and only here, through a negative row stride.
#include "core/io/image_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace surf4 {
namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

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

Image::Format file_format_for(const std::string& path) {
  const std::string ext = lower_extension(path);
  Image::Format format;
  if (ext == ".png" || ext == ".tif" || ext == ".tiff")
    format = Image::Format::RGBA8;
  else if (ext == ".exr")
    format = Image::Format::RGBAF32;
  else
    throw ImageFileError("cannot write image '" + path + "': unsupported extension '" + ext +
                         "' (use .png, .exr or .tif)");
  if (!OIIO::ImageOutput::create(path))
    throw ImageFileError("cannot write image '" + path + "': this OpenImageIO has no writer for '" +
                         ext + "'");
  return format;
}

void write_image(const Image& image, const std::string& path, const ImageMetadata& meta) {
  const Image::Format file_format = file_format_for(path);
  if (image.width <= 0 || image.height <= 0)
    throw ImageFileError("cannot write image '" + path + "': it is empty");
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw ImageFileError("cannot write image '" + path + "': " + OIIO::geterror());

  OIIO::ImageSpec spec(image.width, image.height, 4,
                       file_format == Image::Format::RGBA8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT);
  spec.attribute("Software", "surf4 0.1.0");
  if (!meta.command_line.empty()) spec.attribute("ImageDescription", meta.command_line);
  for (const auto& [name, value] : meta.parameters) spec.attribute("surf4:" + name, value);

  // Same directory, so the rename is atomic; the writer was chosen by the real extension.
  const std::string tmp = path + ".tmp";
  const bool is8 = image.format == Image::Format::RGBA8;
  const OIIO::TypeDesc src_type = is8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT;
  const std::size_t pixel_bytes = is8 ? 4 : 16;
  const OIIO::stride_t row_bytes = static_cast<OIIO::stride_t>(pixel_bytes) * image.width;
  const uint8_t* base = is8 ? image.rgba8.data() : reinterpret_cast<const uint8_t*>(image.rgbaf.data());
  // Top file row = our last row: start there and walk rows backwards.
  const uint8_t* top = base + row_bytes * (image.height - 1);
  bool ok = out->open(tmp, spec) &&
            out->write_image(src_type, top, static_cast<OIIO::stride_t>(pixel_bytes), -row_bytes) &&
            out->close();
  if (!ok) {
    const std::string why = out->geterror();
    out.reset();
    std::remove(tmp.c_str());
    throw ImageFileError("cannot write image '" + path + "': " + why);
  }
  out.reset();
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw ImageFileError("cannot write image '" + path + "': " + ec.message());
  }
}

Image read_image(const std::string& path, ImageMetadata* meta) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw ImageFileError("cannot read image '" + path + "': " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  const int w = spec.width, h = spec.height, nc = spec.nchannels;
  if (w <= 0 || h <= 0 || nc < 1 || nc > 4)
    throw ImageFileError("cannot read image '" + path + "': unsupported size or channel count");
  const bool is8 = spec.format == OIIO::TypeDesc::UINT8;
  Image im = Image::make(w, h, is8 ? Image::Format::RGBA8 : Image::Format::RGBAF32);
  // Read as stored channels, then expand to RGBA.
  std::vector<float> f;
  std::vector<uint8_t> b;
  bool ok;
  if (is8) {
    b.resize(static_cast<std::size_t>(w) * h * nc);
    ok = in->read_image(0, 0, 0, nc, OIIO::TypeDesc::UINT8, b.data());
  } else {
    f.resize(static_cast<std::size_t>(w) * h * nc);
    ok = in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, f.data());
  }
  if (!ok) throw ImageFileError("cannot read image '" + path + "': " + in->geterror());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t src = (static_cast<std::size_t>(h - 1 - y) * w + x) * nc;
      const std::size_t dst = (static_cast<std::size_t>(y) * w + x) * 4;
      for (int c = 0; c < 4; ++c) {
        const int sc = nc >= 3 ? c : (c < 3 ? 0 : 1);  // gray -> rgb, gray+alpha
        const bool have = c < 3 ? true : (nc == 4 || nc == 2);
        if (is8)
          im.rgba8[dst + c] = have ? b[src + (nc >= 3 ? c : sc)] : 255;
        else
          im.rgbaf[dst + c] = have ? f[src + (nc >= 3 ? c : sc)] : 1.0f;
      }
    }
  if (meta) {
    meta->command_line = spec.get_string_attribute("ImageDescription");
    meta->parameters.clear();
    for (const OIIO::ParamValue& p : spec.extra_attribs) {
      const std::string name = p.name().string();
      if (name.rfind("surf4:", 0) == 0 && p.type() == OIIO::TypeDesc::STRING)
        meta->parameters.emplace_back(name.substr(6), p.get_string());
    }
  }
  return im;
}

}  // namespace surf4
