// Loading FreeType with dlopen, once, for the overlays' text (pipeline/detail/freetype_api.h).
#include "pipeline/detail/freetype_api.h"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>
#include <string>
#include <type_traits>

#include "pipeline/overlay.h"

namespace surf4::detail {
namespace {

std::once_flag g_once;
FreetypeApi g_api{};
std::string* g_failure = nullptr;  // leaked: read by any thread until exit

void load() {
  const char* env = std::getenv("SURF4_FREETYPE");
  const std::string path = env && *env ? env : "libfreetype.so.6";
  const std::string advice = " (Debian: apt-get install libfreetype6, or set SURF4_FREETYPE to libfreetype.so.6)";
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    g_failure = new std::string("--colorbar/--axes draw text with FreeType, which cannot be loaded from '" + path +
                                "': " + (why ? why : "unknown error") + advice);
    return;
  }
  FreetypeApi api{};
  const char* missing = nullptr;
  auto need = [&](const char* name, auto& fn) {
    if (missing) return;
    fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(handle, name));
    if (!fn) missing = name;
  };
#define SURF4_FREETYPE_RESOLVE(name) need(#name, api.name);
  SURF4_FREETYPE_FUNCTIONS(SURF4_FREETYPE_RESOLVE)
#undef SURF4_FREETYPE_RESOLVE
  if (missing) {
    const char* why = dlerror();
    g_failure = new std::string("--colorbar/--axes draw text with FreeType, but '" + path + "' has no " + missing + ": " +
                                (why ? why : "unknown error") + advice);
    dlclose(handle);
    return;
  }
  g_api = api;  // the handle stays open for the life of the process
}

}  // namespace

const FreetypeApi& freetype_api() {
  std::call_once(g_once, load);
  if (g_failure) throw OverlayFontError(*g_failure);
  return g_api;
}

}  // namespace surf4::detail
