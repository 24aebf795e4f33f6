// `surf4 view` in a build without GLFW or Dear ImGui: a clear message instead of the window.
#include "app/view/viewer.h"

namespace surf4::viewer {

bool viewer_available() { return false; }

void run_viewer(const Scene&, const ViewerOptions&, const ViewerHooks&) {
  throw UsageError(
      "surf4 view: this surf4 was built without the window libraries (GLFW and Dear ImGui: Debian's "
      "libglfw3-dev and libimgui-dev, see scripts/setup); install them and rebuild, or use surf4 render");
}

}  // namespace surf4::viewer
