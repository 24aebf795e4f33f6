// Samples preset a through the installed surf4 libraries and makes the CPU splatter through
// gl's make_renderer (which links raster, render and OSMesa): prints the number of points.
#include <cstdio>

#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/geom/box.h"
#include "core/sample/sampler.h"
#include "gl/renderer_factory.h"

int main() {
  const surf4::Preset* preset = surf4::find_preset("a");
  if (!preset) return 1;
  const surf4::Tape tape = surf4::compile_map(preset->map);
  surf4::SampleOptions options;
  options.depth = 14;
  options.refine = 0;
  const surf4::PointSet points = surf4::sample(tape, surf4::Box::cube(4, -2, 2), options);
  const auto renderer = surf4::make_renderer(surf4::Backend::Raster);
  if (!renderer || points.size() == 0) return 1;
  std::printf("consumer: %zu points\n", points.size());
  return 0;
}
