// Loading libsurf4_oiio.so with dlopen, once.
#include "core/io/oiio_module.h"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>

#ifndef SURF4_OIIO_MODULE_PATH
#error "SURF4_OIIO_MODULE_PATH (where the build puts libsurf4_oiio.so) must be defined"
#endif

namespace surf4 {

const OiioModule& oiio_module() {
  static const OiioModule* module = nullptr;
  static std::string failure;
  static std::once_flag once;
  std::call_once(once, [] {
    const char* env = std::getenv("SURF4_OIIO_MODULE");
    const std::string path = env && *env ? env : SURF4_OIIO_MODULE_PATH;
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = dlerror();
      failure = "cannot load surf4's OpenImageIO module '" + path + "': " + (why ? why : "unknown error") +
                " (rebuild surf4, or point SURF4_OIIO_MODULE at libsurf4_oiio.so)";
      return;
    }
    using Entry = const OiioModule* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, "surf4_oiio_module"));
    const OiioModule* m = entry ? entry() : nullptr;
    if (!m || m->abi != kOiioModuleAbi) {
      failure = "surf4's OpenImageIO module '" + path + "' is from another build of surf4 (rebuild it)";
      return;
    }
    module = m;  // the handle stays open for the life of the process
  });
  if (!module) throw ImageFileError(failure);
  return *module;
}

}  // namespace surf4
