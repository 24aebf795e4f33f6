// The interval evaluators on whole expressions: the presets of docs/DESIGN.md §8 (compiled) and
// hand-built tapes that use every operation, checked against 256-bit MPFR samples and the MPFI
// natural extension, for tightness on small boxes — a typed suite run on every interval
// evaluator backend (tests/support/eval_backends.h) — and batched against single bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "core/eval/interval_evaluator.h"
#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "tests/support/eval_backends.h"
#include "tests/support/interval_test_oracle.h"
#include "tests/support/point_test_support.h"

namespace surf4 {
namespace {

using testing::BoxGen;
using testing::Mi;
using testing::Mp;
using testing::TapeBuilder;

// Tapes with every operation, domain edges included (sqrt, log, asin, acos, pow, division,
// tan, atan2, negative powers), built by hand so they do not depend on the parser.
std::vector<Tape> all_op_tapes() {
  std::vector<Tape> tapes;
  {
    TapeBuilder b(4);
    auto x = b.var(0), y = b.var(1), z = b.var(2), w = b.var(3);
    auto f1 = b.op(Opcode::Sub,
                   b.op(Opcode::Add, b.op(Opcode::Sqrt, x), b.op(Opcode::Mul, b.op(Opcode::Log, y), b.op(Opcode::Asin, z))),
                   b.op(Opcode::Acos, w));
    auto f2 = b.op(Opcode::Div, b.op(Opcode::Pow, x, b.constant(2.5)), b.op(Opcode::Sub, z, w));
    tapes.push_back(b.build({f1, f2}));
  }
  {
    TapeBuilder b(4);
    auto x = b.var(0), y = b.var(1), z = b.var(2), w = b.var(3);
    auto f1 = b.op(Opcode::Add, b.op(Opcode::Mul, b.op(Opcode::Atan2, y, x), b.op(Opcode::Tanh, z)),
                   b.op(Opcode::Div, b.op(Opcode::Cosh, w), b.op(Opcode::Sinh, x)));
    auto f2 = b.op(Opcode::Sub, b.op(Opcode::Min, b.op(Opcode::Abs, x), b.op(Opcode::PowInt, y, 3)),
                   b.op(Opcode::Max, b.op(Opcode::Exp, z), b.op(Opcode::PowInt, w, -2)));
    tapes.push_back(b.build({f1, f2}));
  }
  {
    TapeBuilder b(4);
    auto x = b.var(0), y = b.var(1), z = b.var(2), w = b.var(3);
    auto f1 = b.op(Opcode::Add, b.op(Opcode::Sin, b.op(Opcode::Mul, x, y)),
                   b.op(Opcode::Mul, b.op(Opcode::Cos, b.op(Opcode::Sub, z, w)), b.op(Opcode::Tan, x)));
    auto f2 = b.op(Opcode::Add,
                   b.op(Opcode::Sub, b.op(Opcode::PowInt, x, 5), b.op(Opcode::Mul, b.constant(3), b.op(Opcode::PowInt, y, 4))),
                   b.op(Opcode::PowInt, z, -1));
    auto f3 = b.op(Opcode::Neg, b.op(Opcode::Atan, b.op(Opcode::Mul, w, w)));  // w*w: a square
    tapes.push_back(b.build({f1, f2, f3}));
  }
  {
    TapeBuilder b(3);  // three variables; an output that is a variable; pow of a point integer
    auto x = b.var(0), y = b.var(1), z = b.var(2);
    auto base = b.op(Opcode::Add, b.op(Opcode::Square, x), b.constant(0.5));
    auto f1 = b.op(Opcode::Pow, base, y);
    auto f2 = b.op(Opcode::Pow, z, b.constant(3));
    auto f3 = b.op(Opcode::Sqrt, b.op(Opcode::Add, b.op(Opcode::Square, x), b.op(Opcode::Square, y)));
    tapes.push_back(b.build({f1, f2, f3, z}));
  }
  return tapes;
}

std::vector<Tape> preset_tapes() {
  std::vector<Tape> tapes;
  for (const Preset& p : presets()) tapes.push_back(compile_map(p.map, 4));
  return tapes;
}

// A box inside [-2,2]^n like the explorer's cells (sides 4/2^k), or a random one in [-3,3]^n,
// or with a point side.
std::vector<Interval> random_box(BoxGen& g, int n) {
  std::vector<Interval> box(n);
  const int kind = g.pick(3);
  for (int v = 0; v < n; ++v) {
    if (kind == 0) {
      const double side = 4.0 / (1 << g.pick(12));
      const double lo = -2.0 + side * g.pick(static_cast<int>(4.0 / side));
      box[v] = {lo, lo + side};
    } else if (kind == 1) {
      const double a = g.uniform(-3, 3), b = g.uniform(-3, 3);
      box[v] = {std::fmin(a, b), std::fmax(a, b)};
    } else {
      box[v] = g.around(g.uniform(-2.5, 2.5), g.log_uniform(1e-12, 1.0));
    }
  }
  return box;
}

// Whether every exact value of F at sample points of the box (constants anywhere in their
// enclosures) lies in the enclosure, and every sample outside F's domain was flagged.
void check_samples(const Tape& t, const std::vector<Interval>& box, const std::vector<Interval>& out,
                   bool clipped, BoxGen& g, int& failures, const std::string& what) {
  testing::MpfrJacobian ref(t);
  const int n = t.num_vars;
  std::vector<double> x(n);
  for (int s = 0; s < 6; ++s) {
    for (int v = 0; v < n; ++v) {
      const Interval b = box[v];
      x[v] = s == 0 ? b.lo : s == 1 ? b.hi : s == 2 ? (g.pick(2) ? b.lo : b.hi) : b.lo + (b.hi - b.lo) * g.uniform(0, 1);
      x[v] = std::fmin(std::fmax(x[v], b.lo), b.hi);
    }
    for (int pick = 0; pick < 3; ++pick) {
      if (ref.eval(x.data(), pick) == testing::MpfrJacobian::kOutside) {
        if (!clipped && ++failures <= 5) ADD_FAILURE() << what << ": a sample outside the domain, not clipped";
        break;  // outside the domain for every constant pick alike
      }
      for (int k = 0; k < t.num_outputs(); ++k) {
        if (!testing::encloses(out[k], ref.value(k)) && ++failures <= 5)
          ADD_FAILURE() << what << ": F" << k << " = " << mpfr_get_d(ref.value(k), MPFR_RNDN)
                        << " at a sample, enclosure [" << out[k].lo << ", " << out[k].hi << "]";
      }
    }
  }
}

std::string show_box(const std::vector<Interval>& box) {
  std::string s;
  char buf[80];
  for (const Interval& v : box) {
    std::snprintf(buf, sizeof buf, "[%.17g, %.17g] ", v.lo, v.hi);
    s += buf;
  }
  return s;
}

// The soundness suite, run on every interval evaluator backend: a new backend is one adapter
// in tests/support/eval_backends.h and one entry here.
template <typename Backend>
class IntervalSoundness : public ::testing::Test {
 protected:
  // Evaluates `boxes` on the backend; `check` sees each box with its enclosures and clip flag.
  template <class Check>
  static void run(const Tape& t, const std::vector<std::vector<Interval>>& boxes, Check check) {
    Backend backend(t);
    const int n = t.num_vars, m = t.num_outputs();
    std::vector<Interval> flat, out(boxes.size() * m);
    for (const auto& b : boxes) flat.insert(flat.end(), b.begin(), b.begin() + n);
    std::unique_ptr<bool[]> clipped(new bool[boxes.size()]);
    backend.eval(static_cast<int>(boxes.size()), flat.data(), out.data(), clipped.get());
    for (size_t i = 0; i < boxes.size(); ++i)
      check(boxes[i], std::vector<Interval>(out.begin() + i * m, out.begin() + (i + 1) * m), clipped[i]);
  }
  // One box.
  static bool eval(const Tape& t, std::vector<Interval> box, Interval* out) {
    Backend backend(t);
    bool clipped = false;
    backend.eval(1, box.data(), out, &clipped);
    return clipped;
  }
};
using IntervalBackends = ::testing::Types<testing::SingleIntervalBackend, testing::BatchIntervalBackend>;
TYPED_TEST_SUITE(IntervalSoundness, IntervalBackends, testing::EvalBackendName);

TYPED_TEST(IntervalSoundness, PresetsAreSound) {
  BoxGen g(11);
  int failures = 0;
  const std::vector<Tape> tapes = preset_tapes();
  for (size_t p = 0; p < tapes.size(); ++p) {
    const Tape& t = tapes[p];
    std::vector<std::vector<Interval>> boxes;
    for (int i = 0; i < 1000; ++i) boxes.push_back(random_box(g, t.num_vars));
    const std::string what(presets()[p].name);
    TestFixture::run(t, boxes, [&](const std::vector<Interval>& box, const std::vector<Interval>& out, bool clipped) {
      EXPECT_FALSE(clipped) << what;  // the presets are defined everywhere
      check_samples(t, box, out, clipped, g, failures, what + " " + show_box(box));
    });
  }
  EXPECT_EQ(failures, 0);
}

TYPED_TEST(IntervalSoundness, EveryOperationComposedIsSound) {
  BoxGen g(12);
  int failures = 0, clipped_boxes = 0, empty_outputs = 0;
  for (const Tape& t : all_op_tapes()) {
    std::vector<std::vector<Interval>> boxes;
    for (int i = 0; i < 2500; ++i) boxes.push_back(random_box(g, t.num_vars));
    TestFixture::run(t, boxes, [&](const std::vector<Interval>& box, const std::vector<Interval>& out, bool clipped) {
      clipped_boxes += clipped;
      for (const Interval& o : out) {
        EXPECT_FALSE(std::isnan(o.lo) || std::isnan(o.hi));
        empty_outputs += o.empty();
      }
      check_samples(t, box, out, clipped, g, failures, t.to_string() + show_box(box));
    });
  }
  EXPECT_EQ(failures, 0);
  // The boxes do reach outside the domains, and whole components become empty.
  EXPECT_GT(clipped_boxes, 1000);
  EXPECT_GT(empty_outputs, 100);
}

// Boxes through both evaluators: the batched results (in batches of varying sizes) must equal
// the single ones bit for bit, clip flags too.
int batched_mismatches(const Tape& t, const std::vector<std::vector<Interval>>& boxes) {
  testing::SingleIntervalBackend single(t);
  testing::BatchIntervalBackend batch(t);
  const int n = t.num_vars, m = t.num_outputs();
  std::vector<Interval> flat, a(boxes.size() * m), b(boxes.size() * m);
  for (const auto& box : boxes) flat.insert(flat.end(), box.begin(), box.begin() + n);
  std::unique_ptr<bool[]> ca(new bool[boxes.size()]), cb(new bool[boxes.size()]);
  single.eval(static_cast<int>(boxes.size()), flat.data(), a.data(), ca.get());
  batch.eval(static_cast<int>(boxes.size()), flat.data(), b.data(), cb.get());
  int mismatches = 0;
  for (size_t i = 0; i < boxes.size(); ++i) {
    bool same = ca[i] == cb[i];
    for (int k = 0; k < m; ++k)
      same = same && std::memcmp(&a[i * m + k].lo, &b[i * m + k].lo, sizeof(double)) == 0 &&
             std::memcmp(&a[i * m + k].hi, &b[i * m + k].hi, sizeof(double)) == 0;
    if (!same && ++mismatches <= 5) ADD_FAILURE() << "batched differs from single on " << show_box(boxes[i]);
  }
  return mismatches;
}

TEST(BatchIntervalEvaluator, EqualsSingleBitForBitOnPresetsAndEveryOperation) {
  BoxGen g(14);
  int mismatches = 0;
  std::vector<Tape> tapes = preset_tapes();
  for (Tape& t : all_op_tapes()) tapes.push_back(std::move(t));
  for (const Tape& t : tapes) {
    std::vector<std::vector<Interval>> boxes;
    for (int i = 0; i < 2000; ++i) boxes.push_back(random_box(g, t.num_vars));
    mismatches += batched_mismatches(t, boxes);
  }
  EXPECT_EQ(mismatches, 0);
}

// The MPFI natural extension of the same tape (x*x as a square, like the evaluators): ours,
// rounded outward at every step, contains it; on small boxes ours is barely wider.
bool mpfi_tape(const Tape& t, const std::vector<Interval>& box, std::vector<Mi>& slots) {
  for (int v = 0; v < t.num_vars; ++v) mpfi_interv_d(slots[v], box[v].lo, box[v].hi);
  for (size_t k = 0; k < t.constants.size(); ++k)
    mpfi_interv_d(slots[t.first_constant_slot() + k], t.constants[k].lo, t.constants[k].hi);
  for (const Clause& c : t.clauses) {
    mpfi_ptr o = slots[c.out], a = slots[c.a], b = slots[c.b];
    switch (c.op) {
      case Opcode::Neg: mpfi_neg(o, a); break;
      case Opcode::Add: mpfi_add(o, a, b); break;
      case Opcode::Sub: mpfi_sub(o, a, b); break;
      case Opcode::Mul: c.a == c.b ? mpfi_sqr(o, a) : mpfi_mul(o, a, b); break;
      case Opcode::Square: mpfi_sqr(o, a); break;
      case Opcode::PowInt: {  // monotone pieces, like the tight oracle
        if (c.imm < 0) return false;
        Mp l, h, lo, hi;
        mpfi_get_left(l, a);
        mpfi_get_right(h, a);
        const bool even = c.imm % 2 == 0, straddle = mpfr_sgn(l.v) < 0 && mpfr_sgn(h.v) > 0;
        if (even && mpfr_sgn(h.v) <= 0) {  // a <= 0: x^n decreasing
          mpfr_pow_si(lo, h, c.imm, MPFR_RNDD);
          mpfr_pow_si(hi, l, c.imm, MPFR_RNDU);
        } else if (even && straddle) {
          mpfr_abs(l, l, MPFR_RNDN);
          mpfr_max(h, l, h, MPFR_RNDN);
          mpfr_set_zero(lo, 1);
          mpfr_pow_si(hi, h, c.imm, MPFR_RNDU);
        } else {
          mpfr_pow_si(lo, l, c.imm, MPFR_RNDD);
          mpfr_pow_si(hi, h, c.imm, MPFR_RNDU);
        }
        mpfi_interv_fr(o, lo, hi);
        break;
      }
      case Opcode::Exp: mpfi_exp(o, a); break;
      case Opcode::Sin: mpfi_sin(o, a); break;
      case Opcode::Cos: mpfi_cos(o, a); break;
      case Opcode::Sinh: mpfi_sinh(o, a); break;
      case Opcode::Cosh: mpfi_cosh(o, a); break;
      default: return false;
    }
  }
  return true;
}

TYPED_TEST(IntervalSoundness, PresetsContainTheNaturalExtensionAndAreTightOnSmallBoxes) {
  BoxGen g(13);
  int failures = 0, compared = 0;
  const std::vector<Tape> tapes = preset_tapes();
  for (size_t p = 0; p < tapes.size(); ++p) {
    const Tape& t = tapes[p];
    std::vector<Mi> slots(t.num_slots());
    std::vector<Interval> out(t.num_outputs());
    for (int i = 0; i < 500; ++i) {
      std::vector<Interval> box(t.num_vars);
      const bool small = i % 2 == 0;
      for (Interval& v : box) {
        const double c = g.uniform(-2, 2), r = small ? g.log_uniform(1e-9, 1e-4) : g.log_uniform(1e-4, 2.0);
        v = {c - r, c + r};
      }
      if (!mpfi_tape(t, box, slots)) continue;
      TestFixture::eval(t, box, out.data());
      for (int k = 0; k < t.num_outputs(); ++k) {
        mpfi_srcptr ref = slots[t.outputs[k]];
        ++compared;
        if (!testing::encloses(out[k], ref) && ++failures <= 5)
          ADD_FAILURE() << presets()[p].name << " misses the natural extension on " << show_box(box);
        const double w = testing::mpfi_width(ref);
        Mp l;
        mpfi_get_left(l, ref);
        const double mag = std::fabs(mpfr_get_d(l, MPFR_RNDN)) + w;
        if (small && !(out[k].width() <= 1.01 * w + 1e-13 * (1.0 + mag)) && ++failures <= 5)
          ADD_FAILURE() << presets()[p].name << " F" << k << " width " << out[k].width() << " vs " << w
                        << " on " << show_box(box);
      }
    }
  }
  EXPECT_EQ(failures, 0);
  EXPECT_GT(compared, 10000);
}

TYPED_TEST(IntervalSoundness, SquareOfSumAndEmptyComponents) {
  // x*x over [-1,2] is a square: [0,4], not [-2,4].
  Tape sq = compile_map("x*x, x*y", 2);
  Interval out[2];
  EXPECT_FALSE(TestFixture::eval(sq, {{-1, 2}, {-1, 2}}, out));
  EXPECT_EQ(out[0].lo, 0.0);
  EXPECT_LE(out[0].hi, 4.0 + 1e-14);
  EXPECT_LE(out[1].lo, -2.0);
  // sqrt of a negative box empties that component only, and reports the clip.
  Tape t = compile_map("sqrt(x) + y, y", 2);
  EXPECT_TRUE(TestFixture::eval(t, {{-3, -1}, {0, 1}}, out));
  EXPECT_TRUE(out[0].empty());
  EXPECT_FALSE(out[1].empty());
  // A NaN or inverted box side is an empty box: every component that uses it is empty.
  TestFixture::eval(t, {{std::nan(""), 1}, {0, 1}}, out);
  EXPECT_TRUE(out[0].empty());
  EXPECT_EQ(out[1].lo, 0.0);
}

TEST(IntervalEvaluator, RejectsMalformedTapes) {
  Tape t = compile_map("x + y, x", 2);
  Tape bad = t;
  bad.clauses[0].a = bad.clauses[0].out;  // reads its own slot
  EXPECT_THROW(IntervalEvaluator{bad}, std::invalid_argument);
  bad = t;
  bad.outputs.push_back(1000);
  EXPECT_THROW(BatchIntervalEvaluator{bad}, std::invalid_argument);
  BatchIntervalEvaluator be(t);
  EXPECT_THROW(be.eval(BatchIntervalEvaluator::kMaxBatch + 1, nullptr, nullptr, nullptr, nullptr),
               std::invalid_argument);
}

}  // namespace
}  // namespace surf4
