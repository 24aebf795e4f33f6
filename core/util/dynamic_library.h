// A shared library opened with dlopen and a table of its functions resolved by name: the
// libraries surf4 loads on first use (docs/DESIGN.md §14).
#pragma once

#include <dlfcn.h>

#include <string>
#include <type_traits>

namespace surf4 {

// Opens `path` and fills `api`: resolve(table, need) calls need("name", table.name) for each of
// the table's functions. Returns "" when every function was found (the library then stays
// loaded for the life of the process), else what went wrong, and `api` is left as it was:
//   "<needs>, which cannot be loaded from '<path>': <dlerror's text><advice>", or
//   "<needs>, but '<path>' has no <function>: <dlerror's text><advice>".
template <typename Api, typename Resolve>
std::string open_library_functions(const std::string& path, const std::string& needs, const std::string& advice,
                                   Api& api, Resolve resolve) {
  auto why = [] {
    const char* text = dlerror();
    return std::string(text ? text : "unknown error");
  };
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) return needs + ", which cannot be loaded from '" + path + "': " + why() + advice;
  Api table{};
  const char* missing = nullptr;
  auto need = [&](const char* name, auto& fn) {
    if (missing) return;
    fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(handle, name));
    if (!fn) missing = name;
  };
  resolve(table, need);
  if (missing) {
    std::string failure = needs + ", but '" + path + "' has no " + missing + ": " + why() + advice;
    dlclose(handle);
    return failure;
  }
  api = table;
  return {};
}

}  // namespace surf4
