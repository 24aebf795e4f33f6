// Loading Embree with dlopen, once, for the boundary distance (core/boundary/detail/embree_api.h).
#include "core/boundary/detail/embree_api.h"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>
#include <string>
#include <type_traits>

#include "core/util/background_once.h"
#include "core/util/error.h"

namespace surf4::detail {
namespace {

std::once_flag g_once;
EmbreeApi g_api{};
std::string* g_failure = nullptr;  // leaked: read by any thread until exit

void load() {
#ifdef SURF4_EMBREE_LINKED
  // Sanitizer builds link Embree (core/CMakeLists.txt says why): its functions are the linked ones.
#define SURF4_EMBREE_LINK(name) g_api.name = &::name;
  SURF4_EMBREE_FUNCTIONS(SURF4_EMBREE_LINK)
#undef SURF4_EMBREE_LINK
  return;
#else
  const char* env = std::getenv("SURF4_EMBREE");
  const std::string path = env && *env ? env : "libembree3.so.3";
  const std::string advice =
      " (Debian: apt-get install libembree3-3, or set SURF4_EMBREE to libembree3.so.3; --boundary-distance box or off "
      "needs no Embree)";
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    g_failure = new std::string("the boundary distance needs Embree, which cannot be loaded from '" + path +
                                "': " + (why ? why : "unknown error") + advice);
    return;
  }
  EmbreeApi api{};
  const char* missing = nullptr;
  auto need = [&](const char* name, auto& fn) {
    if (missing) return;
    fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(handle, name));
    if (!fn) missing = name;
  };
#define SURF4_EMBREE_RESOLVE(name) need(#name, api.name);
  SURF4_EMBREE_FUNCTIONS(SURF4_EMBREE_RESOLVE)
#undef SURF4_EMBREE_RESOLVE
  if (missing) {
    const char* why = dlerror();
    g_failure = new std::string("the boundary distance needs Embree, but '" + path + "' has no " + missing + ": " +
                                (why ? why : "unknown error") + advice);
    dlclose(handle);
    return;
  }
  g_api = api;  // the handle stays open for the life of the process
#endif
}

}  // namespace

const EmbreeApi& embree_api() {
  std::call_once(g_once, load);
  if (g_failure) throw UsageError(*g_failure);
  return g_api;
}

void preload_embree_api() {
  static BackgroundOnce preload;
  preload.start(g_once, load);
}

}  // namespace surf4::detail
