// The picture aids (pipeline/overlay.h): they draw only inside the rectangles they report, the
// colour bar shows the colormap from lo (bottom) to hi (top), the gizmo follows the view, and
// a missing font is a usage error naming the file and the package.
#include <gtest/gtest.h>

#include <cstdlib>

#include "core/shade/colormap.h"
#include "core/view/view.h"
#include "pipeline/overlay.h"

namespace {

using surf4::Image;

Image grey(int w, int h, Image::Format f) {
  Image im = Image::make(w, h, f);
  for (std::size_t i = 0; i < im.rgba8.size(); ++i) im.rgba8[i] = 77;
  for (float& v : im.rgbaf) v = 0.3f;
  return im;
}

bool inside(const std::vector<surf4::OverlayBox>& boxes, int x, int y_top) {
  for (const auto& b : boxes)
    if (x >= b.x && x < b.x + b.width && y_top >= b.y && y_top < b.y + b.height) return true;
  return false;
}

surf4::OverlayRequest both() {
  surf4::OverlayRequest r;
  r.colorbar = r.axes = true;
  r.colormap = surf4::shade::find_colormap("viridis");
  r.lo = -1.5, r.hi = 2.5;
  r.transfer = "sqrt(x^2 + y^2)";
  return r;
}

TEST(Overlay, DrawsOnlyInsideItsRectangles) {
  for (const Image::Format f : {Image::Format::RGBA8, Image::Format::RGBAF32})
    for (const auto& [w, h] : {std::pair{320, 240}, std::pair{64, 64}, std::pair{200, 500}}) {
      const Image before = grey(w, h, f);
      Image after = before;
      const std::vector<surf4::OverlayBox> boxes = surf4::draw_overlays(after, both(), surf4::View{});
      ASSERT_EQ(boxes.size(), 2u);
      EXPECT_EQ(after.width, w);
      EXPECT_EQ(after.height, h);
      std::size_t changed = 0, outside = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          for (int c = 0; c < 4; ++c) {
            const bool diff = after.channel(x, y, c) != before.channel(x, y, c);
            changed += diff;
            outside += diff && !inside(boxes, x, h - 1 - y);
          }
      EXPECT_GT(changed, 100u) << w << "x" << h;
      EXPECT_EQ(outside, 0u) << w << "x" << h;
      for (const auto& b : boxes) {
        EXPECT_GE(b.x, 0);
        EXPECT_GE(b.y, 0);
        EXPECT_LE(b.x + b.width, w);
        EXPECT_LE(b.y + b.height, h);
      }
    }
}

TEST(Overlay, TheBarRunsFromLoAtTheBottomToHiAtTheTop) {
  Image im = grey(400, 400, Image::Format::RGBAF32);
  surf4::OverlayRequest r = both();
  r.axes = false;
  const auto boxes = surf4::draw_overlays(im, r, surf4::View{});
  ASSERT_EQ(boxes.size(), 1u);
  // Find a column of the box whose colours are the colormap's ends, top and bottom.
  const auto& table = r.colormap->table;
  const auto& b = boxes[0];
  bool found = false;
  for (int x = b.x; x < b.x + b.width && !found; ++x) {
    int top = -1, bottom = -1;
    for (int y = b.y; y < b.y + b.height; ++y) {
      const int row = 399 - y;
      const bool is_hi = std::abs(im.channel(x, row, 0) - table[255].x) < 1e-6 && std::abs(im.channel(x, row, 1) - table[255].y) < 1e-6 &&
                         std::abs(im.channel(x, row, 2) - table[255].z) < 1e-6;
      const bool is_lo = std::abs(im.channel(x, row, 0) - table[0].x) < 1e-6 && std::abs(im.channel(x, row, 1) - table[0].y) < 1e-6 &&
                         std::abs(im.channel(x, row, 2) - table[0].z) < 1e-6;
      if (is_hi && top < 0) top = y;
      if (is_lo) bottom = y;
    }
    found = top >= 0 && bottom > top + 100;
  }
  EXPECT_TRUE(found);
}

TEST(Overlay, TheGizmoFollowsTheView) {
  surf4::OverlayRequest r = both();
  r.colorbar = false;
  Image a = grey(300, 300, Image::Format::RGBA8), b = a;
  surf4::draw_overlays(a, r, surf4::View{});
  surf4::View turned;
  turned.rotation = surf4::view_rotation({0, 60, 30, 0, 45, 0});
  surf4::draw_overlays(b, r, turned);
  EXPECT_NE(a.rgba8, b.rgba8);
}

TEST(Overlay, AMissingFontIsAUsageErrorNamingIt) {
  ::setenv("SURF4_FONT", "/nonexistent/font.ttf", 1);
  Image im = grey(100, 100, Image::Format::RGBA8);
  try {
    surf4::draw_overlays(im, both(), surf4::View{});
    ADD_FAILURE() << "no error";
  } catch (const surf4::OverlayFontError& e) {
    EXPECT_EQ(e.category(), surf4::ErrorCategory::Usage);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/font.ttf"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fonts-dejavu-core"), std::string::npos) << e.what();
  }
  ::unsetenv("SURF4_FONT");
  // Nothing asked: no font needed, nothing drawn.
  ::setenv("SURF4_FONT", "/nonexistent/font.ttf", 1);
  EXPECT_TRUE(surf4::draw_overlays(im, surf4::OverlayRequest{}, surf4::View{}).empty());
  ::unsetenv("SURF4_FONT");
}

}  // namespace
