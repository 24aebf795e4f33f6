// The picture aids drawn over a rendered image: a colour bar (the colormap over the transfer
// range, labelled with the range and the transfer expression) and a 4-D axes gizmo (the images
// of the unit axes x y z w under the view, labelled, in a corner). Text is set with FreeType in
// DejaVu Sans (Debian's fonts-dejavu-core) from a fixed path.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/io/image_io.h"
#include "core/shade/colormap.h"
#include "core/util/error.h"
#include "core/view/view.h"

namespace surf4 {

// The font the aids are drawn with, unless SURF4_FONT names another TrueType file.
inline constexpr const char* kOverlayFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

// No font file (or FreeType cannot read it): a usage error naming the file and the package.
class OverlayFontError : public Error {
 public:
  explicit OverlayFontError(const std::string& what) : Error(ErrorCategory::Usage, what) {}
};

struct OverlayRequest {
  bool colorbar = false, axes = false;
  const shade::Colormap* colormap = nullptr;  // the colour bar's
  double lo = 0, hi = 1;                      // the transfer range
  std::string transfer;                       // the colour bar's label
};

// A rectangle in image pixels, x from the left and y from the top (as files and viewers count).
struct OverlayBox {
  int x = 0, y = 0, width = 0, height = 0;
};

// The path of the font (SURF4_FONT or kOverlayFont). Throws OverlayFontError when it is not a
// readable file.
std::string overlay_font_path();

// Draws what `request` asks for into `image` (either format) at the size of the image and
// returns the rectangles drawn in; every pixel outside them is left as it was. The colour bar
// sits at the right edge, the gizmo at the bottom-left corner. Throws OverlayFontError.
std::vector<OverlayBox> draw_overlays(Image& image, const OverlayRequest& request, const View& view);

}  // namespace surf4
