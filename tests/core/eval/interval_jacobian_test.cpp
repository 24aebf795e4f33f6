// The interval Jacobian: it contains the exact (256-bit, hand-derived chain rules) Jacobians
// at points sampled in the box, its value part is the interval evaluator's, batched equals
// single bit for bit, it is tight on small boxes, and its non-smooth cases are as documented.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "core/eval/interval_evaluator.h"
#include "core/eval/interval_jacobian_evaluator.h"
#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "tests/support/interval_test_oracle.h"

namespace surf4 {
namespace {

using testing::BoxGen;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Expressions with every operation (compiled: the parser is on main), domain edges included.
const char* const kAllOps[] = {
    "sqrt(x) + log(y) * asin(z) - acos(w), pow(x, 2.5) / (z - w)",
    "atan2(y, x) * tanh(z) + cosh(w) / sinh(x), min(abs(x), y^3) - max(exp(z), w^-2)",
    "sin(x*y) + cos(z - w) * tan(x), x^5 - 3*y^4 + z^-1 - atan(w*w)",
    "pow(x^2 + 0.5, y) + sqrt(z^2 + w^2), pow(z, 3) * exp(-x) - x/y",
};

std::vector<Tape> test_tapes() {
  std::vector<Tape> tapes;
  for (const Preset& p : presets()) tapes.push_back(compile_map(p.map, 4));
  for (const char* f : kAllOps) tapes.push_back(compile_map(f, 4));
  return tapes;
}

std::vector<Interval> random_box(BoxGen& g, int n) {
  std::vector<Interval> box(n);
  const bool cell = g.pick(2) == 0;
  for (int v = 0; v < n; ++v) {
    if (cell) {
      const double side = 4.0 / (1 << g.pick(10));
      const double lo = -2.0 + side * g.pick(static_cast<int>(4.0 / side));
      box[v] = {lo, lo + side};
    } else {
      box[v] = g.around(g.uniform(-2.5, 2.5), g.log_uniform(1e-10, 1.0));
    }
  }
  return box;
}

bool same_bits(Interval a, Interval b) {
  return std::memcmp(&a.lo, &b.lo, sizeof(double)) == 0 && std::memcmp(&a.hi, &b.hi, sizeof(double)) == 0;
}

// Enclosure test through the nearest double: if the exact value lies in [lo, hi] so does its
// rounding, and the 256-bit partial is far more accurate than that rounding.
bool encloses_rounded(Interval iv, mpfr_srcptr x) {
  const double d = mpfr_get_d(x, MPFR_RNDN);
  return !iv.empty() && iv.lo <= d && d <= iv.hi;
}

TEST(IntervalJacobian, ContainsExactJacobiansAtSamplesAndMatchesTheOtherEvaluators) {
  BoxGen g(21);
  int failures = 0, mismatches = 0, smooth_samples = 0;
  for (const Tape& t : test_tapes()) {
    const int n = t.num_vars, m = t.num_outputs(), B = BatchIntervalJacobianEvaluator::kMaxBatch;
    IntervalJacobianEvaluator single(t);
    BatchIntervalJacobianEvaluator batch(t);
    IntervalEvaluator plain(t);
    testing::MpfrJacobian ref(t);
    const int boxes = 3 * B + 17;
    std::vector<std::vector<Interval>> box(boxes), val(boxes), jac(boxes);
    for (int i = 0; i < boxes; ++i) {
      box[i] = random_box(g, n);
      val[i].resize(m);
      jac[i].resize(size_t(m) * n);
      single.eval(box[i].data(), val[i].data(), jac[i].data());
      std::vector<Interval> f(m);
      plain.eval(box[i].data(), f.data());
      for (int k = 0; k < m; ++k)
        if (!same_bits(f[k], val[i][k]) && ++mismatches <= 5) ADD_FAILURE() << "value part differs from IntervalEvaluator";
      for (const Interval& p : jac[i])
        if ((std::isnan(p.lo) || std::isnan(p.hi)) && ++failures <= 5) ADD_FAILURE() << "NaN partial";
      // Sample points: corners and interior points, constants at both ends of their enclosures.
      std::vector<double> x(n);
      for (int s = 0; s < 5; ++s) {
        for (int v = 0; v < n; ++v) {
          const Interval b = box[i][v];
          x[v] = s == 0 ? b.lo : s == 1 ? b.hi : std::fmin(b.lo + (b.hi - b.lo) * g.uniform(0, 1), b.hi);
        }
        for (int pick = 0; pick < 3; pick += 2) {
          if (ref.eval(x.data(), pick) != testing::MpfrJacobian::kSmooth) continue;
          ++smooth_samples;
          for (int k = 0; k < m; ++k) {
            if (!testing::encloses(val[i][k], ref.value(k)) && ++failures <= 5)
              ADD_FAILURE() << t.to_string() << "value outside, F" << k;
            for (int j = 0; j < n; ++j) {
              const Interval p = jac[i][size_t(k) * n + j];
              if (!encloses_rounded(p, ref.partial(k, j)) && ++failures <= 5) {
                char buf[256];
                std::snprintf(buf, sizeof buf, "dF%d/dx%d = %.17g outside [%.17g, %.17g] at %g %g %g %g", k, j,
                              mpfr_get_d(ref.partial(k, j), MPFR_RNDN), p.lo, p.hi, x[0], x[1], x[2], x[3]);
                ADD_FAILURE() << t.to_string() << buf;
              }
            }
          }
        }
      }
    }
    // Batched, in batches of varying sizes: bit for bit the single results.
    std::vector<std::vector<double>> lo(n, std::vector<double>(B)), hi(n, std::vector<double>(B));
    std::vector<std::vector<double>> vl(m, std::vector<double>(B)), vh(m, std::vector<double>(B));
    std::vector<std::vector<double>> jl(size_t(m) * n, std::vector<double>(B)), jh(size_t(m) * n, std::vector<double>(B));
    std::vector<const double*> L(n), H(n);
    std::vector<double*> VL(m), VH(m), JL(size_t(m) * n), JH(size_t(m) * n);
    for (int v = 0; v < n; ++v) L[v] = lo[v].data(), H[v] = hi[v].data();
    for (int k = 0; k < m; ++k) VL[k] = vl[k].data(), VH[k] = vh[k].data();
    for (size_t r = 0; r < JL.size(); ++r) JL[r] = jl[r].data(), JH[r] = jh[r].data();
    const int sizes[] = {B, 1, 5, B - 3};
    for (int start = 0, round = 0; start < boxes; ++round) {
      const int count = std::min(sizes[round % 4], boxes - start);
      for (int i = 0; i < count; ++i)
        for (int v = 0; v < n; ++v) lo[v][i] = box[start + i][v].lo, hi[v][i] = box[start + i][v].hi;
      batch.eval(count, L.data(), H.data(), VL.data(), VH.data(), JL.data(), JH.data());
      for (int i = 0; i < count; ++i) {
        bool same = true;
        for (int k = 0; k < m; ++k) same = same && same_bits({vl[k][i], vh[k][i]}, val[start + i][k]);
        for (size_t r = 0; r < JL.size(); ++r) same = same && same_bits({jl[r][i], jh[r][i]}, jac[start + i][r]);
        if (!same && ++mismatches <= 5) ADD_FAILURE() << "batched Jacobian differs from single";
      }
      start += count;
    }
  }
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(smooth_samples, 20000);
}

// On a tiny box around a point where F is smooth, every partial is a narrow interval (a test
// that the whole line or [-1,1] is not returned where it need not be).
TEST(IntervalJacobian, TightOnSmallBoxes) {
  BoxGen g(22);
  int failures = 0;
  for (const Tape& t : test_tapes()) {
    IntervalJacobianEvaluator ev(t);
    testing::MpfrJacobian ref(t);
    const int n = t.num_vars, m = t.num_outputs();
    std::vector<Interval> box(n), val(m), jac(size_t(m) * n);
    std::vector<double> c(n);
    for (int i = 0; i < 200; ++i) {
      for (int v = 0; v < n; ++v) c[v] = g.uniform(0.2, 1.8) * g.sign();
      if (ref.eval(c.data(), 1) != testing::MpfrJacobian::kSmooth) continue;
      const double r = 1e-9;
      for (int v = 0; v < n; ++v) box[v] = {c[v] - r, c[v] + r};
      ev.eval(box.data(), val.data(), jac.data());
      for (int k = 0; k < m; ++k) {
        for (int j = 0; j < n; ++j) {
          const double exact = mpfr_get_d(ref.partial(k, j), MPFR_RNDN);
          const Interval p = jac[size_t(k) * n + j];
          if (!(p.width() <= 1e-5 * (1.0 + std::fabs(exact))) && ++failures <= 5)
            ADD_FAILURE() << t.to_string() << "partial " << k << "," << j << " width " << p.width();
        }
      }
    }
  }
  EXPECT_EQ(failures, 0);
}

Interval partial(const char* f, std::vector<Interval> box, int k, int j) {
  const Tape t = compile_map(f, static_cast<int>(box.size()));
  IntervalJacobianEvaluator ev(t);
  std::vector<Interval> val(t.num_outputs()), jac(t.num_outputs() * box.size());
  ev.eval(box.data(), val.data(), jac.data());
  return jac[k * box.size() + j];
}

// [lo, hi] up to the outward rounding of the chain rule's products (a few ulps).
void expect_about(Interval p, double lo, double hi) {
  EXPECT_TRUE(p.lo <= lo && p.lo >= lo - 1e-15 * (1 + std::fabs(lo)) && p.hi >= hi &&
              p.hi <= hi + 1e-15 * (1 + std::fabs(hi)))
      << "[" << p.lo << ", " << p.hi << "] expected about [" << lo << ", " << hi << "]";
}

TEST(IntervalJacobian, NonSmoothAndSingularPoints) {
  // abs' over a box straddling 0 is [-1, 1]; away from 0 it is the sign.
  expect_about(partial("abs(x)", {{-1, 2}}, 0, 0), -1, 1);
  expect_about(partial("abs(x)", {{-3, -2}}, 0, 0), -1, -1);
  Interval p;
  // min/max: the hull of both partials where the operands overlap, one of them elsewhere.
  p = partial("min(x, 2*y)", {{0, 2}, {0.5, 1.5}}, 0, 1);
  EXPECT_LE(p.lo, 0.0);
  EXPECT_GE(p.hi, 2.0);
  p = partial("max(x, 2*y)", {{5, 6}, {0, 1}}, 0, 1);
  EXPECT_EQ(p.lo, 0.0);
  EXPECT_EQ(p.hi, 0.0);
  expect_about(partial("max(x, 2*y)", {{5, 6}, {0, 1}}, 0, 0), 1, 1);
  // sqrt' where the argument touches 0 is unbounded above, never NaN.
  p = partial("sqrt(x)", {{0, 4}}, 0, 0);
  EXPECT_EQ(p.hi, kInf);
  EXPECT_GT(p.lo, 0.2);
  EXPECT_LE(p.lo, 0.25);
  p = partial("sqrt(x)", {{-1, 0}}, 0, 0);  // the value is [0, 0]: the derivative has no bound
  EXPECT_EQ(p.lo, -kInf);
  EXPECT_EQ(p.hi, kInf);
  p = partial("log(x)", {{-1, 1}}, 0, 0);
  EXPECT_EQ(p.hi, kInf);
  EXPECT_FALSE(std::isnan(p.lo));
  // A variable an expression does not use has the partial 0 exactly, even through sqrt(0).
  p = partial("sqrt(x) * y", {{0, 1}, {2, 3}, {0, 1}}, 0, 2);
  EXPECT_EQ(p.lo, 0.0);
  EXPECT_EQ(p.hi, 0.0);
  // Outside the domain: an empty value has empty partials.
  p = partial("sqrt(x) + y", {{-2, -1}, {0, 1}}, 0, 1);
  EXPECT_TRUE(p.empty());
  // Integer powers through pow keep negative bases: d/dx pow(x, 3) = 3x^2.
  p = partial("pow(x, 3)", {{-2, -1}}, 0, 0);
  EXPECT_LE(p.lo, 3.0);
  EXPECT_GE(p.hi, 12.0);
  EXPECT_LT(p.hi, 12.0 + 1e-12);
  p = partial("x^2", {{-1, 2}}, 0, 0);
  EXPECT_LE(p.lo, -2.0);
  EXPECT_GE(p.hi, 4.0);
}

}  // namespace
}  // namespace surf4
