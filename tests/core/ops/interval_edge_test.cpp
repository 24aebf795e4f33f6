// IEEE 1788-style edge vectors for every interval operation, checked against MPFR/MPFI: every
// interval whose endpoints are drawn from signed zeros, subnormals, the normal range's ends,
// integers and their neighbours (the exponents where pow and powi change behaviour), values
// near exp's overflow and underflow, pi/2 and infinities. Then the tightness of each operation
// in ulps over the correctly rounded enclosure (MPFI's range rounded outward to doubles).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "core/ops/interval.h"
#include "tests/support/interval_test_oracle.h"

namespace surf4 {
namespace {

using testing::BoxGen;
using testing::Mi;
using testing::Mp;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMax = std::numeric_limits<double>::max();
constexpr double kTiny = std::numeric_limits<double>::denorm_min();
constexpr double kMinNormal = std::numeric_limits<double>::min();
constexpr double kEps = std::numeric_limits<double>::epsilon();

struct OpSpec {
  Opcode op;
  int32_t imm;
};

std::string label(OpSpec s) {
  std::string l(name(s.op));
  if (s.op == Opcode::PowInt) l.append(" ").append(std::to_string(s.imm));
  return l;
}

std::vector<OpSpec> ops_of_arity(int n) {
  std::vector<OpSpec> ops;
  for (int k = 0; k < kOpcodeCount; ++k) {
    const Opcode op = static_cast<Opcode>(k);
    if (op == Opcode::Const || op == Opcode::Var || arity(op) != n) continue;
    if (op == Opcode::PowInt) {
      for (int32_t e : {-3, -2, -1, 0, 1, 2, 3, 4, 7}) ops.push_back({op, e});
    } else {
      ops.push_back({op, 0});
    }
  }
  return ops;
}

std::string show(Interval v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%a, %a]", v.lo, v.hi);
  return buf;
}

// Every interval [x, y], x <= y, with x and y from `ends` (an x = y = +-inf pair excluded).
std::vector<Interval> intervals_of(const std::vector<double>& ends) {
  std::vector<Interval> out;
  for (double x : ends)
    for (double y : ends)
      if (x <= y && !(x == y && std::isinf(x))) out.push_back({x, y});
  return out;
}

// Deterministic sample points of a: the finite endpoints (signed zeros as they are), their
// inner neighbours, points just inside each end and the midpoint (infinite ends stand in as
// +-DBL_MAX), where corner evaluations and limits at 0 are checked hardest.
// Fewer (the ends, their neighbours, the midpoint) when not dense.
std::vector<double> samples(Interval a, bool dense) {
  const double lo = std::fmax(a.lo, -kMax), hi = std::fmin(a.hi, kMax);
  std::vector<double> s = {lo, hi};
  if (lo < hi) {
    s.push_back(std::nextafter(lo, hi));
    s.push_back(std::nextafter(hi, lo));
    s.push_back(lo / 2 + hi / 2);
    if (dense) {
      const double w = hi / 2 - lo / 2;
      s.push_back(lo + w * 0x1p-20);
      s.push_back(hi - w * 0x1p-20);
    }
  }
  return s;
}

// Sound on (a, b): canonical, every exact value at the sample points that lies in op's natural
// domain is enclosed (and a sample outside the domain sets clipped), and MPFI's range is
// enclosed where the oracle has one. Returns a description of the first problem, or "".
std::string check(OpSpec s, Interval a, Interval b) {
  bool clipped = false;
  const Interval r = apply_interval(s.op, a, b, s.imm, clipped);
  std::string where = label(s);
  where.append(" ").append(show(a));
  if (arity(s.op) == 2) where.append(" ").append(show(b));
  where.append(" -> ").append(show(r));
  if (std::isnan(r.lo) || std::isnan(r.hi)) return "NaN bound: " + where;
  if (r.empty() ? !(r.lo == kInf && r.hi == -kInf) : !(r.lo < kInf && r.hi > -kInf)) return "not canonical: " + where;
  const bool binary = arity(s.op) == 2;
  Mp va, vb, out;
  for (double x : samples(a, !binary)) {
    for (double y : binary ? samples(b, false) : std::vector<double>{0.0}) {
      mpfr_set_d(va, x + 0.0, MPFR_RNDN);
      mpfr_set_d(vb, y + 0.0, MPFR_RNDN);
      bool in_domain;
      if (s.op == Opcode::Pow && testing::point_integer(b))
        in_domain = testing::exact_op(Opcode::PowInt, static_cast<int32_t>(b.lo), va, vb, out);
      else
        in_domain = !(s.op == Opcode::Pow && x < 0.0) && testing::exact_op(s.op, s.imm, va, vb, out);
      char at[96];
      std::snprintf(at, sizeof at, " at (%a, %a)", x, y);
      if (in_domain && !testing::encloses(r, out))
        return std::string("misses ").append(std::to_string(mpfr_get_d(out, MPFR_RNDN))).append(at).append(": ").append(where);
      if (!in_domain && !clipped) return std::string("outside the domain, not clipped").append(at).append(": ").append(where);
    }
  }
  Mi ref;
  bool empty;
  if (testing::tight_range(s.op, s.imm, a, b, ref, empty) && (empty ? !r.empty() : !testing::encloses(r, ref)))
    return std::string("misses the MPFI range: ").append(where);
  return "";
}

const std::vector<double>& unary_ends() {
  static const std::vector<double> e = {
      -kInf, -kMax, -1e300, -746.0, -710.0, -3.0, -2.0, -0x1.921fb54442d18p+0, -1.0 - kEps, -1.0,
      -1.0 + kEps / 2, -0.5, -kMinNormal, -kTiny, -0.0, 0.0, kTiny, kMinNormal, 1e-300, 0.5,
      1.0 - kEps / 2, 1.0, 1.0 + kEps, 0x1.921fb54442d18p+0, 2.0, 3.0, 709.78, 710.0, 746.0, 1e300,
      kMax, kInf};
  return e;
}

// Fewer ends for two operands (the pairs multiply); pow's exponents at and around integers.
const std::vector<double>& binary_ends() {
  static const std::vector<double> e = {-kInf, -1e300, -3.0, -2.5, -1.0, -0.5, -kTiny, -0.0,
                                        0.0, kTiny, 0.5, 1.0, 2.5, 3.0, 1e300, kInf};
  return e;
}

TEST(IntervalEdges, UnaryOperationsOnEveryEdgeInterval) {
  const std::vector<Interval> boxes = intervals_of(unary_ends());
  for (OpSpec s : ops_of_arity(1)) {
    int failures = 0;
    for (Interval a : boxes) {
      const std::string e = check(s, a, {});
      if (!e.empty() && ++failures <= 5) ADD_FAILURE() << e;
    }
    EXPECT_EQ(failures, 0) << label(s) << " over " << boxes.size() << " intervals";
  }
}

TEST(IntervalEdges, BinaryOperationsOnEveryPairOfEdgeIntervals) {
  const std::vector<Interval> boxes = intervals_of(binary_ends());
  for (OpSpec s : ops_of_arity(2)) {
    int failures = 0;
    for (Interval a : boxes)
      for (Interval b : boxes) {
        const std::string e = check(s, a, b);
        if (!e.empty() && ++failures <= 5) ADD_FAILURE() << e;
      }
    EXPECT_EQ(failures, 0) << label(s) << " over " << boxes.size() << "^2 pairs";
  }
}

// pow(x, y) = exp(y log x) has its pole at x = 0 for y < 0, whichever sign that zero carries:
// a -0 lower bound (from neg([-0.5, 0]), say) must not turn the corner 0^y into -inf.
TEST(IntervalEdges, PowKeepsItsPoleAtASignedZeroBase) {
  for (double zero : {-0.0, 0.0}) {
    for (Interval y : {Interval(-1, 0), Interval(-3, -1), Interval(-1, -1), Interval(-2.5, -1),
                       Interval(-1, 2), Interval(-5, -3), Interval(-kInf, -1)}) {
      bool clipped = false;
      const Interval r = apply_interval(Opcode::Pow, {zero, 0.5}, y, 0, clipped);
      EXPECT_EQ(r.hi, kInf) << "pow(" << show({zero, 0.5}) << ", " << show(y) << ") = " << show(r);
      // Only a point integer exponent of -1 makes pow the integer power x^-1 (clipped, 0 out).
      EXPECT_TRUE(clipped);
    }
  }
  // The reported case: pow(-x, y) over x in [-0.5, 0], y in [-1, 0]; at x = -0.01, y = -1 the
  // value is 100.
  bool clipped = false;
  const Interval negx = apply_interval(Opcode::Neg, {-0.5, 0.0}, {}, 0, clipped);
  const Interval r = apply_interval(Opcode::Pow, negx, {-1, 0}, 0, clipped);
  EXPECT_TRUE(r.contains(100.0)) << show(r);
  EXPECT_EQ(r.hi, kInf);
  EXPECT_LE(r.lo, std::pow(0.5, 0.0));
}

// ---- tightness against the correctly rounded enclosure ----

// The position of x among the doubles (-0 and +0 the same), so that ulp distances subtract.
int64_t ordinal(double x) {
  const int64_t m = static_cast<int64_t>(std::bit_cast<uint64_t>(std::fabs(x)));
  return x < 0.0 ? -m : m;
}

// A box for op from tiny to moderate widths (a fifth of them points), the operand's centre
// spread over every binade op is defined on.
Interval tight_box(Opcode op, BoxGen& g, bool second) {
  double c;
  switch (op) {
    case Opcode::Exp: c = g.pick(4) ? g.uniform(-745, 709) : g.sign() * g.log_uniform(1e-300, 1.0); break;
    case Opcode::Sinh:
    case Opcode::Cosh: c = g.pick(4) ? g.uniform(-710, 710) : g.sign() * g.log_uniform(1e-300, 4.0); break;
    case Opcode::Log:
    case Opcode::Sqrt: c = g.pick(4) ? g.log_uniform(1e-300, 1e300) : 1.0 + g.sign() * g.log_uniform(1e-15, 0.5); break;
    case Opcode::Sin:
    case Opcode::Cos:
    case Opcode::Tan: c = g.pick(2) ? g.uniform(-10, 10) : g.sign() * g.log_uniform(1e-300, 1e6); break;
    case Opcode::Asin:
    case Opcode::Acos: c = g.pick(4) ? g.uniform(-1, 1) : g.sign() * g.log_uniform(1e-300, 1.0); break;
    case Opcode::Pow: c = second ? g.uniform(-20, 20) : g.log_uniform(0.01, 100); break;
    case Opcode::PowInt: c = g.sign() * g.log_uniform(1e-3, 1e3); break;
    case Opcode::Atan2: c = g.sign() * g.log_uniform(1e-10, 1e10); break;
    default: c = g.sign() * g.log_uniform(1e-300, 1e300); break;
  }
  if (g.pick(5) == 0) return {c, c};
  const double rel = g.log_uniform(1e-15, 1e-4);
  const double lo = c - std::fabs(c) * rel * g.uniform(0, 1), hi = c + std::fabs(c) * rel * g.uniform(0, 1);
  return {lo, hi};
}

struct Ulps {
  std::vector<int64_t> d;
  int64_t at(double q) const { return d.empty() ? 0 : d[std::min(d.size() - 1, size_t(q * double(d.size())))]; }
};

// The most ulps a bound may lie outside the correctly rounded one on these boxes: exact ops 0;
// correctly rounded arithmetic moved 1-2 ulps; our elementary kernels (within 1.75 ulps,
// moved 2; tan within 2.5, moved 3) 4; glibc's functions (moved 8 ulps) 10; integer powers
// by repeated squaring, each product widened, 16.
int64_t ulp_budget(OpSpec s) {
  switch (s.op) {
    case Opcode::Neg:
    case Opcode::Abs:
    case Opcode::Min:
    case Opcode::Max: return 0;
    case Opcode::Add:
    case Opcode::Sub:
    case Opcode::Mul:
    case Opcode::Div:
    case Opcode::Sqrt:
    case Opcode::Square: return 2;
    case Opcode::Exp:
    case Opcode::Log:
    case Opcode::Sin:
    case Opcode::Cos:
    case Opcode::Tan:
    case Opcode::Sinh:
    case Opcode::Cosh: return 4;
    case Opcode::PowInt: return 16;
    default: return 10;
  }
}

// Extra ulps of each finite bound over MPFI's range rounded outward to doubles; fails on a
// result that misses that range or a bound beyond ulp_budget. Prints median / 99th percentile
// / max per operation.
TEST(IntervalEdges, UlpsOverTheCorrectlyRoundedEnclosure) {
  std::vector<OpSpec> ops = ops_of_arity(1);
  for (OpSpec s : ops_of_arity(2)) ops.push_back(s);
  std::printf("ulps over the correctly rounded enclosure, per finite bound: median / p99 / max\n");
  for (OpSpec s : ops) {
    if (s.op == Opcode::PowInt && (s.imm == 0 || s.imm == 1)) continue;
    BoxGen g(9000 + 100 * static_cast<int>(s.op) + s.imm);
    Ulps u;
    int failures = 0;
    for (int i = 0; i < 3000; ++i) {
      const Interval a = tight_box(s.op, g, false), b = tight_box(s.op, g, true);
      Mi ref;
      bool empty;
      if (!testing::tight_range(s.op, s.imm, a, b, ref, empty) || empty) continue;
      Mp l, h;
      mpfi_get_left(l, ref);
      mpfi_get_right(h, ref);
      const double cr_lo = mpfr_get_d(l, MPFR_RNDD), cr_hi = mpfr_get_d(h, MPFR_RNDU);
      bool clipped = false;
      const Interval r = apply_interval(s.op, a, b, s.imm, clipped);
      if (!(r.lo <= cr_lo && r.hi >= cr_hi)) {
        if (++failures <= 5) ADD_FAILURE() << label(s) << " " << show(a) << " " << show(b) << " -> " << show(r) << " misses " << show({cr_lo, cr_hi});
        continue;
      }
      if (std::isfinite(cr_lo) && std::isfinite(r.lo)) u.d.push_back(ordinal(cr_lo) - ordinal(r.lo));
      if (std::isfinite(cr_hi) && std::isfinite(r.hi)) u.d.push_back(ordinal(r.hi) - ordinal(cr_hi));
    }
    std::sort(u.d.begin(), u.d.end());
    std::printf("  %-8s bounds %5zu  %4lld / %4lld / %4lld\n", label(s).c_str(), u.d.size(),
                static_cast<long long>(u.at(0.5)), static_cast<long long>(u.at(0.99)),
                static_cast<long long>(u.d.empty() ? 0 : u.d.back()));
    EXPECT_GT(u.d.size(), 1000u) << label(s);
    EXPECT_EQ(failures, 0) << label(s);
    EXPECT_LE(u.d.empty() ? 0 : u.d.back(), ulp_budget(s)) << label(s);
  }
}

}  // namespace
}  // namespace surf4
