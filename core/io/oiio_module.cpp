// Loading libsurf4_oiio.so with dlopen, once.
#include "core/io/oiio_module.h"

#include <dlfcn.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <string>

#include "core/os/process.h"
#include "core/util/background_once.h"
#include "core/util/timing.h"

#ifndef SURF4_OIIO_MODULE_PATH
#error "SURF4_OIIO_MODULE_PATH (where the build puts libsurf4_oiio.so) must be defined"
#endif
#ifndef SURF4_OIIO_MODULE_RELPATH
#error "SURF4_OIIO_MODULE_RELPATH (where the install puts libsurf4_oiio.so, from the program's folder) must be defined"
#endif

namespace surf4 {
namespace {

// Plain and leaked state: the preload thread may still be loading while static destructors
// run at exit, so nothing it touches may have one.
std::once_flag g_once;
const OiioModule* g_module = nullptr;
std::string* g_failure = nullptr;
std::atomic<double> g_ms_loading{0.0}, g_ms_waited{0.0};
std::atomic<bool> g_background{false};

// The installed module: SURF4_OIIO_MODULE_RELPATH (bin/../lib/surf4/libsurf4_oiio.so) from the
// folder of the running program, when that file exists; empty otherwise (a program in the
// build tree, or one that links surf4's libraries elsewhere). So an installed surf4 finds its
// module wherever its prefix is moved.
std::string installed_module_path() {
  const std::string folder = program_folder();
  if (folder.empty()) return {};
  std::string path = folder + SURF4_OIIO_MODULE_RELPATH;
  return access(path.c_str(), F_OK) == 0 ? path : std::string();
}

void load_module();

void load() {
  const auto t0 = std::chrono::steady_clock::now();
  load_module();
  g_ms_loading.store(ms_since(t0));
}

void load_module() {
  const char* env = std::getenv("SURF4_OIIO_MODULE");
  std::string path;
  if (env && *env) {
    path = env;
  } else {
    path = installed_module_path();
    if (path.empty()) path = SURF4_OIIO_MODULE_PATH;
  }
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    g_failure = new std::string("cannot load surf4's OpenImageIO module '" + path + "': " + (why ? why : "unknown error") +
                                " (rebuild surf4, or point SURF4_OIIO_MODULE at libsurf4_oiio.so)");
    return;
  }
  using Entry = const OiioModule* (*)();
  auto entry = reinterpret_cast<Entry>(dlsym(handle, "surf4_oiio_module"));
  const OiioModule* m = entry ? entry() : nullptr;
  if (!m || m->abi != kOiioModuleAbi) {
    g_failure = new std::string("surf4's OpenImageIO module '" + path + "' is from another build of surf4 (rebuild it)");
    return;
  }
  g_module = m;  // the handle stays open for the life of the process
}

}  // namespace

const OiioModule& oiio_module() {
  const auto t0 = std::chrono::steady_clock::now();
  std::call_once(g_once, load);
  g_ms_waited.store(g_ms_waited.load() + ms_since(t0));  // nanoseconds once it is loaded
  if (!g_module) throw ImageFileError(*g_failure);
  return *g_module;
}

void preload_oiio_module() {
  static BackgroundOnce preload;
  preload.start(g_once, [] {
    g_background.store(true);
    load();
  });
}

OiioLoadTimes oiio_load_times() { return {g_ms_loading.load(), g_ms_waited.load(), g_background.load()}; }

}  // namespace surf4
