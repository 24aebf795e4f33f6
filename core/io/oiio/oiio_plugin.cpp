// The module libsurf4_oiio.so: every use of OpenImageIO in surf4 (image files, contact
// sheets, animated-GIF reading, image comparison), behind the table of core/io/oiio_module.h.
// The flip between GL's bottom-left origin and the files' top-left one happens here and only
// here, through a negative row stride.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <cstdio>
#include <memory>

#include "core/io/oiio_module.h"

namespace surf4 {
namespace {

bool can_write(const std::string& path) { return static_cast<bool>(OIIO::ImageOutput::create(path)); }

// TIFF keeps no named text fields of its own, so there the parameters follow the command line
// in ImageDescription, each after a line "--- surf4:<name> ---" (read_image splits them off).
constexpr const char* kParameterMark = "\n--- surf4:";
constexpr const char* kParameterMarkEnd = " ---\n";

std::string description_with_parameters(const ImageMetadata& meta) {
  std::string d = meta.command_line;
  for (const auto& [name, value] : meta.parameters) d += kParameterMark + name + kParameterMarkEnd + value;
  return d;
}

// The inverse: the command line, and the parameters into `meta`.
void split_description(const std::string& d, ImageMetadata& meta) {
  std::size_t at = d.find(kParameterMark);
  meta.command_line = d.substr(0, at);
  while (at != std::string::npos) {
    const std::size_t name_at = at + std::char_traits<char>::length(kParameterMark);
    const std::size_t end = d.find(kParameterMarkEnd, name_at);
    if (end == std::string::npos) break;
    const std::size_t value_at = end + std::char_traits<char>::length(kParameterMarkEnd);
    const std::size_t next = d.find(kParameterMark, value_at);
    meta.parameters.emplace_back(d.substr(name_at, end - name_at),
                                 d.substr(value_at, next == std::string::npos ? std::string::npos : next - value_at));
    at = next;
  }
}

// EXR files hold linear light (what OpenEXR readers assume): the sRGB-encoded colours every
// other file holds, decoded, so a viewer's display transform shows the PNG's picture. Images
// in memory stay display-encoded; read_image encodes an EXR's values again.
// In double, so that a round trip returns the float it started from but for the last bit.
float srgb_to_linear(float v) {
  const double d = v;
  return static_cast<float>(d <= 0.04045 ? d / 12.92 : std::pow((d + 0.055) / 1.055, 2.4));
}
float linear_to_srgb(float v) {
  const double d = v;
  return static_cast<float>(d <= 0.0031308 ? d * 12.92 : 1.055 * std::pow(d, 1.0 / 2.4) - 0.055);
}
bool is_exr(const std::string& format_name) { return format_name == "openexr"; }

// Encoded into memory through an IOProxy: OpenImageIO's PNG writer does not report a failed
// write (a full disk gave a truncated file and success), so the bytes are written, and every
// write checked, by AtomicFile (core/os/atomic_file.h) instead.
std::vector<uint8_t> encode_image(const Image& image, const std::string& path, Image::Format file_format,
                                  const ImageMetadata& meta) {
  if (image.width <= 0 || image.height <= 0)
    throw ImageFileError("cannot write image '" + path + "': it is empty");
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw ImageFileError("cannot write image '" + path + "': " + OIIO::geterror());
  if (!out->supports("ioproxy"))
    throw ImageFileError("cannot write image '" + path + "': this OpenImageIO's " + out->format_name() +
                         " writer cannot encode into memory");

  OIIO::ImageSpec spec(image.width, image.height, 4,
                       file_format == Image::Format::RGBA8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT);
  spec.attribute("Software", "surf4 0.1.0");
  // Our RGBA is straight (unassociated) alpha: without this OIIO would un-premultiply PNGs.
  spec.attribute("oiio:UnassociatedAlpha", 1);
  const std::string format_name = out->format_name();
  if (format_name == "tiff") {
    if (!meta.command_line.empty() || !meta.parameters.empty())
      spec.attribute("ImageDescription", description_with_parameters(meta));
  } else {
    if (!meta.command_line.empty()) spec.attribute("ImageDescription", meta.command_line);
    for (const auto& [name, value] : meta.parameters) spec.attribute("surf4:" + name, value);
  }
  std::vector<float> linear;
  const bool exr = is_exr(format_name) && image.format == Image::Format::RGBAF32;
  if (exr) {
    // Linear Rec.709 primaries, D65 white (sRGB's), said in the file.
    spec.attribute("oiio:ColorSpace", "lin_srgb");
    const float chromaticities[8] = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
    spec.attribute("chromaticities", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8), chromaticities);
    linear = image.rgbaf;
    for (std::size_t i = 0; i < linear.size(); ++i)
      if (i % 4 != 3) linear[i] = srgb_to_linear(linear[i]);
  }

  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  const bool is8 = image.format == Image::Format::RGBA8;
  const OIIO::TypeDesc src_type = is8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT;
  const std::size_t pixel_bytes = is8 ? 4 : 16;
  const OIIO::stride_t row_bytes = static_cast<OIIO::stride_t>(pixel_bytes) * image.width;
  const uint8_t* base = is8 ? image.rgba8.data()
                             : reinterpret_cast<const uint8_t*>(exr ? linear.data() : image.rgbaf.data());
  // Top file row = our last row: start there and walk rows backwards.
  const uint8_t* top = base + row_bytes * (image.height - 1);
  // The name only tells the writer the format: with a proxy it opens no file.
  const bool ok = out->set_ioproxy(&proxy) && out->open(path, spec) &&
                  out->write_image(src_type, top, static_cast<OIIO::stride_t>(pixel_bytes), -row_bytes) && out->close();
  if (!ok || bytes.empty()) {
    const std::string why = out->geterror();
    throw ImageFileError("cannot encode image '" + path + "': " + (why.empty() ? "no data" : why));
  }
  out.reset();
  return bytes;
}

Image read_image(const std::string& path, ImageMetadata* meta) {
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // keep straight alpha as stored
  auto in = OIIO::ImageInput::open(path, &config);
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
  if (!is8 && is_exr(in->format_name()))
    for (std::size_t i = 0; i < f.size(); ++i)
      if (const std::size_t c = i % static_cast<std::size_t>(nc); nc >= 3 ? c < 3 : c == 0) f[i] = linear_to_srgb(f[i]);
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
    meta->parameters.clear();
    split_description(spec.get_string_attribute("ImageDescription"), *meta);
    for (const OIIO::ParamValue& p : spec.extra_attribs) {
      const std::string name = p.name().string();
      if (name.rfind("surf4:", 0) == 0 && p.type() == OIIO::TypeDesc::STRING)
        meta->parameters.emplace_back(name.substr(6), p.get_string());
    }
  }
  return im;
}

namespace {

// An ImageBuf in file orientation (top row first), RGBA float.
OIIO::ImageBuf to_imagebuf(const Image& im) {
  OIIO::ImageBuf buf(OIIO::ImageSpec(im.width, im.height, 4, OIIO::TypeDesc::FLOAT));
  std::vector<float> row(4 * static_cast<std::size_t>(im.width));
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x)
      for (int c = 0; c < 4; ++c) row[4 * x + c] = im.channel(x, im.height - 1 - y, c);
    buf.set_pixels(OIIO::ROI(0, im.width, y, y + 1, 0, 1, 0, 4), OIIO::TypeDesc::FLOAT, row.data());
  }
  return buf;
}

}  // namespace

Image contact_sheet(const std::vector<const Image*>& images, const std::vector<std::string>& captions,
                    int columns, int tile, const float background[4]) {
  const int n = static_cast<int>(images.size());
  const int cols = std::max(1, std::min(columns, n));
  const int rows = (n + cols - 1) / cols;
  const int caption_h = std::max(16, tile / 10), gap = std::max(4, tile / 40);
  const int cell_w = tile + gap, cell_h = tile + caption_h + gap;
  const int W = cols * cell_w + gap, H = rows * cell_h + gap;
  OIIO::ImageBuf sheet(OIIO::ImageSpec(W, H, 4, OIIO::TypeDesc::FLOAT));
  OIIO::ImageBufAlgo::fill(sheet, {background[0], background[1], background[2], background[3]});
  bool warned = false;
  for (int i = 0; i < n; ++i) {
    const int x0 = gap + (i % cols) * cell_w, y0 = gap + (i / cols) * cell_h;
    const Image& im = *images[i];
    const double s = static_cast<double>(tile) / std::max(im.width, im.height);
    const int w = std::max(1, static_cast<int>(im.width * s + 0.5)), h = std::max(1, static_cast<int>(im.height * s + 0.5));  // NOLINT(bugprone-incorrect-roundings): round half up of a positive tile size; lround would change contact sheets
    OIIO::ImageBuf scaled;
    OIIO::ImageBufAlgo::resize(scaled, to_imagebuf(im), "", 0.0f, OIIO::ROI(0, w, 0, h, 0, 1, 0, 4));
    OIIO::ImageBufAlgo::paste(sheet, x0 + (tile - w) / 2, y0 + (tile - h) / 2, 0, 0, scaled);
    if (i < static_cast<int>(captions.size()) && !captions[i].empty()) {
      const float white[4] = {0.92f, 0.92f, 0.92f, 1.0f};
      if (!OIIO::ImageBufAlgo::render_text(sheet, x0 + 4, y0 + tile + caption_h * 3 / 4, captions[i], caption_h * 2 / 3,
                                           "DejaVuSans", white) &&
          !warned) {
        std::fprintf(stderr, "surf4: warning: contact sheet without captions (%s)\n", sheet.geterror().c_str());
        warned = true;
      }
    }
  }
  Image out = Image::make(W, H, Image::Format::RGBA8);
  std::vector<float> px(4 * static_cast<std::size_t>(W) * H);
  sheet.get_pixels(OIIO::ROI(0, W, 0, H, 0, 1, 0, 4), OIIO::TypeDesc::FLOAT, px.data());
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 4; ++c) {
        const float v = std::clamp(px[4 * (static_cast<std::size_t>(H - 1 - y) * W + x) + c], 0.0f, 1.0f);
        out.rgba8[4 * (static_cast<std::size_t>(y) * W + x) + c] = static_cast<uint8_t>(v * 255.0f + 0.5f);  // NOLINT(bugprone-incorrect-roundings): round half up of a non-negative value, as GL does; lround would change images
      }
  return out;
}

std::vector<Image> read_subimages(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw ImageFileError("cannot read '" + path + "': " + OIIO::geterror());
  std::vector<Image> frames;
  for (int s = 0; in->seek_subimage(s, 0); ++s) {
    const OIIO::ImageSpec& spec = in->spec();
    const int nc = spec.nchannels;
    std::vector<uint8_t> px(static_cast<std::size_t>(spec.width) * spec.height * nc);
    if (!in->read_image(s, 0, 0, nc, OIIO::TypeDesc::UINT8, px.data()))
      throw ImageFileError("cannot read '" + path + "': " + in->geterror());
    Image im = Image::make(spec.width, spec.height, Image::Format::RGBA8);
    for (int y = 0; y < spec.height; ++y)
      for (int x = 0; x < spec.width; ++x) {
        const uint8_t* src = &px[(static_cast<std::size_t>(y) * spec.width + x) * nc];
        uint8_t* dst = &im.rgba8[4 * (static_cast<std::size_t>(spec.height - 1 - y) * spec.width + x)];
        for (int c = 0; c < 4; ++c) dst[c] = c < nc ? src[c] : (c == 3 ? 255 : src[0]);
      }
    frames.push_back(std::move(im));
  }
  return frames;
}

// Our Image wrapped (not copied) as an ImageBuf; compare() only reads it.
OIIO::ImageBuf wrap(const Image& im) {
  const bool u8 = im.format == Image::Format::RGBA8;
  OIIO::ImageSpec spec(im.width, im.height, 4, u8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT);
  void* data = u8 ? static_cast<void*>(const_cast<uint8_t*>(im.rgba8.data()))
                  : static_cast<void*>(const_cast<float*>(im.rgbaf.data()));
  return OIIO::ImageBuf(spec, data);
}

// Colour channels only. One call gives both counts: nwarn counts the pixels with some channel
// over the warning threshold, nfail those over the failure threshold. Its `error` flag only
// says that nfail > 0; a real failure shows as an error on an ImageBuf.
RgbComparison compare_rgb(const Image& a, const Image& b, float fail, float warn) {
  const OIIO::ImageBuf A = wrap(a), B = wrap(b);
  OIIO::ROI rgb = A.roi();
  rgb.chbegin = 0, rgb.chend = 3;
  const OIIO::ImageBufAlgo::CompareResults r = OIIO::ImageBufAlgo::compare(A, B, fail, warn, rgb);
  if (A.has_error() || B.has_error()) throw std::runtime_error("OpenImageIO compare failed: " + A.geterror() + B.geterror());
  RgbComparison c;
  c.mean_error = r.meanerror;
  c.max_error = r.maxerror;
  c.rms_error = r.rms_error;
  c.psnr = r.PSNR;
  c.over_warn = static_cast<std::size_t>(r.nwarn);
  c.over_fail = static_cast<std::size_t>(r.nfail);
  return c;
}

const OiioModule kModule = [] {
  OiioModule m;
  m.abi = kOiioModuleAbi;
  m.can_write = can_write;
  m.encode_image = encode_image;
  m.read_image = read_image;
  m.contact_sheet = contact_sheet;
  m.read_subimages = read_subimages;
  m.compare_rgb = compare_rgb;
  return m;
}();

}  // namespace
}  // namespace surf4

extern "C" __attribute__((visibility("default"))) const surf4::OiioModule* surf4_oiio_module() { return &surf4::kModule; }
