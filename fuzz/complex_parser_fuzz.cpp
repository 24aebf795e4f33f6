// libFuzzer target for complex input: any bytes go to compile_complex_value; a rejection must
// be an ExprError, and an accepted expression must give a well-formed tape of (Re, Im) that
// evaluates. With SURF4_FUZZ_CHECK_INTERVALS it also checks enclosures against point values.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "core/eval/gradient_evaluator.h"
#include "core/eval/interval_evaluator.h"
#include "core/eval/point_evaluator.h"
#include "core/expr/compile.h"
#include "core/expr/complex.h"

namespace {

// A bug, not a rejection: report it the way libFuzzer records crashes (with the input saved).
[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "complex_parser_fuzz: %s\n", what);
  std::abort();
}

void check_tape(const surf4::Tape& t) {
  if (t.num_vars != 4 || t.outputs.empty()) fail("accepted map without components");
  if (t.num_outputs() != 2) fail("a complex value is not two real components");
  const uint32_t first = t.first_clause_slot();
  for (size_t i = 0; i < t.clauses.size(); ++i) {
    const surf4::Clause& c = t.clauses[i];
    if (static_cast<int>(c.op) >= surf4::kOpcodeCount) fail("unknown opcode");
    if (c.out != first + i) fail("clause does not write its own slot");
    if (c.a >= c.out || (surf4::arity(c.op) == 2 && c.b >= c.out))
      fail("clause reads a later slot");
  }
  for (uint32_t o : t.outputs)
    if (o >= t.num_slots()) fail("output slot out of range");
  for (const surf4::TapeConstant& k : t.constants)
    if (!(k.lo <= k.value && k.value <= k.hi)) fail("constant outside its own enclosure");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  surf4::Tape tape;
  try {
    tape = surf4::compile_complex_value(text);
  } catch (const surf4::ExprError& e) {
    // The caret must point into the text (or just past its end).
    if (e.column() < 0 || static_cast<size_t>(e.column()) > size) fail("error column out of range");
    return 0;
  }
  check_tape(tape);
  (void)tape.to_string();

  // Every evaluator runs on what the compiler accepted (sanitizers watch them too).
  const int m = tape.num_outputs();
  const double x[4] = {0.5, -1.25, 2.0, 0.0};
  std::vector<double> v(m), gv(m), jac(4 * size_t(m));
  surf4::PointEvaluator<double>(tape).eval(x, v.data());
  surf4::GradientEvaluator<double>(tape).eval(x, gv.data(), jac.data());
  for (int k = 0; k < m; ++k)
    if (!(v[k] == gv[k] || (std::isnan(v[k]) && std::isnan(gv[k]))))
      fail("point and gradient evaluators disagree on a value");
  const float xf[4] = {0.5f, -1.25f, 2.0f, 0.0f};
  std::vector<float> vf(m);
  surf4::PointEvaluator<float>(tape).eval(xf, vf.data());

  const surf4::Interval box[4] = {{0.25, 0.75}, {-1.5, -1.0}, {1.0, 3.0}, {-0.5, 0.5}};
  std::vector<surf4::Interval> enc(m);
  const bool clipped = surf4::IntervalEvaluator(tape).eval(box, enc.data());
#ifdef SURF4_FUZZ_CHECK_INTERVALS
  for (int k = 0; k < m; ++k) {
    if (std::isnan(enc[k].lo) || std::isnan(enc[k].hi)) fail("interval enclosure with a NaN bound");
    // x lies in the box, so F(x) lies in the enclosure, unless part of the box was clipped to
    // a natural domain (the interval pow takes a > 0 only, where libm's pow(-2, 3) = -8). The
    // point value carries rounding errors the enclosure need not cover: 1e-9 relative slack.
    const double slack = 1e-9 * std::max(1.0, std::abs(v[k]));
    if (!clipped && std::isfinite(v[k]) &&
        !(enc[k].lo - slack <= v[k] && v[k] <= enc[k].hi + slack))
      fail("the point value at a point of the box lies outside the interval enclosure");
  }
#else
  (void)clipped;
#endif
  return 0;
}
