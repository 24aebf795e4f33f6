// Parsing and validation of the shared sampling options.
#include "app/sampling_args.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "app/command.h"
#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/util/printable.h"

namespace surf4::app {

// The shortest text that reads back as v (1e-310, not 0.000000).
static std::string shortest(double v) {
  char buf[32];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::vector<double> parse_numbers(const std::string& text, const std::string& option) {
  std::vector<double> out;
  size_t pos = 0;
  while (true) {
    size_t comma = text.find(',', pos);
    std::string item = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    char* end = nullptr;
    errno = 0;
    double v = std::strtod(item.c_str(), &end);
    while (end && *end == ' ') ++end;
    // ERANGE with a finite result is an underflow (1e-310 is a subnormal, 1e-400 rounds to
    // 0): the nearest double stands; an overflow (1e400) is refused.
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(v) ||
        (errno == ERANGE && std::fabs(v) == HUGE_VAL))
      throw UsageError(option + ": '" + printable(item, 60) + "' is not a number (expected comma-separated numbers, got '" +
                       printable(text) + "')");
    out.push_back(v);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

void SamplingArgs::add_to(CLI::App& cmd, bool require_map) {
  auto* m = cmd.add_option_group("Surface", "The map F (one of these)");
  auto* fo = m->add_option("--f", f, "the map F as comma-separated expressions in x y z w, e.g. \"y - 2*z*w, x - z^2 + w^2\"");
  auto* po = m->add_option("--preset", preset, "a gallery preset by name (see `surf4 presets`)");
  fo->excludes(po);
  if (require_map) m->require_option(1);
  auto* g = cmd.add_option_group("Sampling", "How S is sampled");
  g->add_option("--domain", domain, "the box: lo,hi for every axis or x0,x1,y0,y1,z0,z1,w0,w1")->capture_default_str();
  g->add_option("--vars", vars, "number of variables n (2..6; x1..xn, or x y z w)")->capture_default_str()->check(CLI::Range(2, 6));
  g->add_option("--depth", depth, "KD-tree depth: binary splits from the root (a leaf at 28 has sides 4/2^7 on [-2,2]^4)")->capture_default_str();
  g->add_option("--refine", refine, "refinement steps (each multiplies the points by 4)")->capture_default_str();
  g->add_flag("--refine-keep", refine_keep, "also keep P_i in P_(i+1), as the paper's text says");
  g->add_option("--projector", projector, "projection onto F = 0: newton (Gauss-Newton) or paper (eq. 1)")->capture_default_str();
  g->add_option("--seed", seed, "random seed of the refinement")->capture_default_str();
  g->add_option("--threads", threads, "worker threads (0 = all cores)")->capture_default_str();
  g->add_flag("--certify", certify, "count leaves whose interval Jacobian certifies a graph");
}

std::string SamplingArgs::map_text() const {
  if (!preset.empty()) {
    const Preset* p = find_preset(preset);
    if (!p) {
      std::string names;
      for (const Preset& q : presets()) names += (names.empty() ? "" : " ") + std::string(q.name);
      throw UsageError("unknown preset '" + printable(preset, 60) + "' (presets: " + names + ")");
    }
    return std::string(p->map);
  }
  if (f.empty()) throw UsageError("give the map with --f \"F1, F2\" or --preset NAME");
  return f;
}

std::string SamplingArgs::label() const { return preset.empty() ? f : "preset " + preset; }

Tape SamplingArgs::tape() const {
  if (!preset.empty() && vars != 4) throw UsageError("presets are maps of x y z w: --vars must be 4");
  return compile_map(map_text(), vars);
}

Box SamplingArgs::box() const {
  std::vector<double> v = parse_numbers(domain, "--domain");
  Box b;
  b.dim = vars;
  if (v.size() == 2) {
    b = Box::cube(vars, v[0], v[1]);
  } else if (v.size() == static_cast<size_t>(2 * vars)) {
    for (int i = 0; i < vars; ++i) b.lo[i] = v[2 * i], b.hi[i] = v[2 * i + 1];
  } else {
    throw UsageError("--domain needs 2 numbers (lo,hi for every axis) or " + std::to_string(2 * vars) +
                     " (lo,hi per axis), got " + std::to_string(v.size()));
  }
  for (int i = 0; i < vars; ++i)
    if (!(b.lo[i] < b.hi[i]))
      throw UsageError("--domain: axis " + std::to_string(i + 1) + " has lo >= hi (" + shortest(b.lo[i]) +
                       " >= " + shortest(b.hi[i]) + ")");
  return b;
}

SampleOptions SamplingArgs::options() const {
  SampleOptions o;
  if (depth < 0 || depth > 60) throw UsageError("--depth must be between 0 and 60, got " + std::to_string(depth));
  if (refine < 0 || refine > 8) throw UsageError("--refine must be between 0 and 8, got " + std::to_string(refine));
  if (threads < 0) throw UsageError("--threads must be 0 (all cores) or more");
  o.depth = depth;
  o.refine = refine;
  o.refine_keep = refine_keep;
  o.seed = seed;
  o.threads = threads;
  o.certify = certify;
  if (projector == "newton") o.projector = ProjectorKind::Newton;
  else if (projector == "paper") o.projector = ProjectorKind::Paper;
  else throw UsageError("--projector must be newton or paper, got '" + printable(projector, 60) + "'");
  return o;
}

}  // namespace surf4::app
