// `surf4 view`'s window, loaded on demand: surf4_window.so (app/view/detail/window_module.h) is
// opened with dlopen when run_viewer is called, and only then.
#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "app/view/detail/window_module.h"
#include "app/view/viewer.h"
#include "core/os/process.h"

#ifndef SURF4_WINDOW_MODULE_NAME
#error "SURF4_WINDOW_MODULE_NAME (the window module's file name, beside the program in the build tree) must be defined"
#endif
#ifndef SURF4_WINDOW_MODULE_RELPATH
#error "SURF4_WINDOW_MODULE_RELPATH (where the install puts the window module, from the program's folder) must be defined"
#endif

namespace surf4::viewer {
namespace {

const char* const kAdvice = " (rebuild surf4, or point SURF4_WINDOW_MODULE at " SURF4_WINDOW_MODULE_NAME ")";

// Where the module is: $SURF4_WINDOW_MODULE, else beside the program (the build tree), else
// SURF4_WINDOW_MODULE_RELPATH from the program's folder (an installed prefix, wherever it was
// moved). Throws UsageError naming the places it looked when none exists.
std::string module_path() {
  const char* env = std::getenv("SURF4_WINDOW_MODULE");
  if (env && *env) return env;
  const std::string folder = program_folder();
  const std::vector<std::string> places = {folder + SURF4_WINDOW_MODULE_NAME, folder + SURF4_WINDOW_MODULE_RELPATH};
  for (const std::string& p : places)
    if (access(p.c_str(), F_OK) == 0) return p;
  throw UsageError("surf4 view: the window module is missing: neither '" + places[0] + "' nor '" + places[1] +
                   "' exists" + kAdvice);
}

const WindowModule& load_window_module() {
  const std::string path = module_path();
  // RTLD_NOW: a symbol the module needs and the program lacks is reported here, not mid-frame.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    throw UsageError("surf4 view: cannot load the window module '" + path + "': " + (why ? why : "unknown error") +
                     kAdvice);
  }
  using Entry = const WindowModule* (*)();
  auto entry = reinterpret_cast<Entry>(dlsym(handle, "surf4_window_module"));
  const WindowModule* m = entry ? entry() : nullptr;
  if (!m || m->abi != kWindowModuleAbi || m->scene_size != sizeof(Scene) || m->options_size != sizeof(ViewerOptions) ||
      m->hooks_size != sizeof(ViewerHooks) || !m->run)
    throw UsageError("surf4 view: the window module '" + path + "' is from another build of surf4" + kAdvice);
  return *m;  // the handle stays open for the life of the process
}

}  // namespace

bool viewer_available() { return true; }

void run_viewer(const Scene& scene, const ViewerOptions& options, const ViewerHooks& hooks) {
  load_window_module().run(scene, options, hooks);
}

}  // namespace surf4::viewer
