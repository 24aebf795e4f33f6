// `surf4 presets`: the gallery of docs/DESIGN.md §8 as a table (name, map, complex form,
// description).
#include <cstdio>
#include <string>

#include "app/command.h"
#include "core/expr/presets.h"

namespace surf4::app {
namespace {

void run_presets(bool names_only) {
  if (names_only) {
    for (const Preset& p : presets()) std::printf("%.*s\n", static_cast<int>(p.name.size()), p.name.data());
    return;
  }
  std::size_t wn = 4, wm = 7, wg = 7;
  for (const Preset& p : presets())
    wn = std::max(wn, p.name.size()), wm = std::max(wm, p.map.size()), wg = std::max(wg, p.complex_form.size());
  std::printf("%-*s  %-*s  %-*s  %s\n", static_cast<int>(wn), "name", static_cast<int>(wm), "F (--f)",
              static_cast<int>(wg), "G (--g)", "description");
  for (const Preset& p : presets()) {
    const std::string_view g = p.complex_form.empty() ? std::string_view("-") : p.complex_form;
    std::printf("%-*.*s  %-*.*s  %-*.*s  %.*s\n", static_cast<int>(wn), static_cast<int>(p.name.size()), p.name.data(),
                static_cast<int>(wm), static_cast<int>(p.map.size()), p.map.data(), static_cast<int>(wg),
                static_cast<int>(g.size()), g.data(), static_cast<int>(p.description.size()), p.description.data());
  }
}

const CommandRegistration kPresets{{
    "presets", "list the gallery's surfaces (docs/DESIGN.md §8)", 60,
    [](CLI::App& cmd) {
      auto names_only = std::make_shared<bool>(false);
      cmd.description("List the preset surfaces: use a name with --preset, e.g. `surf4 render --preset c -o c.png`. "
                      "The complex curves among them also show their complex form G(u, v) = 0 "
                      "(u = x + i*y, v = z + i*w), which --g takes: `surf4 render --g \"u^2 - v^2 - 0.5\" -o c.png`.");
      cmd.add_flag("--names", *names_only, "print the names only, one per line");
      cmd.callback([names_only] { run_presets(*names_only); });
    }}};

}  // namespace
}  // namespace surf4::app
