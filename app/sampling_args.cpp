// Parsing and validation of the shared sampling options.
#include "app/sampling_args.h"

#include "app/command.h"
#include "core/expr/compile.h"
#include "core/expr/complex.h"
#include "core/expr/presets.h"
#include "core/util/number_text.h"
#include "core/util/printable.h"

namespace surf4::app {
namespace {

// The schema's fields that sampling reads: the map, [sampling] and the thread count.
bool sampling_field(const FieldInfo& f) {
  return f.section == "sampling" || (f.section == "surface" && f.name != "points") ||
         (f.section == "image" && f.name == "threads");
}

}  // namespace

SamplingArgs SamplingArgs::of(const Scene& scene) {
  SamplingArgs a;
  a.scene = scene;
  return a;
}

void SamplingOptions::add_to(CLI::App& cmd, bool require_map) {
  options.add_to(cmd, sampling_field);
  options.option(scene_field::f)->excludes(options.option(scene_field::preset));
  options.option(scene_field::g)->excludes(options.option(scene_field::f))->excludes(options.option(scene_field::preset));
  if (require_map) options.group("surface")->require_option(1);
  CLI::Option_group* g = options.group("sampling");
  g->add_option("--vars", args.vars, "number of variables n (2..6; x1..xn, or x y z w)")->capture_default_str()->check(CLI::Range(2, 6));
  g->add_flag("--certify", args.certify, "count leaves whose interval Jacobian certifies a graph");
}

const SamplingArgs& SamplingOptions::resolve() {
  options.apply(args.scene);
  validate_fields(args.scene, sampling_field);
  return args;
}

std::string SamplingArgs::map_text() const {
  if (!scene.preset.empty()) {
    const Preset* p = find_preset(scene.preset);
    if (!p) {
      std::string names;
      for (const Preset& q : presets()) names += (names.empty() ? "" : " ") + std::string(q.name);
      throw UsageError("unknown preset '" + printable(scene.preset, 60) + "' (presets: " + names + ")");
    }
    return std::string(p->map);
  }
  if (!scene.g.empty()) return scene.g;
  if (scene.f.empty()) throw UsageError("give the map with --f \"F1, F2\", --g \"G\" or --preset NAME");
  return scene.f;
}

std::string SamplingArgs::label() const {
  if (!scene.preset.empty()) return "preset " + scene.preset;
  return scene.g.empty() ? scene.f : "G = " + scene.g;
}

Tape SamplingArgs::tape() const {
  if (!scene.preset.empty() && vars != 4) throw UsageError("presets are maps of x y z w: --vars must be 4");
  if (scene.preset.empty() && !scene.g.empty()) {
    if (!scene.f.empty()) throw UsageError("give the map one way: --f \"F1, F2\" or --g \"G\", not both");
    if (vars != 4) throw UsageError("--g is an equation in u = x + i*y, v = z + i*w: --vars must be 4");
    return compile_complex_equation(scene.g);
  }
  return compile_map(map_text(), vars);
}

Box SamplingArgs::box() const { return parse_domain(scene.domain, vars, "--domain"); }

SampleOptions SamplingArgs::options() const {
  SampleOptions o = sample_options(scene);
  o.certify = certify;
  return o;
}

}  // namespace surf4::app
