// `surf4 eval`: F and its Jacobian at a point, or rigorous enclosures of both over a box
// (SPEC §9). The number of variables follows the point (n numbers) or the box (2n numbers).
#include <cstdio>
#include <string>
#include <vector>

#include "app/command.h"
#include "app/json_writer.h"
#include "app/sampling_args.h"
#include "core/eval/gradient_evaluator.h"
#include "core/eval/interval_evaluator.h"
#include "core/eval/interval_jacobian_evaluator.h"
#include "core/expr/compile.h"

namespace surf4::app {
namespace {

struct EvalArgs {
  std::string f, at, box;
  bool json = false;
};

std::string interval_json(Interval v) { return "[" + json_number(v.lo) + ", " + json_number(v.hi) + "]"; }

void run_eval(const EvalArgs& a) {
  if (a.at.empty() == a.box.empty()) throw UsageError("give exactly one of --at x,y,z,w or --box x0,x1,y0,y1,...");
  if (!a.at.empty()) {
    std::vector<double> p = parse_numbers(a.at, "--at");
    const int n = static_cast<int>(p.size());
    if (n > 64) throw UsageError("--at: at most 64 coordinates");
    Tape t = compile_map(a.f, n);
    const int m = t.num_outputs();
    std::vector<double> value(m), jac(static_cast<size_t>(m) * n);
    GradientEvaluator<double>(t).eval(p.data(), value.data(), jac.data());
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
    for (int k = 0; k < m; ++k) {
      std::printf("F%d = %.17g\n", k + 1, value[k]);
      std::printf("  dF%d = [", k + 1);
      for (int j = 0; j < n; ++j) std::printf("%s%.17g", j ? ", " : "", jac[k * n + j]);
      std::printf("]  (d/d %s)\n", n <= 4 ? "x y z w" : "x1..xn");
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
  Tape t = compile_map(a.f, n);
  const int m = t.num_outputs();
  std::vector<Interval> value(m), jac(static_cast<size_t>(m) * n), plain(m);
  IntervalJacobianEvaluator(t).eval(box.data(), value.data(), jac.data());
  const bool clipped = IntervalEvaluator(t).eval(box.data(), plain.data());
  if (clipped)
    std::fprintf(stderr, "surf4: note: part of the box lies outside F's domain (sqrt/log/asin/acos/pow); "
                         "the enclosures cover the part inside it\n");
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
  for (int k = 0; k < m; ++k) {
    std::printf("F%d in [%.17g, %.17g]\n", k + 1, value[k].lo, value[k].hi);
    for (int j = 0; j < n; ++j)
      std::printf("  dF%d/d%s in [%.17g, %.17g]\n", k + 1, t.var_names[j].c_str(), jac[k * n + j].lo,
                  jac[k * n + j].hi);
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
          "Over a box the results are rigorous enclosures (outward-rounded interval arithmetic).");
      cmd.add_option("--f", a->f, "the map: comma-separated expressions")->required();
      cmd.add_option("--at", a->at, "a point x,y,z,w (n numbers for n variables)");
      cmd.add_option("--box", a->box, "a box x0,x1,y0,y1,z0,z1,w0,w1 (lo,hi per variable)");
      cmd.add_flag("--json", a->json, "print one JSON object {\"F\": [...], \"J\": [[...], ...]}");
      cmd.callback([a] { run_eval(*a); });
    }}};

}  // namespace
}  // namespace surf4::app
