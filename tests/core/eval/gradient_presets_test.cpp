// The 13 presets of docs/DESIGN.md §8 through compile_map and every point evaluator: values and
// Jacobians against 256-bit MPFR, batched against single bit for bit, float against double.
#include <gtest/gtest.h>

#include <cmath>

#include "core/eval/gradient_evaluator.h"
#include "core/eval/point_evaluator.h"
#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "tests/support/point_test_support.h"

namespace surf4 {
namespace {

using testing::MpfrTape;

template <typename T>
bool same(T a, T b) {
  return (std::isnan(a) && std::isnan(b)) || (a == b && std::signbit(a) == std::signbit(b));
}

// Points of the default domain [-2, 2]^4 as structure of arrays.
template <typename T>
struct Soa {
  int n, count;
  std::vector<std::vector<T>> data;
  std::vector<T*> ptr;
  Soa(int n_, int count_) : n(n_), count(count_), data(n_, std::vector<T>(count_)) {
    for (auto& d : data) ptr.push_back(d.data());
  }
  const T* const* in() const { return const_cast<const T* const*>(ptr.data()); }
  T* const* out() { return ptr.data(); }
};

template <typename T>
Soa<T> domain_points(int count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-2, 2);
  Soa<T> s(4, count);
  for (int v = 0; v < 4; ++v)
    for (int i = 0; i < count; ++i) s.data[v][i] = T(d(rng));
  return s;
}

class Presets : public ::testing::TestWithParam<Preset> {};

TEST_P(Presets, ValuesAndJacobiansMatchMpfr) {
  const Tape tape = compile_map(GetParam().map, 4);
  ASSERT_EQ(tape.num_outputs(), 2);
  for (PointMath math : {PointMath::Libm, PointMath::Vector}) {
    PointEvaluator<double> pe(tape, math);
    GradientEvaluator<double> ge(tape, math);
    MpfrTape ref(tape);
    auto pts = domain_points<double>(200, 1);
    for (int i = 0; i < pts.count; ++i) {
      const std::vector<double> x = {pts.data[0][i], pts.data[1][i], pts.data[2][i],
                                     pts.data[3][i]};
      double v[2], gv[2], jac[8];
      pe.eval(x.data(), v);
      ge.eval(x.data(), gv, jac);
      const auto want_v = ref.value(x);
      const auto want_j = ref.jacobian(x);
      for (int k = 0; k < 2; ++k) {
        // Terms are at most ~1e2 over the domain: absolute error a few ulps of that.
        ASSERT_NEAR(v[k], want_v[k], 1e-12 * std::max(1.0, std::abs(want_v[k])))
            << "F" << k << " point " << i;
        ASSERT_TRUE(same(v[k], gv[k]));
      }
      for (int e = 0; e < 8; ++e)
        ASSERT_NEAR(jac[e], want_j[e], 1e-12 * std::max(1.0, std::abs(want_j[e])))
            << "J entry " << e << " point " << i;
    }
  }
}

template <typename T>
void check_batches(const Tape& tape, PointMath math) {
  const int count = 1000;
  auto pts = domain_points<T>(count, 2);
  Soa<T> bv(2, count), pv(2, count), bj(8, count);
  BatchPointEvaluator<T>(tape, math).eval(count, pts.in(), pv.out());
  BatchGradientEvaluator<T>(tape, math).eval(count, pts.in(), bv.out(), bj.out());
  PointEvaluator<T> pe(tape, math);
  GradientEvaluator<T> ge(tape, math);
  for (int i = 0; i < count; ++i) {
    const T x[4] = {pts.data[0][i], pts.data[1][i], pts.data[2][i], pts.data[3][i]};
    T v[2], gv[2], jac[8];
    pe.eval(x, v);
    ge.eval(x, gv, jac);
    for (int k = 0; k < 2; ++k) {
      ASSERT_TRUE(same(v[k], pv.data[k][i])) << "point " << i;
      ASSERT_TRUE(same(gv[k], bv.data[k][i])) << "point " << i;
      ASSERT_TRUE(same(v[k], gv[k])) << "point " << i;
    }
    for (int e = 0; e < 8; ++e)
      ASSERT_TRUE(same(jac[e], bj.data[e][i])) << "point " << i << " entry " << e;
  }
}

TEST_P(Presets, BatchedEqualsSingleBitForBit) {
  const Tape tape = compile_map(GetParam().map, 4);
  for (PointMath math : {PointMath::Libm, PointMath::Vector}) {
    check_batches<double>(tape, math);
    check_batches<float>(tape, math);
  }
}

TEST_P(Presets, FloatAgreesWithDouble) {
  const Tape tape = compile_map(GetParam().map, 4);
  GradientEvaluator<double> d(tape);
  GradientEvaluator<float> f(tape);
  auto pts = domain_points<float>(500, 3);
  for (int i = 0; i < pts.count; ++i) {
    const float xf[4] = {pts.data[0][i], pts.data[1][i], pts.data[2][i], pts.data[3][i]};
    const double xd[4] = {xf[0], xf[1], xf[2], xf[3]};
    float vf[2], jf[8];
    double vd[2], jd[8];
    f.eval(xf, vf, jf);
    d.eval(xd, vd, jd);
    // Over [-2,2]^4 the presets' terms stay below ~1e2 (exp(2) cosh(2), 3x^2 y, ...), so a
    // float result is within a few float ulps of that scale.
    for (int k = 0; k < 2; ++k)
      ASSERT_NEAR(vf[k], vd[k], 1e-4 * (1 + std::abs(vd[k]))) << "point " << i;
    for (int e = 0; e < 8; ++e)
      ASSERT_NEAR(jf[e], jd[e], 1e-4 * (1 + std::abs(jd[e]))) << "point " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Gallery, Presets, ::testing::ValuesIn(presets().begin(), presets().end()),
                         [](const ::testing::TestParamInfo<Preset>& info) {
                           return std::string(info.param.name);
                         });

}  // namespace
}  // namespace surf4
