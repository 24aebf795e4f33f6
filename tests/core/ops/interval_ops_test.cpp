// The interval operations one by one: soundness against 256-bit MPFR values and MPFI ranges on
// 10,000 random boxes per operation, tightness on small boxes, the documented special cases
// (extrema, poles, branch cut, division by intervals containing 0, domains), empties, no NaN.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "core/ops/interval.h"
#include "core/ops/interval_ops_elementary.h"
#include "core/ops/interval_ops_lanes.h"
#include "tests/support/interval_test_oracle.h"

namespace surf4 {
namespace {

using testing::BoxGen;
using testing::Mi;
using testing::Mp;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMax = std::numeric_limits<double>::max();
constexpr double kTiny = std::numeric_limits<double>::denorm_min();
constexpr double kPi = std::numbers::pi;

struct OpSpec {
  Opcode op;
  int32_t imm;
};

std::string label(OpSpec s) {
  std::string l(name(s.op));
  if (s.op == Opcode::PowInt) l.append(" ").append(std::to_string(s.imm));
  return l;
}

// Every operation (PowInt with a spread of exponents).
std::vector<OpSpec> all_ops() {
  std::vector<OpSpec> ops;
  for (int k = 0; k < kOpcodeCount; ++k) {
    const Opcode op = static_cast<Opcode>(k);
    if (op == Opcode::Const || op == Opcode::Var) continue;
    if (op == Opcode::PowInt) {
      for (int32_t n : {-7, -4, -3, -2, -1, 0, 1, 2, 3, 4, 5, 8, 13, 31})
        ops.push_back({op, n});
    } else {
      ops.push_back({op, 0});
    }
  }
  return ops;
}

Interval apply(OpSpec s, Interval a, Interval b, bool& clipped) {
  clipped = false;
  return apply_interval(s.op, a, b, s.imm, clipped);
}

Interval apply(OpSpec s, Interval a, Interval b = Interval()) {
  bool clipped;
  return apply(s, a, b, clipped);
}

bool canonical_form(Interval r) {
  if (std::isnan(r.lo) || std::isnan(r.hi)) return false;
  if (r.empty()) return r.lo == kInf && r.hi == -kInf;
  return r.lo < kInf && r.hi > -kInf;
}

std::string show(Interval v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.17g, %.17g]", v.lo, v.hi);
  return buf;
}

// The second operand's distribution: like the first, plus point integers and small reals for
// pow's exponent.
Interval second_operand(OpSpec s, BoxGen& g) {
  if (s.op == Opcode::Pow) {
    switch (g.pick(4)) {
      case 0: {
        const double n = std::round(g.uniform(-6, 6));
        return {n, n};
      }
      case 1: return g.around(g.uniform(-4, 4), 0.5);
      default: break;
    }
  }
  return g.any();
}

// Counts failures and prints the first few (with the box) instead of flooding the log.
struct Failures {
  int count = 0;
  void add(const std::string& what) {
    if (++count <= 8) ADD_FAILURE() << what;
  }
};

// Soundness of s on (a, b): no NaN, canonical, every exact sample value (256-bit) in the
// natural domain enclosed, clipped set when a sample lies outside the domain, and the tight
// MPFI range (where the oracle has one) enclosed.
void check_sound(OpSpec s, Interval a, Interval b, BoxGen& g, Failures& f) {
  bool clipped;
  const Interval r = apply(s, a, b, clipped);
  const std::string where = label(s) + " a=" + show(a) + " b=" + show(b) + " -> " + show(r);
  if (!canonical_form(r)) return f.add("not canonical: " + where);
  const bool binary = arity(s.op) == 2;
  const std::vector<double> xa = g.samples(a, 3);
  const std::vector<double> xb = binary ? g.samples(b, 3) : std::vector<double>{0.0};
  Mp va, vb, out;
  for (double x : xa) {
    for (double y : xb) {
      mpfr_set_d(va, x + 0.0, MPFR_RNDN);
      mpfr_set_d(vb, y + 0.0, MPFR_RNDN);
      bool in_domain = testing::exact_op(s.op, s.imm, va, vb, out);
      // pow's interval operation: a point integer exponent means the integer power (x^0 = 1
      // everywhere), any other exponent interval drops negative bases.
      if (s.op == Opcode::Pow && testing::point_integer(b))
        in_domain = testing::exact_op(Opcode::PowInt, static_cast<int32_t>(b.lo), va, vb, out);
      else if (s.op == Opcode::Pow && x < 0.0)
        in_domain = false;
      if (in_domain && !testing::encloses(r, out)) {
        char buf[128];
        std::snprintf(buf, sizeof buf, " at (%.17g, %.17g) = %.17g", x, y, mpfr_get_d(out, MPFR_RNDN));
        f.add("sample outside: " + where + buf);
      }
      if (!in_domain && !clipped) {
        char buf[128];
        std::snprintf(buf, sizeof buf, " at (%.17g, %.17g)", x, y);
        f.add("outside the domain but not clipped: " + where + buf);
      }
    }
  }
  Mi ref;
  bool empty;
  if (testing::tight_range(s.op, s.imm, a, b, ref, empty)) {
    if (empty ? !r.empty() : !testing::encloses(r, ref)) {
      Mp l, h;
      mpfi_get_left(l, ref);
      mpfi_get_right(h, ref);
      f.add("misses the MPFI range " + show({mpfr_get_d(l, MPFR_RNDD), mpfr_get_d(h, MPFR_RNDU)}) +
            (empty ? " (empty)" : "") + ": " + where);
    }
  }
}

TEST(IntervalOps, SoundOnTenThousandRandomBoxesPerOperation) {
  for (OpSpec s : all_ops()) {
    BoxGen g(1000 + static_cast<int>(s.op) * 100 + s.imm);
    Failures f;
    for (int i = 0; i < 10000; ++i) {
      const Interval a = g.any();
      const Interval b = arity(s.op) == 2 ? second_operand(s, g) : Interval();
      check_sound(s, a, b, g, f);
    }
    EXPECT_EQ(f.count, 0) << label(s);
  }
}

// Boxes straddling or touching the operation's special points specifically: divisors around
// 0, tan around its poles, atan2 around the branch cut and the origin, pow at base 0.
TEST(IntervalOps, SoundAtSingularities) {
  BoxGen g(77);
  Failures f;
  for (int i = 0; i < 10000; ++i) {
    const double w = g.log_uniform(1e-300, 4.0);
    const Interval near0 = g.pick(3) == 0 ? Interval(0.0, w) : g.pick(2) ? Interval(-w, 0.0) : g.around(0.0, w);
    check_sound({Opcode::Div, 0}, g.any(), near0, g, f);
    const double pole = (2 * (g.pick(40) - 20) + 1) * (kPi / 2);
    check_sound({Opcode::Tan, 0}, g.around(pole, g.log_uniform(1e-16, 1.0)), {}, g, f);
    check_sound({Opcode::Atan2, 0}, near0, g.around(g.uniform(-3, 3), 2.0), g, f);
    check_sound({Opcode::Atan2, 0}, g.around(0.0, w), near0, g, f);
    check_sound({Opcode::Pow, 0}, near0, g.around(g.uniform(-3, 3), 1.0), g, f);
    check_sound({Opcode::PowInt, -g.pick(5) - 1}, near0, {}, g, f);
    check_sound({Opcode::Log, 0}, near0, {}, g, f);
    check_sound({Opcode::Sqrt, 0}, near0, {}, g, f);
  }
  EXPECT_EQ(f.count, 0);
}

// Small boxes away from singularities: the width stays within a small factor of the true
// range's (MPFI at 256 bits), plus a few dozen ulps of the range's magnitude.
TEST(IntervalOps, TightOnSmallBoxes) {
  for (OpSpec s : all_ops()) {
    BoxGen g(5000 + static_cast<int>(s.op) * 100 + s.imm);
    Failures f;
    int compared = 0;
    for (int i = 0; i < 2000; ++i) {
      double c = g.uniform(-10, 10);
      double cb = g.uniform(-10, 10);
      switch (s.op) {
        case Opcode::Sqrt:
        case Opcode::Log: c = g.log_uniform(1e-3, 1e3); break;
        case Opcode::Asin:
        case Opcode::Acos: c = g.uniform(-0.99, 0.99); break;
        case Opcode::Tan: c = g.uniform(-1.5, 1.5); break;
        case Opcode::Div: cb = g.sign() * g.log_uniform(0.1, 10); break;
        case Opcode::Pow: c = g.log_uniform(0.1, 10), cb = g.uniform(-3, 3); break;
        case Opcode::PowInt:
          if (s.imm < 0) c = g.sign() * g.log_uniform(0.1, 10);
          break;
        default: break;
      }
      const double rel = g.log_uniform(1e-9, 1e-3);
      const Interval a(c - std::fabs(c) * rel - rel, c + std::fabs(c) * rel + rel);
      const Interval b(cb - std::fabs(cb) * rel - rel, cb + std::fabs(cb) * rel + rel);
      Mi ref;
      bool empty;
      if (!testing::tight_range(s.op, s.imm, a, b, ref, empty) || empty) continue;
      ++compared;
      const Interval r = apply(s, a, b);
      Mp l, h;
      mpfi_get_left(l, ref);
      mpfi_get_right(h, ref);
      const double mag = std::fmax(std::fabs(mpfr_get_d(l, MPFR_RNDN)), std::fabs(mpfr_get_d(h, MPFR_RNDN)));
      const double allowed = 2.0 * testing::mpfi_width(ref) + 64.0 * mag * 0x1p-52 + 1e-300;
      if (!(r.width() <= allowed))
        f.add(label(s) + " a=" + show(a) + " b=" + show(b) + " -> " + show(r) + " width " +
              std::to_string(r.width()) + " allowed " + std::to_string(allowed));
    }
    EXPECT_GT(compared, 1000) << label(s);
    EXPECT_EQ(f.count, 0) << label(s);
  }
}

// Exactly the interval [lo, hi] up to the outward widening: 16 ulps by default (the arithmetic
// and glibc's functions are widened by at most 8 ulps, our own exp ... cos by 2).
void expect_near(Interval r, double lo, double hi, const char* what, double rel = 16 * 0x1p-52) {
  const double slack_lo = rel * std::fabs(lo) + 1e-300, slack_hi = rel * std::fabs(hi) + 1e-300;
  EXPECT_TRUE(r.lo <= lo && r.lo >= lo - slack_lo && r.hi >= hi && r.hi <= hi + slack_hi)
      << what << ": " << show(r) << " expected about " << show({lo, hi});
}

TEST(IntervalOps, IntegerPowersAreExactInSign) {
  const Interval a(-1, 2);
  for (Interval r : {apply({Opcode::Square, 0}, a), apply({Opcode::PowInt, 2}, a)}) {
    EXPECT_EQ(r.lo, 0.0);
    expect_near(r, 0.0, 4.0, "[-1,2]^2");
  }
  expect_near(apply({Opcode::PowInt, 3}, {-2, 3}), -8, 27, "[-2,3]^3");
  EXPECT_EQ(apply({Opcode::PowInt, 4}, {-2, 3}).lo, 0.0);
  expect_near(apply({Opcode::PowInt, 4}, {-2, 3}), 0, 81, "[-2,3]^4");
  expect_near(apply({Opcode::PowInt, 4}, {-3, -2}), 16, 81, "[-3,-2]^4");
  expect_near(apply({Opcode::PowInt, 5}, {-3, -2}), -243, -32, "[-3,-2]^5");
  expect_near(apply({Opcode::PowInt, -2}, {2, 4}), 1.0 / 16, 1.0 / 4, "[2,4]^-2");
  expect_near(apply({Opcode::PowInt, -1}, {-4, -2}), -0.5, -0.25, "[-4,-2]^-1");
  const Interval r0 = apply({Opcode::PowInt, 0}, {-5, 7});
  EXPECT_EQ(r0.lo, 1.0);
  EXPECT_EQ(r0.hi, 1.0);
  // Negative powers of intervals containing 0: division's semantics, and clipped.
  bool clipped;
  Interval r = apply({Opcode::PowInt, -2}, {-1, 2}, {}, clipped);
  EXPECT_TRUE(clipped);
  EXPECT_LE(r.lo, 0.25);
  EXPECT_GE(r.lo, 0.25 - 1e-15);
  EXPECT_EQ(r.hi, kInf);
  r = apply({Opcode::PowInt, -1}, {-1, 2}, {}, clipped);
  EXPECT_EQ(r.lo, -kInf);
  EXPECT_EQ(r.hi, kInf);
  r = apply({Opcode::PowInt, -3}, {0, 0}, {}, clipped);
  EXPECT_TRUE(r.empty());
  EXPECT_TRUE(clipped);
  // A product of the same interval with itself is not a square; the evaluators map x*x to one.
  expect_near(apply({Opcode::Mul, 0}, a, a), -2, 4, "[-1,2]*[-1,2]");
}

TEST(IntervalOps, SinAndCosReachTheirExtremaExactly) {
  const Interval r = apply({Opcode::Sin, 0}, {0, kPi});
  EXPECT_EQ(r.hi, 1.0);
  EXPECT_TRUE(r.contains(1.0));
  EXPECT_EQ(r.lo, 0.0);  // sin >= 0 on [0, pi]: the widening does not cross 0
  const Interval c = apply({Opcode::Cos, 0}, {-0.5, 0.5});
  EXPECT_EQ(c.hi, 1.0);
  EXPECT_GT(c.lo, 0.87);
  EXPECT_EQ(apply({Opcode::Cos, 0}, {3, 3.5}).lo, -1.0);
  const Interval mono = apply({Opcode::Sin, 0}, {0.1, 0.2});
  expect_near(mono, std::sin(0.1), std::sin(0.2), "sin [0.1, 0.2]", 0x1p-42);
  for (Interval wide : {Interval(-10, 10), Interval(1e300, 2e300), Interval(-kInf, 0), Interval(5, 5 + 2 * kPi)}) {
    const Interval s = apply({Opcode::Sin, 0}, wide), k = apply({Opcode::Cos, 0}, wide);
    EXPECT_EQ(s.lo, -1.0);
    EXPECT_EQ(s.hi, 1.0);
    EXPECT_EQ(k.lo, -1.0);
    EXPECT_EQ(k.hi, 1.0);
  }
  // A large but reducible argument still gets a tight range.
  const double x = 1e6;
  const Interval big = apply({Opcode::Sin, 0}, {x, x});
  EXPECT_LT(big.width(), 1e-12);
  EXPECT_TRUE(big.contains(std::sin(x)));
}

TEST(IntervalOps, TanPolesCoshMinimumAndMonotonePieces) {
  bool clipped;
  Interval r = apply({Opcode::Tan, 0}, {1.5, 1.6}, {}, clipped);
  EXPECT_EQ(r.lo, -kInf);
  EXPECT_EQ(r.hi, kInf);
  EXPECT_TRUE(clipped);
  r = apply({Opcode::Tan, 0}, {0, 1}, {}, clipped);
  EXPECT_FALSE(clipped);
  EXPECT_EQ(r.lo, 0.0);
  expect_near(r, 0.0, std::tan(1.0), "tan [0,1]");
  r = apply({Opcode::Tan, 0}, {2, 4});  // past the pole at pi/2, before 3 pi/2
  expect_near(r, std::tan(2.0), std::tan(4.0), "tan [2,4]");
  r = apply({Opcode::Cosh, 0}, {-1, 2});
  EXPECT_EQ(r.lo, 1.0);
  expect_near(r, 1.0, std::cosh(2.0), "cosh [-1,2]", 0x1p-42);
  expect_near(apply({Opcode::Cosh, 0}, {-3, -2}), std::cosh(2.0), std::cosh(3.0), "cosh [-3,-2]", 0x1p-42);
  expect_near(apply({Opcode::Abs, 0}, {-3, 2}), 0, 3, "abs [-3,2]");
  EXPECT_EQ(apply({Opcode::Abs, 0}, {-3, 2}).lo, 0.0);
  const Interval mn = apply({Opcode::Min, 0}, {-1, 5}, {2, 3}), mx = apply({Opcode::Max, 0}, {-1, 5}, {2, 3});
  EXPECT_EQ(mn.lo, -1.0);
  EXPECT_EQ(mn.hi, 3.0);
  EXPECT_EQ(mx.lo, 2.0);
  EXPECT_EQ(mx.hi, 5.0);
  r = apply({Opcode::Tanh, 0}, {-100, 100});
  EXPECT_EQ(r.lo, -1.0);
  EXPECT_EQ(r.hi, 1.0);
}

TEST(IntervalOps, Atan2BranchCutAndOrigin) {
  const double pi_hi = 0x1.921fb54442d19p+1;
  bool clipped;
  // y straddles 0 with x < 0: the box crosses the cut, so the whole [-pi, pi].
  Interval r = apply({Opcode::Atan2, 0}, {-1, 1}, {-2, -1}, clipped);
  EXPECT_EQ(r.lo, -pi_hi);
  EXPECT_EQ(r.hi, pi_hi);
  EXPECT_FALSE(clipped);
  // y >= 0 with x < 0: continuous up to the cut, where atan2 = pi.
  r = apply({Opcode::Atan2, 0}, {0, 1}, {-2, -1}, clipped);
  EXPECT_TRUE(r.contains(kPi));
  expect_near(r, std::atan2(1.0, -1.0), kPi, "atan2 [0,1] / [-2,-1]");
  // x > 0: no cut, tight.
  r = apply({Opcode::Atan2, 0}, {-1, 1}, {1, 1});
  expect_near(r, -kPi / 4, kPi / 4, "atan2 [-1,1] / 1");
  // The origin is outside the domain: clipped, and skipped as a corner.
  r = apply({Opcode::Atan2, 0}, {0, 1}, {0, 1}, clipped);
  EXPECT_TRUE(clipped);
  EXPECT_GE(r.lo, 0.0);
  expect_near(r, 0, kPi / 2, "atan2 over [0,1]^2");
  r = apply({Opcode::Atan2, 0}, {0, 0}, {0, 0}, clipped);
  EXPECT_TRUE(r.empty());
  EXPECT_TRUE(clipped);
  r = apply({Opcode::Atan2, 0}, {-1, 1}, {-1, 1}, clipped);
  EXPECT_TRUE(clipped);
  EXPECT_EQ(r.lo, -pi_hi);
}

TEST(IntervalOps, DivisionByIntervalsContainingZero) {
  bool clipped;
  Interval r = apply({Opcode::Div, 0}, {1, 2}, {0, 3}, clipped);
  expect_near(r, 1.0 / 3, kInf, "[1,2]/[0,3]");
  EXPECT_TRUE(clipped);
  r = apply({Opcode::Div, 0}, {1, 2}, {-3, 0}, clipped);
  expect_near(r, -kInf, -1.0 / 3, "[1,2]/[-3,0]");
  r = apply({Opcode::Div, 0}, {-2, -1}, {0, 4}, clipped);
  expect_near(r, -kInf, -0.25, "[-2,-1]/[0,4]");
  r = apply({Opcode::Div, 0}, {1, 2}, {-1, 3}, clipped);
  EXPECT_EQ(r.lo, -kInf);
  EXPECT_EQ(r.hi, kInf);
  r = apply({Opcode::Div, 0}, {-1, 2}, {0, 3}, clipped);
  EXPECT_EQ(r.lo, -kInf);
  EXPECT_EQ(r.hi, kInf);
  r = apply({Opcode::Div, 0}, {0, 1}, {0, 1}, clipped);
  EXPECT_EQ(r.lo, 0.0);
  EXPECT_EQ(r.hi, kInf);
  r = apply({Opcode::Div, 0}, {0, 0}, {-1, 1}, clipped);
  EXPECT_EQ(r.lo, 0.0);
  EXPECT_EQ(r.hi, 0.0);
  r = apply({Opcode::Div, 0}, {1, 2}, {0, 0}, clipped);
  EXPECT_TRUE(r.empty());
  EXPECT_TRUE(clipped);
  r = apply({Opcode::Div, 0}, {1, 2}, {-0.0, 4}, clipped);  // a negative zero is still 0
  EXPECT_EQ(r.hi, kInf);
  EXPECT_GT(r.lo, 0.24);
  r = apply({Opcode::Div, 0}, {1, 2}, {2, 4}, clipped);
  EXPECT_FALSE(clipped);
  expect_near(r, 0.25, 1.0, "[1,2]/[2,4]");
  r = apply({Opcode::Div, 0}, {1, kInf}, {1, kInf});  // no inf/inf
  EXPECT_EQ(r.lo, 0.0);
  EXPECT_EQ(r.hi, kInf);
}

TEST(IntervalOps, NaturalDomains) {
  bool clipped;
  Interval r = apply({Opcode::Sqrt, 0}, {-1, 4}, {}, clipped);
  EXPECT_TRUE(clipped);
  EXPECT_EQ(r.lo, 0.0);
  expect_near(r, 0, 2, "sqrt [-1,4]");
  r = apply({Opcode::Sqrt, 0}, {-2, -1}, {}, clipped);
  EXPECT_TRUE(r.empty() && clipped);
  r = apply({Opcode::Sqrt, 0}, {0, 4}, {}, clipped);
  EXPECT_FALSE(clipped);
  r = apply({Opcode::Log, 0}, {0, 1}, {}, clipped);
  EXPECT_TRUE(clipped);
  EXPECT_EQ(r.lo, -kInf);
  EXPECT_EQ(r.hi, 0.0);
  r = apply({Opcode::Log, 0}, {-3, 0}, {}, clipped);
  EXPECT_TRUE(r.empty() && clipped);
  r = apply({Opcode::Asin, 0}, {0.5, 2}, {}, clipped);
  EXPECT_TRUE(clipped);
  expect_near(r, std::asin(0.5), kPi / 2, "asin [0.5, 2]");
  r = apply({Opcode::Acos, 0}, {-3, -1.5}, {}, clipped);
  EXPECT_TRUE(r.empty() && clipped);
  r = apply({Opcode::Acos, 0}, {-1, 1}, {}, clipped);
  EXPECT_FALSE(clipped);
  EXPECT_EQ(r.lo, 0.0);
  EXPECT_GE(r.hi, kPi);
  r = apply({Opcode::Pow, 0}, {-1, 4}, {0.5, 0.5}, clipped);
  EXPECT_TRUE(clipped);
  expect_near(r, 0, 2, "[-1,4]^0.5");
  r = apply({Opcode::Pow, 0}, {-2, -2}, {3, 3}, clipped);
  EXPECT_FALSE(clipped);
  expect_near(r, -8, -8, "pow(-2, 3)");
  r = apply({Opcode::Pow, 0}, {0, 0}, {1, 2}, clipped);
  EXPECT_EQ(r.lo, 0.0);
  EXPECT_EQ(r.hi, 0.0);
  r = apply({Opcode::Pow, 0}, {-2, -1}, {0.5, 1.5}, clipped);
  EXPECT_TRUE(r.empty() && clipped);
  r = apply({Opcode::Pow, 0}, {2, 4}, {-1, 2});
  expect_near(r, 0.25, 16, "[2,4]^[-1,2]");
}

TEST(IntervalOps, OverflowAndHugeMagnitudes) {
  Interval r = apply({Opcode::Exp, 0}, {1e300, 1e300});
  EXPECT_EQ(r.hi, kInf);
  EXPECT_LT(r.lo, kInf);
  EXPECT_GT(r.lo, 1e308);
  r = apply({Opcode::Mul, 0}, {1e308, 1e308}, {10, 10});
  EXPECT_LT(r.lo, kInf);
  EXPECT_EQ(r.hi, kInf);
  r = apply({Opcode::Add, 0}, {kMax, kMax}, {kMax, kMax});
  EXPECT_LT(r.lo, kInf);
  EXPECT_EQ(r.hi, kInf);
  r = apply({Opcode::Exp, 0}, {-1e300, -1e300});
  EXPECT_EQ(r.lo, 0.0);
  EXPECT_GT(r.hi, 0.0);
  // An underflowing product is not claimed to be 0.
  r = apply({Opcode::Mul, 0}, {1e-200, 1e-200}, {-1e-200, -1e-200});
  EXPECT_LT(r.lo, 0.0);
  EXPECT_LE(r.hi, 0.0);
  r = apply({Opcode::Mul, 0}, {kTiny, kTiny}, {0.5, 0.5});
  EXPECT_LE(r.lo, 0.0);
  EXPECT_GT(r.hi, 0.0);
}

// Every operation on every pair of awkward operands: never a NaN bound, always canonical, and
// an empty operand gives empty without a clip.
TEST(IntervalOps, NeverNaNAndEmptiesPropagate) {
  const std::vector<Interval> specials = {
      Interval::make_empty(), Interval::whole(), {0, 0}, {-0.0, 0.0}, {-kInf, 0}, {0, kInf},
      {-kInf, -1}, {1, kInf}, {kMax, kMax}, {-kMax, -kMax}, {-kMax, kMax}, {kTiny, kTiny},
      {-kTiny, kTiny}, {-1, 1}, {1e308, 1e308}, {-1e-310, 0}, {kPi / 2, kPi / 2}, {-1, -1},
      {kNaN, 1}, {0, kNaN}, {2, 1}, {kInf, kInf}, {-kInf, -kInf}};
  int failures = 0;
  for (OpSpec s : all_ops()) {
    for (Interval a : specials) {
      for (Interval b : specials) {
        bool clipped;
        const Interval r = apply(s, a, b, clipped);
        if (!canonical_form(r) && ++failures <= 8)
          ADD_FAILURE() << label(s) << " " << show(a) << " " << show(b) << " -> " << show(r);
        const bool some_empty = canonical(a).empty() || (arity(s.op) == 2 && canonical(b).empty());
        if (some_empty && (!r.empty() || clipped) && ++failures <= 8)
          ADD_FAILURE() << "empty operand: " << label(s) << " " << show(a) << " " << show(b) << " -> " << show(r);
      }
    }
  }
  EXPECT_EQ(failures, 0);
}

// The constants the error analysis of interval_ops_elementary.h rests on.
TEST(IntervalOps, ElementaryConstantsAreWhatTheErrorBoundsAssume) {
  namespace el = ivl::elem;
  auto low_bits_zero = [](double c, int bits) {
    return (std::bit_cast<uint64_t>(c) & ((uint64_t{1} << bits) - 1)) == 0;
  };
  EXPECT_TRUE(low_bits_zero(el::kC1, 20));      // k * kC1 exact for |k| < 2^20
  EXPECT_TRUE(low_bits_zero(el::kC2, 20));
  EXPECT_TRUE(low_bits_zero(el::kLn2Hi, 11));   // k * kLn2Hi exact for |k| < 2^11
  EXPECT_TRUE(low_bits_zero(el::kLn2Mid, 11));  // k * kLn2Mid too
  Mp pi, t, c;
  mpfr_const_pi(pi, MPFR_RNDN);
  mpfr_div_ui(t, pi, 2, MPFR_RNDN);  // pi/2 - C1 - C2 - C3
  for (double k : {el::kC1, el::kC2, el::kC3}) mpfr_sub_d(t, t, k, MPFR_RNDN);
  EXPECT_LT(std::fabs(mpfr_get_d(t, MPFR_RNDN)), 1.1e-37);
  mpfr_const_log2(t, MPFR_RNDN);
  for (double k : {el::kLn2Hi, el::kLn2Mid, el::kLn2Lo}) mpfr_sub_d(t, t, k, MPFR_RNDN);
  EXPECT_LT(std::fabs(mpfr_get_d(t, MPFR_RNDN)), 8e-40);
  // The pi enclosures of the trigonometric kernels.
  EXPECT_GT(mpfr_cmp_d(pi, ivl::kPiLo), 0);
  EXPECT_LT(mpfr_cmp_d(pi, ivl::kPiHi), 0);
  mpfr_div_ui(c, pi, 2, MPFR_RNDN);
  EXPECT_GT(mpfr_cmp_d(c, ivl::kHalfPiLo), 0);
  EXPECT_LT(mpfr_cmp_d(c, ivl::kHalfPiHi), 0);
  // 1/ln2 and 2/pi only pick k: any double near them works, but they are the nearest.
  mpfr_ui_div(t, 2, pi, MPFR_RNDN);
  EXPECT_EQ(mpfr_get_d(t, MPFR_RNDN), el::kTwoOverPi);
  mpfr_const_log2(t, MPFR_RNDN);
  mpfr_ui_div(t, 1, t, MPFR_RNDN);
  EXPECT_EQ(mpfr_get_d(t, MPFR_RNDN), el::kInvLn2);
  // Two ulp steps cover the claimed error with the margin the analysis needs.
  EXPECT_LE(el::kElemErrUlps + 0.01, el::kElemSteps * (1 - 0x1p-52));
  EXPECT_LE(el::kTanErrUlps + 0.01, el::kTanSteps * (1 - 0x1p-52));
}

// step_down/step_up move by exactly n doubles, through the subnormals and zero (both zeros
// count as one), and saturate at the infinities they move towards.
TEST(IntervalOps, UlpStepsAreExact) {
  namespace el = ivl::elem;
  for (double q : {1.0, -1.0, 1.5, 0x1p-1022, -0x1p-1022, kTiny, -kTiny, 3 * kTiny, 0.0, -0.0, kMax, -kMax,
                   0x1.fffffffffffffp+0, 1e300, -1e-310, std::nextafter(kMax, 0.0)}) {
    for (int n = 1; n <= 9; ++n) {
      double down = q == 0.0 ? -0.0 : q, up = q == 0.0 ? 0.0 : q;  // the zero of the right side
      for (int i = 0; i < n; ++i) down = std::nextafter(down, -kInf), up = std::nextafter(up, kInf);
      if (down == 0.0) down = 0.0;
      if (up == 0.0) up = 0.0;
      EXPECT_EQ(el::step_down(q, n), down) << q << " " << n;
      EXPECT_EQ(el::step_up(q, n), up) << q << " " << n;
    }
  }
  EXPECT_EQ(el::step_down(-kInf, 2), -kInf);
  EXPECT_EQ(el::step_up(kInf, 2), kInf);
  EXPECT_EQ(el::step_down(-kMax, 1), -kInf);
  EXPECT_EQ(el::step_up(kMax, 3), kInf);
  // An overflowed lower bound (+inf) comes back finite: +inf counts as the double after DBL_MAX.
  EXPECT_EQ(el::step_down(kInf, 1), kMax);
  EXPECT_EQ(el::step_down(kInf, 2), std::nextafter(kMax, 0.0));
  EXPECT_EQ(el::step_up(-kInf, 1), -kMax);
}

// The branch-free elementary kernels against MPFR on n arguments across every binade each is
// defined on: the once-rounded double-double y is within kElemErrUlps * 2^-53 |y| of the exact
// value (besides sin and cos's reduction error and, for a subnormal exp, the final scaling's
// 2^-1075), and the bounds made from it enclose the exact value. Prints the worst error seen.
void check_elementary_kernels(int n, uint64_t seed) {
  namespace el = ivl::elem;
  BoxGen g(seed);
  Mp x, ref, diff, half;
  double worst[7] = {};
  int failures = 0;
  const char* names[7] = {"exp", "sinh", "cosh", "sin", "cos", "log", "tan"};
  for (int i = 0; i < n; ++i) {
    const int which = i % 7;
    double v;
    switch (g.pick(5)) {
      case 0: v = g.uniform(-1, 1); break;
      case 1: v = g.uniform(-40, 40); break;
      case 2: v = g.sign() * g.log_uniform(1e-300, 2e6); break;
      case 3: v = g.uniform(-750, 712); break;
      default:  // near the zeros of sin and cos
        v = std::round(g.uniform(-6.6e5, 6.6e5)) * (kPi / 2) * (1 + g.uniform(-1e-15, 1e-15));
        break;
    }
    if (which == 5) {  // log: every binade, subnormals included, and near 1
      v = g.pick(3) ? g.log_uniform(5e-324, 1.7e308) : 1.0 + g.sign() * g.log_uniform(1e-16, 0.5);
      if (g.pick(50) == 0) v = std::nextafter(1.0, g.pick(2) ? 0.0 : 2.0);
    }
    mpfr_set_d(x, v, MPFR_RNDN);
    el::Dd d{0.0, 0.0};
    double err = 0.0, y, lo, hi;
    if (which == 0) {
      mpfr_exp(ref, x, MPFR_RNDN);
      y = el::exp_approx(v);
      lo = el::step_down(std::fmin(y, kMax), el::kElemSteps), hi = el::step_up(y, el::kElemSteps);
    } else {
      if ((which == 3 || which == 4) && std::fabs(v) > el::kTrigMaxArg) continue;
      switch (which) {
        case 1: mpfr_sinh(ref, x, MPFR_RNDN), d = el::sinh_dd(el::half_exps(v), v); break;
        case 2: mpfr_cosh(ref, x, MPFR_RNDN), d = el::cosh_dd(el::half_exps(v)); break;
        case 5: mpfr_log(ref, x, MPFR_RNDN), d = el::log_dd(v); break;
        case 6:
          if (std::fabs(v) > el::kTrigMaxArg) continue;
          mpfr_tan(ref, x, MPFR_RNDN), d = el::tan_dd(v, &err);
          break;
        default: {
          el::Dd s, c;
          el::sincos_dd(v, &s, &c, &err);
          which == 3 ? mpfr_sin(ref, x, MPFR_RNDN) : mpfr_cos(ref, x, MPFR_RNDN);
          d = which == 3 ? s : c;
        }
      }
      y = d.h + d.l;
      lo = el::enclose_down(d, err), hi = el::enclose_up(d, err);
      if (which == 6) {
        lo = el::step_down(d.h + (d.l - err), el::kTanSteps);
        hi = el::step_up(d.h + (d.l + err), el::kTanSteps);
      }
    }
    if (!(mpfr_cmp_d(ref, lo) >= 0 && mpfr_cmp_d(ref, hi) <= 0) && ++failures <= 5)
      ADD_FAILURE() << names[which] << " at " << v << ": [" << lo << ", " << hi << "] misses the value";
    if (std::isinf(y) || y == 0.0 || mpfr_inf_p(ref)) continue;
    // (|ref - y| - err - sub) / (2^-53 |y|), in MPFR: 2^-1075 and 2^-53 |y| may not be doubles.
    mpfr_sub_d(diff, ref, y, MPFR_RNDN);
    mpfr_abs(diff, diff, MPFR_RNDN);
    mpfr_sub_d(diff, diff, err, MPFR_RNDN);
    if (std::fabs(y) < 0x1p-1022) {
      mpfr_set_ui_2exp(half, 1, -1075, MPFR_RNDN);
      mpfr_sub(diff, diff, half, MPFR_RNDN);
    }
    mpfr_div_d(diff, diff, std::fabs(y), MPFR_RNDN);
    mpfr_mul_2ui(diff, diff, 53, MPFR_RNDN);
    const double units = mpfr_get_d(diff, MPFR_RNDN);
    worst[which] = std::fmax(worst[which], units);
    const double claimed = which == 6 ? el::kTanErrUlps : el::kElemErrUlps;
    if (!(units <= claimed) && ++failures <= 5)
      ADD_FAILURE() << names[which] << " at " << v << ": error " << units << " x 2^-53 |y| > " << claimed;
  }
  std::printf("worst error over %d arguments, in 2^-53 |y| (claimed %.2f, tan %.2f):", n, el::kElemErrUlps,
              el::kTanErrUlps);
  for (int k = 0; k < 7; ++k) std::printf(" %s %.3f", names[k], worst[k]);
  std::printf("\n");
  EXPECT_EQ(failures, 0);
}

TEST(IntervalOps, ElementaryKernelsMeetTheirErrorBounds) { check_elementary_kernels(70000, 31); }

// The same on 10^6 arguments per function (15-70 s, by the machine's load): run with
// --gtest_also_run_disabled_tests --gtest_filter='*ElementaryKernelsOnMillions*'.
TEST(IntervalOps, DISABLED_ElementaryKernelsOnMillionsOfArguments) { check_elementary_kernels(7000000, 32); }

// sin with cos, and sinh with cosh, computed together give the bits of each alone, in the
// batched loops (reducible and glibc lanes mixed) and for one box.
TEST(IntervalOps, FusedPairsEqualTheOperationsAlone) {
  BoxGen g(41);
  constexpr int kCount = 300;
  std::vector<double> lo(kCount), hi(kCount), l1(kCount), h1(kCount), l2(kCount), h2(kCount);
  std::vector<double> r1l(kCount), r1h(kCount), r2l(kCount), r2h(kCount);
  std::vector<uint8_t> clip(kCount, 0);
  for (int i = 0; i < kCount; ++i) {
    const Interval a = canonical(i % 7 == 0 ? g.around(g.sign() * g.log_uniform(1e5, 1e13), 10.0) : g.any());
    lo[i] = a.lo, hi[i] = a.hi;
  }
  auto same = [](double x, double y) { return std::bit_cast<uint64_t>(x) == std::bit_cast<uint64_t>(y); };
  for (auto [first, second] : {std::pair{Opcode::Sin, Opcode::Cos}, std::pair{Opcode::Sinh, Opcode::Cosh}}) {
    ivl::pair(first, kCount, {lo.data(), hi.data(), nullptr, nullptr, l1.data(), h1.data()}, l2.data(), h2.data());
    ivl::run(first, 0, kCount, {lo.data(), hi.data(), nullptr, nullptr, r1l.data(), r1h.data()}, clip.data());
    ivl::run(second, 0, kCount, {lo.data(), hi.data(), nullptr, nullptr, r2l.data(), r2h.data()}, clip.data());
    int mismatches = 0;
    for (int i = 0; i < kCount; ++i) {
      Interval o1, o2;
      ivl::pair_one(first, {lo[i], hi[i]}, o1, o2);
      const bool ok = same(l1[i], r1l[i]) && same(h1[i], r1h[i]) && same(l2[i], r2l[i]) && same(h2[i], r2h[i]) &&
                      same(o1.lo, l1[i]) && same(o1.hi, h1[i]) && same(o2.lo, l2[i]) && same(o2.hi, h2[i]);
      if (!ok && ++mismatches <= 5) ADD_FAILURE() << name(first) << " pair differs on " << show({lo[i], hi[i]});
    }
    EXPECT_EQ(mismatches, 0);
  }
}

TEST(IntervalOps, CanonicalMapsInvalidPairsToEmpty) {
  EXPECT_TRUE(canonical({kNaN, 0}).empty());
  EXPECT_TRUE(canonical({3, 2}).empty());
  EXPECT_TRUE(canonical({kInf, kInf}).empty());
  EXPECT_TRUE(canonical({-kInf, -kInf}).empty());
  const Interval v = canonical({-kInf, 2});
  EXPECT_EQ(v.lo, -kInf);
  EXPECT_EQ(v.hi, 2.0);
  EXPECT_EQ(canonical(Interval::make_empty()).lo, kInf);
}

}  // namespace
}  // namespace surf4
