// The window module's one entry point: `surf4 view`'s window (viewer_window.cpp: GLFW, Dear
// ImGui, OpenGL) is built as surf4_window.so and loaded with dlopen by viewer_module.cpp when a
// window is to be opened, so that no other command loads GLFW and the X11 libraries.
// The module holds no copy of surf4's libraries: its references to them (and to the inline
// functions and templates it shares with the program) bind to the program's own definitions,
// which the program exports for it (app/view/CMakeLists.txt). So there is one block store, one
// operator new, one OpenImageIO module and one oneTBB runtime in the process.
#pragma once

#include <cstddef>

#include "app/view/viewer.h"

namespace surf4::viewer {

struct WindowModule {
  int abi = 0;  // kWindowModuleAbi of the module's build
  // sizeof the types that cross the boundary, as the module was compiled: a module from another
  // build of surf4 is refused rather than run on a different layout.
  std::size_t scene_size = 0, options_size = 0, hooks_size = 0;
  // Opens the window and runs until it is closed (run_viewer's contract, viewer.h). Errors are
  // surf4::Error exceptions thrown across the boundary: both sides are one build.
  void (*run)(const Scene& scene, const ViewerOptions& options, const ViewerHooks& hooks) = nullptr;
};
inline constexpr int kWindowModuleAbi = 1;

}  // namespace surf4::viewer

// The module's one exported symbol.
extern "C" const surf4::viewer::WindowModule* surf4_window_module();
