// The sampling options shared by `sample` and `profile` (docs/DESIGN.md §9): the schema's
// surface map (--f or --preset), its [sampling] fields and --threads, generated from the scene
// schema, plus --vars and --certify, which only sampling has.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "app/scene_options.h"
#include "core/expr/tape.h"
#include "core/geom/box.h"
#include "core/sample/sampler.h"
#include "core/scene/scene.h"

namespace surf4::app {

// What a scene says about sampling, and the program's use of it.
struct SamplingArgs {
  Scene scene;         // the map, domain, depth, refinement, projector, seed and threads
  int vars = 4;
  bool certify = false;

  // The sampling of a render's scene (R4, no certificate).
  static SamplingArgs of(const Scene& scene);

  // The map's text (the preset's when --preset), and a label for messages and metadata.
  std::string map_text() const;
  std::string label() const;
  // Compile the map (throws ExprError / UsageError).
  Tape tape() const;
  Box box() const;                // parses the domain for `vars` dimensions (throws UsageError)
  SampleOptions options() const;  // the scene's sampling fields (validated by resolve)
};

// The command line of SamplingArgs.
struct SamplingOptions {
  SceneOptions options;
  SamplingArgs args;

  // Adds the options to `cmd`. With require_map, one of --f/--g/--preset must be given.
  void add_to(CLI::App& cmd, bool require_map = true);
  // The given options into `args.scene`, checked against the schema's limits. Throws
  // SceneError.
  const SamplingArgs& resolve();
};

}  // namespace surf4::app
