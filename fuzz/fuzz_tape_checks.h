// Shared by the expression fuzz targets (real and complex input): what every tape the compiler
// accepts must satisfy, and the evaluators run on it. With SURF4_FUZZ_CHECK_INTERVALS the
// interval enclosure over a box is also checked against the point value at a point inside it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/eval/gradient_evaluator.h"
#include "core/eval/interval_evaluator.h"
#include "core/eval/point_evaluator.h"
#include "core/expr/compile.h"
#include "core/expr/tape.h"
#include "fuzz/fuzz_temp_file.h"

namespace surf4_fuzz {

// A rejection's caret must point into the text (or just past its end).
inline void check_rejection(const char* target, const surf4::ExprError& e, std::size_t size) {
  if (e.column() < 0 || static_cast<std::size_t>(e.column()) > size) fail(target, "error column out of range");
}

// The tape is well formed: components over 4 variables, every clause reads earlier slots only.
inline void check_tape(const char* target, const surf4::Tape& t) {
  if (t.num_vars != 4 || t.outputs.empty()) fail(target, "accepted map without components");
  const uint32_t first = t.first_clause_slot();
  for (std::size_t i = 0; i < t.clauses.size(); ++i) {
    const surf4::Clause& c = t.clauses[i];
    if (static_cast<int>(c.op) >= surf4::kOpcodeCount) fail(target, "unknown opcode");
    if (c.out != first + i) fail(target, "clause does not write its own slot");
    if (c.a >= c.out || (surf4::arity(c.op) == 2 && c.b >= c.out)) fail(target, "clause reads a later slot");
  }
  for (uint32_t o : t.outputs)
    if (o >= t.num_slots()) fail(target, "output slot out of range");
  for (const surf4::TapeConstant& k : t.constants)
    if (!(k.lo <= k.value && k.value <= k.hi)) fail(target, "constant outside its own enclosure");
}

// Every evaluator runs on what the compiler accepted (sanitizers watch them too); the point and
// gradient evaluators agree on the values.
inline void check_evaluators(const char* target, const surf4::Tape& tape) {
  const int m = tape.num_outputs();
  const double x[4] = {0.5, -1.25, 2.0, 0.0};
  std::vector<double> v(m), gv(m), jac(4 * std::size_t(m));
  surf4::PointEvaluator<double>(tape).eval(x, v.data());
  surf4::GradientEvaluator<double>(tape).eval(x, gv.data(), jac.data());
  for (int k = 0; k < m; ++k)
    if (!(v[k] == gv[k] || (std::isnan(v[k]) && std::isnan(gv[k]))))
      fail(target, "point and gradient evaluators disagree on a value");
  const float xf[4] = {0.5f, -1.25f, 2.0f, 0.0f};
  std::vector<float> vf(m);
  surf4::PointEvaluator<float>(tape).eval(xf, vf.data());

  const surf4::Interval box[4] = {{0.25, 0.75}, {-1.5, -1.0}, {1.0, 3.0}, {-0.5, 0.5}};
  std::vector<surf4::Interval> enc(m);
  const bool clipped = surf4::IntervalEvaluator(tape).eval(box, enc.data());
#ifdef SURF4_FUZZ_CHECK_INTERVALS
  for (int k = 0; k < m; ++k) {
    if (std::isnan(enc[k].lo) || std::isnan(enc[k].hi)) fail(target, "interval enclosure with a NaN bound");
    // x lies in the box, so F(x) lies in the enclosure, unless part of the box was clipped to
    // a natural domain (the interval pow takes a > 0 only, where libm's pow(-2, 3) = -8). The
    // point value carries rounding errors the enclosure need not cover: 1e-9 relative slack.
    const double slack = 1e-9 * std::max(1.0, std::abs(v[k]));
    if (!clipped && std::isfinite(v[k]) && !(enc[k].lo - slack <= v[k] && v[k] <= enc[k].hi + slack))
      fail(target, "the point value at a point of the box lies outside the interval enclosure");
  }
#else
  (void)clipped;
#endif
}

}  // namespace surf4_fuzz
