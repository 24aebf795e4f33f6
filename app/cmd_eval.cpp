// `surf4 eval`: F and its Jacobian at a point, or rigorous enclosures of both over a box
// (docs/DESIGN.md §9). The number of variables follows the point (n numbers) or the box (2n numbers).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "app/command.h"
#include "core/util/number_text.h"
#include "app/json_writer.h"
#include "app/sampling_args.h"
#include "core/eval/gradient_evaluator.h"
#include "core/eval/interval_evaluator.h"
#include "core/eval/interval_jacobian_evaluator.h"
#include "core/expr/compile.h"
#include "core/expr/complex.h"

namespace surf4::app {
namespace {

struct EvalArgs {
  std::string f, g, at, box;
  bool json = false;
};

// Where F is not defined (the natural-domain rule the evaluators follow), for the notes.
constexpr const char* kDomainRules =
    "sqrt (x < 0), log (x <= 0), asin and acos (|x| > 1), pow (a negative base with a non-integer exponent, "
    "0 to a power <= 0), division by 0, negative integer powers of 0, tan at its poles or atan2 at the origin";

// %.17g, but "nan" for every NaN (printf writes "-nan" for a negative one).
std::string plain_number(double v) {
  if (std::isnan(v)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string interval_json(Interval v) { return "[" + json_number(v.lo) + ", " + json_number(v.hi) + "]"; }

// The map of --f in n variables, or of --g: F = (Re G, Im G) in x y z w.
Tape eval_map(const EvalArgs& a, int n) {
  if (a.g.empty()) return compile_map(a.f, n);
  if (n != 4)
    throw UsageError("--g is an equation in u = x + i*y, v = z + i*w: give 4 coordinates x,y,z,w (or 4 lo,hi pairs), not " +
                     std::to_string(n));
  return compile_complex_equation(a.g);
}

void run_eval(const EvalArgs& a) {
  if (a.f.empty() == a.g.empty()) throw UsageError("give the map exactly one way: --f \"F1, F2\" or --g \"G(u, v)\"");
  if (a.at.empty() == a.box.empty()) throw UsageError("give exactly one of --at x,y,z,w or --box x0,x1,y0,y1,...");
  if (!a.at.empty()) {
    std::vector<double> p = parse_numbers(a.at, "--at");
    const int n = static_cast<int>(p.size());
    if (n > 64) throw UsageError("--at: at most 64 coordinates");
    Tape t = eval_map(a, n);
    const int m = t.num_outputs();
    std::vector<double> value(m), jac(static_cast<size_t>(m) * n);
    GradientEvaluator<double>(t).eval(p.data(), value.data(), jac.data());
    bool undefined = false;
    for (double v : value) undefined = undefined || std::isnan(v);
    if (undefined)
      std::fprintf(stderr, "surf4: note: F is not defined at this point (nan): it lies outside the natural domain of %s\n",
                   kDomainRules);
    if (a.json) {
      std::string F = "[", J = "[";
      for (int k = 0; k < m; ++k) {
        F += (k ? ", " : "") + json_number(value[k]);
        J += k ? ", [" : "[";
        for (int j = 0; j < n; ++j) J += (j ? ", " : "") + json_number(jac[k * n + j]);
        J += "]";
      }
      std::printf("{\"F\": %s], \"J\": %s]}\n", F.c_str(), J.c_str());
      return;
    }
    // One partial per variable of the map, as many as it has: "d/dx, d/dy, d/dz" for three.
    std::string vars;
    for (int j = 0; j < n; ++j) vars += (j ? ", d/d" : "d/d") + t.var_names[j];
    for (int k = 0; k < m; ++k) {
      std::printf("F%d = %s\n", k + 1, plain_number(value[k]).c_str());
      std::printf("  dF%d = [", k + 1);
      for (int j = 0; j < n; ++j) std::printf("%s%s", j ? ", " : "", plain_number(jac[k * n + j]).c_str());
      std::printf("]  (%s)\n", vars.c_str());
    }
    return;
  }
  std::vector<double> b = parse_numbers(a.box, "--box");
  if (b.size() % 2 != 0 || b.empty() || b.size() > 128)
    throw UsageError("--box needs lo,hi pairs, one per variable (x0,x1,y0,y1,z0,z1,w0,w1)");
  const int n = static_cast<int>(b.size() / 2);
  std::vector<Interval> box(n);
  for (int i = 0; i < n; ++i) {
    if (!(b[2 * i] <= b[2 * i + 1]))
      throw UsageError("--box: variable " + std::to_string(i + 1) + " has lo > hi");
    box[i] = Interval(b[2 * i], b[2 * i + 1]);
  }
  Tape t = eval_map(a, n);
  const int m = t.num_outputs();
  std::vector<Interval> value(m), jac(static_cast<size_t>(m) * n), plain(m);
  IntervalJacobianEvaluator(t).eval(box.data(), value.data(), jac.data());
  const bool clipped = IntervalEvaluator(t).eval(box.data(), plain.data());
  bool empty = false;
  for (const Interval& v : value) empty = empty || v.empty();
  if (empty)
    std::fprintf(stderr, "surf4: note: some component is empty: the whole box lies outside the natural domain of %s\n",
                 kDomainRules);
  else if (clipped)
    std::fprintf(stderr, "surf4: note: part of the box lies outside F's natural domain (%s); "
                         "the enclosures cover the part inside it\n", kDomainRules);
  if (a.json) {
    std::string F = "[", J = "[";
    for (int k = 0; k < m; ++k) {
      F += (k ? ", " : "") + interval_json(value[k]);
      J += k ? ", [" : "[";
      for (int j = 0; j < n; ++j) J += (j ? ", " : "") + interval_json(jac[k * n + j]);
      J += "]";
    }
    std::printf("{\"F\": %s], \"J\": %s]}\n", F.c_str(), J.c_str());
    return;
  }
  auto shown = [](const Interval& v) {
    return v.empty() ? std::string("empty") : "[" + plain_number(v.lo) + ", " + plain_number(v.hi) + "]";
  };
  for (int k = 0; k < m; ++k) {
    std::printf("F%d in %s\n", k + 1, shown(value[k]).c_str());
    for (int j = 0; j < n; ++j)
      std::printf("  dF%d/d%s in %s\n", k + 1, t.var_names[j].c_str(), shown(jac[k * n + j]).c_str());
  }
}

const CommandRegistration kEval{{
    "eval", "evaluate F and its Jacobian at a point, or enclose both rigorously over a box", 80,
    [](CLI::App& cmd) {
      auto a = std::make_shared<EvalArgs>();
      cmd.description(
          "Evaluate a map F and its Jacobian.\n"
          "  surf4 eval --f \"y - 2*z*w, x - z^2 + w^2\" --at 1,0.5,0.3,-0.2\n"
          "  surf4 eval --f \"sin(x)*y, x + w\" --box 0,1,0,1,0,1,0,1 --json\n"
          "  surf4 eval --g \"v^2 - u^5 + u\" --at 1,0.5,0.3,-0.2      (F = (Re G, Im G), u = x+iy, v = z+iw)\n"
          "Over a box the results are rigorous enclosures (outward-rounded interval arithmetic).\n"
          "\n"
          "Natural domains: F is defined where each operation is: sqrt needs x >= 0, log x > 0,\n"
          "asin and acos |x| <= 1, pow(a, b) a > 0 (a = 0 for b > 0; any a for an integer b),\n"
          "division a non-zero divisor, x^-n a non-zero x, tan no pole, atan2 not the origin.\n"
          "At a point outside, the value is nan (with a note). Over a box, an enclosure covers the\n"
          "part of the box inside the domain (a note says when part is outside), and is empty\n"
          "(printed \"empty\", in JSON [\"inf\", \"-inf\"]) when none of the box is inside: the\n"
          "sampler discards such boxes, as S has no point there.");
      CLI::Option* f = cmd.add_option("--f", a->f, "the map: comma-separated expressions");
      cmd.add_option("--g", a->g,
                     "the map as one complex equation G(u, v) = 0 (u = x + i*y, v = z + i*w): F = (Re G, Im G)")
          ->excludes(f);
      cmd.add_option("--at", a->at, "a point x,y,z,w (n numbers for n variables)");
      cmd.add_option("--box", a->box, "a box x0,x1,y0,y1,z0,z1,w0,w1 (lo,hi per variable)");
      cmd.add_flag("--json", a->json, "print one JSON object {\"F\": [...], \"J\": [[...], ...]}");
      cmd.callback([a] { run_eval(*a); });
    }}};

}  // namespace
}  // namespace surf4::app
