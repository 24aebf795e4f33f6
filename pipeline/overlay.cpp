// draw_overlays: a small canvas over the Image (top-left pixel coordinates, alpha blending into
// either pixel format), lines, filled rectangles and FreeType text on it.
#include "pipeline/overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>

#include "pipeline/detail/freetype_api.h"

namespace surf4 {
namespace {

using Rgb = std::array<float, 3>;

// Pixels of `image` addressed from the top-left, clipped to `box`.
class Canvas {
 public:
  Canvas(Image& image, const OverlayBox& box) : image_(image), box_(box) {}
  void blend(int x, int y, const Rgb& c, float alpha) {
    if (x < box_.x || y < box_.y || x >= box_.x + box_.width || y >= box_.y + box_.height || alpha <= 0) return;
    const std::size_t i = 4 * (static_cast<std::size_t>(image_.height - 1 - y) * static_cast<std::size_t>(image_.width) +
                               static_cast<std::size_t>(x));
    alpha = std::min(alpha, 1.0f);
    for (int k = 0; k < 4; ++k) {
      const float to = k < 3 ? c[static_cast<std::size_t>(k)] : 1.0f;
      if (image_.format == Image::Format::RGBA8) {
        const float v = image_.rgba8[i + k] / 255.0f;
        image_.rgba8[i + k] = static_cast<uint8_t>(std::lround(std::clamp(v + (to - v) * alpha, 0.0f, 1.0f) * 255.0f));
      } else {
        float& v = image_.rgbaf[i + k];
        v += (to - v) * alpha;
      }
    }
  }
  void fill(int x0, int y0, int x1, int y1, const Rgb& c, float alpha) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) blend(x, y, c, alpha);
  }
  // A line of width ~w px, antialiased by distance to the segment.
  void line(double ax, double ay, double bx, double by, double w, const Rgb& c) {
    const int x0 = static_cast<int>(std::floor(std::min(ax, bx) - w)), x1 = static_cast<int>(std::ceil(std::max(ax, bx) + w));
    const int y0 = static_cast<int>(std::floor(std::min(ay, by) - w)), y1 = static_cast<int>(std::ceil(std::max(ay, by) + w));
    const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5 - ax, py = y + 0.5 - ay;
        const double t = len2 > 0 ? std::clamp((px * dx + py * dy) / len2, 0.0, 1.0) : 0.0;
        const double d = std::hypot(px - t * dx, py - t * dy);
        blend(x, y, c, static_cast<float>(std::clamp(0.5 * w + 0.5 - d, 0.0, 1.0)));
      }
  }

 private:
  Image& image_;
  OverlayBox box_;
};

// FreeType's functions come from detail::freetype_api(), loaded the first time text is set.
struct FtLibrary {
  const detail::FreetypeApi& ft = detail::freetype_api();
  FT_Library lib = nullptr;
  FT_Face face = nullptr;
  ~FtLibrary() {
    if (face) ft.FT_Done_Face(face);
    if (lib) ft.FT_Done_FreeType(lib);
  }
};

// Text in one font at one pixel size: measured and drawn with its baseline at y.
class TextSetter {
 public:
  TextSetter(const std::string& font, int pixels) {
    if (ft_.ft.FT_Init_FreeType(&ft_.lib) != 0) throw OverlayFontError("FreeType could not start");
    if (ft_.ft.FT_New_Face(ft_.lib, font.c_str(), 0, &ft_.face) != 0)
      throw OverlayFontError("font '" + font + "': FreeType cannot read it as a font (set SURF4_FONT to a TrueType file)");
    ft_.ft.FT_Set_Pixel_Sizes(ft_.face, 0, static_cast<FT_UInt>(pixels));
  }
  int ascent() const { return static_cast<int>(ft_.face->size->metrics.ascender >> 6); }
  int descent() const { return static_cast<int>(-(ft_.face->size->metrics.descender >> 6)); }
  int width(const std::string& text) const {
    int w = 0;
    for (const unsigned char ch : text)
      if (ft_.ft.FT_Load_Char(ft_.face, ch, FT_LOAD_DEFAULT) == 0) w += static_cast<int>(ft_.face->glyph->advance.x >> 6);
    return w;
  }
  void draw(Canvas& canvas, int x, int baseline, const std::string& text, const Rgb& c) const {
    for (const unsigned char ch : text) {
      if (ft_.ft.FT_Load_Char(ft_.face, ch, FT_LOAD_RENDER) != 0) continue;
      const FT_GlyphSlot g = ft_.face->glyph;
      const FT_Bitmap& bm = g->bitmap;
      for (unsigned r = 0; r < bm.rows; ++r)
        for (unsigned col = 0; col < bm.width; ++col) {
          const unsigned char v = bm.buffer[static_cast<std::ptrdiff_t>(r) * bm.pitch + col];
          canvas.blend(x + g->bitmap_left + static_cast<int>(col), baseline - g->bitmap_top + static_cast<int>(r), c, v / 255.0f);
        }
      x += static_cast<int>(g->advance.x >> 6);
    }
  }

 private:
  FtLibrary ft_;
};

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// Printable ASCII only (the font's coverage is not the question; a control character is).
std::string ascii(const std::string& s, std::size_t max) {
  std::string out;
  for (const char c : s)
    if (c >= 32 && c < 127) out += c;
  if (out.size() > max) out = out.substr(0, max - 3) + "...";
  return out;
}

constexpr Rgb kWhite{1, 1, 1}, kPanel{0, 0, 0};
constexpr float kPanelAlpha = 0.55f;

OverlayBox draw_colorbar(Image& image, const OverlayRequest& r, const TextSetter& text, int margin) {
  const int W = image.width, H = image.height;
  const int bar_w = std::max(6, std::min(W, H) / 32), bar_h = std::max(16, H * 2 / 5);
  const std::string label = ascii(r.transfer, 40), top = number(r.hi), bottom = number(r.lo);
  const int line_h = text.ascent() + text.descent();
  const int numbers_w = std::max(text.width(top), text.width(bottom));
  const int pad = std::max(2, margin / 2);
  const int inner_w = std::max(text.width(label), bar_w + pad + numbers_w);
  OverlayBox box;
  box.width = std::min(W, inner_w + 2 * pad);
  box.height = std::min(H, bar_h + 2 * line_h + 3 * pad);
  box.x = std::max(0, W - margin - box.width);
  box.y = std::max(0, (H - box.height) / 2);
  Canvas canvas(image, box);
  canvas.fill(box.x, box.y, box.x + box.width, box.y + box.height, kPanel, kPanelAlpha);
  const int x0 = box.x + box.width - pad - inner_w;
  text.draw(canvas, x0, box.y + pad + text.ascent(), label, kWhite);
  const int bar_top = box.y + 2 * pad + line_h + line_h / 2;
  for (int y = 0; y < bar_h; ++y) {
    const double u = bar_h > 1 ? 1.0 - static_cast<double>(y) / (bar_h - 1) : 0.5;  // hi at the top
    const auto& e = r.colormap->table[static_cast<std::size_t>(std::lround(u * 255))];
    canvas.fill(x0, bar_top + y, x0 + bar_w, bar_top + y + 1, Rgb{e.x, e.y, e.z}, 1.0f);
  }
  const int nx = x0 + bar_w + pad;
  text.draw(canvas, nx, bar_top + text.ascent() / 2, top, kWhite);
  text.draw(canvas, nx, bar_top + bar_h + text.ascent() / 2, bottom, kWhite);
  return box;
}

OverlayBox draw_axes(Image& image, const View& view, const TextSetter& text, int margin) {
  const int W = image.width, H = image.height;
  const int side = std::min({W, H, std::max(48, std::min(W, H) / 5)});
  OverlayBox box{margin, H - margin - side, side, side};
  box.x = std::min(box.x, W - side), box.y = std::max(0, box.y);
  Canvas canvas(image, box);
  canvas.fill(box.x, box.y, box.x + side, box.y + side, kPanel, kPanelAlpha);
  const double cx = box.x + 0.5 * side, cy = box.y + 0.5 * side;
  const double len = 0.5 * side - text.ascent() - 2;
  constexpr Rgb kColours[4] = {{1.0f, 0.35f, 0.3f}, {0.4f, 0.9f, 0.35f}, {0.35f, 0.6f, 1.0f}, {1.0f, 0.85f, 0.25f}};
  constexpr const char* kNames[4] = {"x", "y", "z", "w"};
  const double w = std::max(1.5, side / 60.0);
  // The shorter axis (the more foreshortened) first, so that the longer ones stay on top.
  int order[4] = {0, 1, 2, 3};
  auto screen_len = [&](int i) { return std::hypot(view.rotation[0][i], view.rotation[1][i]); };
  std::sort(order, order + 4, [&](int a, int b) { return screen_len(a) < screen_len(b); });
  for (const int i : order) {
    // The unit axis e_i maps to (m1[i], m2[i]) on the screen (y up there, down here).
    const double ex = view.rotation[0][i], ey = view.rotation[1][i];
    const double tx = cx + len * ex, ty = cy - len * ey;
    canvas.line(cx, cy, tx, ty, w, kColours[i]);
    const double n = std::hypot(ex, ey);
    const double lx = n > 1e-9 ? tx + (text.ascent() * 0.6) * ex / n : cx + 2, ly = n > 1e-9 ? ty - (text.ascent() * 0.6) * ey / n : cy - 2;
    text.draw(canvas, static_cast<int>(std::lround(lx - text.width(kNames[i]) / 2.0)),
              static_cast<int>(std::lround(ly + text.ascent() / 2.0)), kNames[i], kColours[i]);
  }
  return box;
}

}  // namespace

std::string overlay_font_path() {
  const char* env = std::getenv("SURF4_FONT");
  const std::string path = env && *env ? env : kOverlayFont;
  if (!std::ifstream(path, std::ios::binary).good())
    throw OverlayFontError("--colorbar/--axes need the font '" + path + "', which cannot be read (Debian: apt-get install fonts-dejavu-core, or set SURF4_FONT to a TrueType file)");
  return path;
}

std::vector<OverlayBox> draw_overlays(Image& image, const OverlayRequest& request, const View& view) {
  std::vector<OverlayBox> boxes;
  if ((!request.colorbar && !request.axes) || image.width <= 0 || image.height <= 0) return boxes;
  const int short_side = std::min(image.width, image.height);
  const TextSetter text(overlay_font_path(), std::clamp(short_side / 40, 9, 48));
  const int margin = std::max(2, short_side / 50);
  if (request.colorbar && request.colormap) boxes.push_back(draw_colorbar(image, request, text, margin));
  if (request.axes) boxes.push_back(draw_axes(image, view, text, margin));
  return boxes;
}

}  // namespace surf4
