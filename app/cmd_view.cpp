// `surf4 view`: the interactive viewer (app/view/): render's every option, in a window that
// turns S in 4-D under the mouse, with a panel of the scene's options.
#include <cstdio>
#include <memory>
#include <string>

#include "app/command.h"
#include "app/output_paths.h"
#include "app/progress.h"
#include "app/scene_render.h"
#include "app/view/viewer.h"

namespace surf4::app {
namespace {

struct ViewArgs {
  RenderOptions options;
  viewer::ViewerOptions viewer;
  std::string upload = "persistent";
};

void run_view(ViewArgs& a) {
  Scene scene = a.options.resolve();
  validate_scene(scene);
  a.viewer.gl_context = a.options.gl_context_kind();
  a.viewer.upload = a.upload == "pbo" ? viewer::FrameUpload::PixelBuffer : viewer::FrameUpload::Persistent;
  check_paths({{"--points", scene.points}, {"--scene", a.options.scene_file}}, {{"--save-scene", a.options.save_scene}});
  viewer::ViewerHooks hooks;
  hooks.points = [](const Scene& s, const std::function<void(double, const char*)>& progress) {
    if (progress) return scene_points(s, nullptr, progress);
    ProgressBar bar("sampling");
    PointSet p = scene_points(s, nullptr, [&bar](double f, const char* stage) { bar.update(f, stage); });
    bar.finish();
    return p;
  };
  hooks.surface = [](const Scene& s) { return scene_surface(s); };
  hooks.write = [](const Image& image, const std::string& png, const Scene& s, const std::string& toml) {
    (void)prepare_image_output(png);
    write_outputs(image, png, s, toml, scene_metadata(s, command_line()));
  };
  save_scene_if_asked(scene, a.options.save_scene);
  viewer::run_viewer(scene, a.viewer, hooks);
}

const CommandRegistration kView{{
    "view", "open S in a window and turn it in 4-D with the mouse", 25,
    [](CLI::App& cmd) {
      auto a = std::make_shared<ViewArgs>();
      cmd.description(
          "Open S in a window (GLFW, OpenGL 4.5 core or 3.3, a Dear ImGui panel over its left side) whose client area is the\n"
          "image at --size, and turn it in 4-D. The view's state is a scene: Ctrl+S writes surf4-view-NNNN.png and\n"
          "surf4-view-NNNN.toml, and `surf4 render --scene surf4-view-NNNN.toml -o x.png` draws the same image.\n"
          "Navigation (screen axes X, Y; hidden axes: the first is the observer's Z, the second its W):\n"
          "  left-drag        turn X and Y towards the first hidden axis (a 3-D trackball)\n"
          "  Shift+left-drag  turn X and Y towards the second hidden axis\n"
          "  Ctrl+left-drag   turn within the screen plane\n"
          "  right-drag       pan;  wheel: zoom\n"
          "  arrows           15-degree steps of the same turns (Shift+arrow: the second hidden axis)\n"
          "  1..6             the coordinate-plane views XY, XZ, XW, YZ, YW, ZW;  R: reset to XY\n"
          "  click            pick the point drawn there (x, y, z, w, |F(p)|, t, distance to the boundary)\n"
          "  K                add the view as a keyframe (the panel shows the `surf4 animate --path` command)\n"
          "  Tab              hide or show the panel;  Ctrl+S: screenshot and scene;  q or Esc: quit\n"
          "While the view moves, frames are point splats composited `over` (fast); when it stops, the scene's own\n"
          "splat and composite draw it. Screenshots are always the scene's own. --backend gl draws in the window's own\n"
          "OpenGL 4.5 core context (refused, with a message, where the driver has none) and blits the frame to it.\n"
          "  surf4 view --preset a\n"
          "  surf4 view --preset cos --transfer \"atan2(y,x)\" --spin --stats");
      a->options.add_to(cmd);
      cmd.add_flag("--spin", a->viewer.spin, "turn continuously along the kaleidoscope path (th2..th5 to +90 degrees and back)");
      cmd.add_option("--spin-seconds", a->viewer.spin_seconds, "seconds of one period of --spin")->check(CLI::Range(0.1, 3600.0));
      cmd.add_flag("--hide-panel", a->viewer.hide_panel, "start with the panel hidden (Tab shows it)");
      cmd.add_flag("--stats", a->viewer.stats,
                   "print one JSON object on stdout at exit: frames, ms_frame_median, ms_render_median, ms_upload_median, "
                   "backend, gl_renderer, ms_latency_median and ms_latency_max (an input event's delivery to the first frame "
                   "on screen that shows it), ms_latency_bound_median and ms_latency_bound_max (from the earliest it can have "
                   "arrived), latency_events, upload, window_gl, frames_direct (GL frames blitted with no read-back), ...");
      cmd.add_option("--upload", a->upload,
                     "how --backend raster's frames reach the window: persistent (a persistent mapping, OpenGL 4.4; "
                     "the pixel buffer where the driver lacks it) or pbo (a pixel buffer orphaned each frame)")
          ->check(CLI::IsMember({"persistent", "pbo"}).description(""))
          ->type_name("persistent|pbo")
          ->capture_default_str();
      cmd.add_option("--frames", a->viewer.quit_after_frames, "quit after this many drawn frames (0: run until closed)")
          ->check(CLI::Range(0, 100000000));
      cmd.add_option("--script", a->viewer.script,
                     "replay input from a file: lines 'SECONDS ACTION', ACTION one of 'set --OPTION VALUE', "
                     "'transfer EXPR', 'pick X Y', 'save', 'capture FILE.png', 'record FILE.gif N', "
                     "'cross-check', 'await' (until background work is done), 'quit'");
      cmd.callback([a] { run_view(*a); });
    }}};

}  // namespace
}  // namespace surf4::app
