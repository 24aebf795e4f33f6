// Loading Embree with dlopen, once, for the boundary distance (core/boundary/detail/embree_api.h).
#include "core/boundary/detail/embree_api.h"

#include <cstdlib>
#include <mutex>
#include <string>

#include "core/util/background_once.h"
#include "core/util/dynamic_library.h"
#include "core/util/error.h"

namespace surf4::detail {
namespace {

std::once_flag g_once;
EmbreeApi g_api{};
std::string* g_failure = nullptr;  // leaked: read by any thread until exit

void load() {
  const char* env = std::getenv("SURF4_EMBREE");
  const std::string path = env && *env ? env : "libembree3.so.3";
  const std::string advice =
      " (Debian: apt-get install libembree3-3, or set SURF4_EMBREE to libembree3.so.3; --boundary-distance box or off "
      "needs no Embree)";
  const std::string failure =
      open_library_functions(path, "the boundary distance needs Embree", advice, g_api, [](EmbreeApi& api, auto& need) {
#define SURF4_EMBREE_RESOLVE(name) need(#name, api.name);
        SURF4_EMBREE_FUNCTIONS(SURF4_EMBREE_RESOLVE)
#undef SURF4_EMBREE_RESOLVE
      });
  if (!failure.empty()) g_failure = new std::string(failure);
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
