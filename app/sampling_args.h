// The sampling options shared by `sample`, `render`, `animate` and `profile` (docs/DESIGN.md §9):
// the map (--f or --preset), the domain, depth, refinement, projector, seed and threads.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "core/expr/tape.h"
#include "core/geom/box.h"
#include "core/sample/sampler.h"

namespace surf4::app {

struct SamplingArgs {
  std::string f, preset, domain = "-2,2";
  int vars = 4;
  int depth = 28, refine = 2, threads = 0;
  bool refine_keep = false, certify = false;
  std::string projector = "newton";
  uint64_t seed = 1;

  // Adds the options to `cmd`. With require_map, one of --f/--preset must be given.
  void add_to(CLI::App& cmd, bool require_map = true);
  bool has_map() const { return !f.empty() || !preset.empty(); }
  // The map's text (the preset's when --preset), and a label for messages and metadata.
  std::string map_text() const;
  std::string label() const;
  // Compile the map (throws ExprError / UsageError).
  Tape tape() const;
  Box box() const;               // parses --domain for `vars` dimensions (throws UsageError)
  SampleOptions options() const; // throws UsageError on a bad projector name
};

// "a,b,c" -> numbers; throws UsageError naming the option on malformed input.
std::vector<double> parse_numbers(const std::string& text, const std::string& option);

}  // namespace surf4::app
