// `surf4 view`'s window: a Scene on screen, turned in 4-D by the mouse and keys, with a panel
// of its options (docs/DESIGN.md §5-§7). The window's state is the Scene itself, so a
// screenshot is `surf4 render` of the scene it writes beside it.
#pragma once

#include <functional>
#include <string>

#include "core/geom/point_set.h"
#include "core/io/image_io.h"
#include "core/render/renderer.h"
#include "core/scene/scene.h"
#include "pipeline/scene_render.h"

namespace surf4::viewer {

// What the program supplies: the same sampling, surface and output writing that `surf4 render`
// uses (so that the viewer's images are render's, and its errors are the program's).
struct ViewerHooks {
  std::function<PointSet(const Scene&, const std::function<void(double, const char*)>&)> points;
  std::function<SceneSurface(const Scene&)> surface;
  // Writes the image and its scene file together (both or neither).
  std::function<void(const Image&, const std::string& image_path, const Scene&, const std::string& scene_path)> write;
};

// How the splatter's frame reaches the window's texture: a pixel buffer orphaned and mapped
// each frame, or a persistent mapping (OpenGL 4.4 or ARB_buffer_storage; without it, the pixel
// buffer). bench/RESULTS.md ("surf4 view: interaction latency, the upload") has the
// measurement behind the default.
enum class FrameUpload { PixelBuffer, Persistent };

struct ViewerOptions {
  bool spin = false;   // turn along the kaleidoscope path
  bool stats = false;  // one JSON object on stdout at exit
  bool hide_panel = false;  // start with the panel hidden (Tab shows it)
  double spin_seconds = 12.0;  // one period of the spin
  int quit_after_frames = 0;   // > 0: quit after this many drawn frames (benchmarks)
  std::string script;  // a file of timed actions replayed as input (tests, demos)
  GlContextKind gl_context = GlContextKind::OSMesa;
  FrameUpload upload = FrameUpload::Persistent;
};

// Whether this surf4 was built with the window libraries (GLFW and Dear ImGui).
bool viewer_available();

// Opens the window and runs until it is closed. Throws UsageError without a display, or when
// the viewer was not built.
void run_viewer(const Scene& scene, const ViewerOptions& options, const ViewerHooks& hooks);

}  // namespace surf4::viewer
