// Loading FreeType with dlopen, once, for the overlays' text (pipeline/detail/freetype_api.h).
#include "pipeline/detail/freetype_api.h"

#include <cstdlib>
#include <mutex>
#include <string>

#include "core/util/dynamic_library.h"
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
  const std::string failure = open_library_functions(
      path, "--colorbar/--axes draw text with FreeType", advice, g_api, [](FreetypeApi& api, auto& need) {
#define SURF4_FREETYPE_RESOLVE(name) need(#name, api.name);
        SURF4_FREETYPE_FUNCTIONS(SURF4_FREETYPE_RESOLVE)
#undef SURF4_FREETYPE_RESOLVE
      });
  if (!failure.empty()) g_failure = new std::string(failure);
}

}  // namespace

const FreetypeApi& freetype_api() {
  std::call_once(g_once, load);
  if (g_failure) throw OverlayFontError(*g_failure);
  return g_api;
}

}  // namespace surf4::detail
