// Forward-mode gradients: every opcode and composite tapes against 256-bit MPFR central
// differences, batched against single bit for bit, the derivative conventions at kinks and
// domain edges, and the structural zeros of sparse Jacobians.
#include "core/eval/gradient_evaluator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "core/eval/point_evaluator.h"
#include "tests/support/eval_backends.h"
#include "tests/support/point_test_support.h"

namespace surf4 {
namespace {

using testing::composite_tapes;
using testing::MpfrTape;
using testing::random_points;
using testing::TapeBuilder;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <typename T>
bool same(T a, T b) {
  return (std::isnan(a) && std::isnan(b)) || (a == b && std::signbit(a) == std::signbit(b));
}

// Where each operation is differentiable and well conditioned: a in [lo, hi], b in
// [blo, bhi], and points closer than `gap` to a kink or pole are skipped.
struct GradCase {
  Opcode op;
  double lo, hi, blo, bhi;
};
const std::vector<GradCase>& grad_cases() {
  static const std::vector<GradCase> cases = {
      {Opcode::Neg, -10, 10, 0, 0},      {Opcode::Add, -10, 10, -10, 10},
      {Opcode::Sub, -10, 10, -10, 10},   {Opcode::Mul, -10, 10, -10, 10},
      {Opcode::Div, -10, 10, -3, 3},     {Opcode::Square, -10, 10, 0, 0},
      {Opcode::PowInt, -3, 3, 0, 0},     {Opcode::Pow, 0.05, 4, -3, 3},
      {Opcode::Sqrt, 0.01, 9, 0, 0},     {Opcode::Exp, -20, 20, 0, 0},
      {Opcode::Log, 0.01, 10, 0, 0},     {Opcode::Sin, -50, 50, 0, 0},
      {Opcode::Cos, -50, 50, 0, 0},      {Opcode::Tan, -1.5, 1.5, 0, 0},
      {Opcode::Sinh, -10, 10, 0, 0},     {Opcode::Cosh, -10, 10, 0, 0},
      {Opcode::Tanh, -5, 5, 0, 0},       {Opcode::Asin, -0.99, 0.99, 0, 0},
      {Opcode::Acos, -0.99, 0.99, 0, 0}, {Opcode::Atan, -20, 20, 0, 0},
      {Opcode::Atan2, -3, 3, -3, 3},     {Opcode::Abs, -10, 10, 0, 0},
      {Opcode::Min, -10, 10, -10, 10},   {Opcode::Max, -10, 10, -10, 10},
  };
  return cases;
}
const std::vector<int> kPowIntExponents = {-5, -3, -2, -1, 0, 1, 3, 4, 7, 12};

bool near_singularity(Opcode op, double a, double b) {
  switch (op) {
    case Opcode::Div:
      return std::abs(b) < 0.1;
    case Opcode::PowInt:
      return std::abs(a) < 0.05;
    case Opcode::Atan2:
      return std::hypot(a, b) < 0.1;
    case Opcode::Abs:
      return std::abs(a) < 1e-3;
    case Opcode::Min:
    case Opcode::Max:
      return std::abs(a - b) < 1e-3;
    default:
      return false;
  }
}

Tape op_tape(Opcode op, int imm = 0) {
  TapeBuilder tb(2);
  auto r = arity(op) == 2 ? tb.op(op, tb.var(0), tb.var(1)) : tb.op(op, tb.var(0), imm);
  return tb.build({r});
}

// |got - want| within rel * max(1, |want|): derivatives take a few roundings of their own.
template <typename T>
void expect_jacobian_near(const std::vector<T>& got, const std::vector<double>& want, double rel,
                          const std::string& where) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i)
    ASSERT_NEAR(double(got[i]), want[i], rel * std::max(1.0, std::abs(want[i])))
        << where << ", entry " << i;
}

// Every opcode's value and derivatives against MPFR: a typed suite, run on every gradient
// evaluator backend (tests/support/eval_backends.h): a new backend is one adapter there and one
// entry here. Derivatives take a few roundings of their own: 1e-12 relative in double, 2e-5 in float.
template <typename Backend>
class GradientAccuracy : public ::testing::Test {
 protected:
  using T = typename Backend::Scalar;
  static constexpr double kRel = sizeof(T) == sizeof(double) ? 1e-12 : 2e-5;
  static void check_op_gradients(PointMath math) {
    std::mt19937_64 rng(21);
    for (const GradCase& c : grad_cases()) {
      for (int imm : c.op == Opcode::PowInt ? kPowIntExponents : std::vector<int>{0}) {
        const Tape tape = op_tape(c.op, imm);
        Backend ev(tape, math);
        MpfrTape ref(tape);
        std::uniform_real_distribution<double> da(c.lo, c.hi), db(c.blo, c.bhi);
        std::vector<T> xs;
        for (int i = 0; i < 300; ++i) {
          const T xt[2] = {T(da(rng)), T(db(rng))};
          if (near_singularity(c.op, xt[0], xt[1])) continue;
          xs.insert(xs.end(), xt, xt + 2);
        }
        const int count = static_cast<int>(xs.size() / 2);
        std::vector<T> values(count), jacs(2 * static_cast<std::size_t>(count));
        ev.eval(count, xs.data(), values.data(), jacs.data());
        for (int i = 0; i < count; ++i) {
          const std::vector<double> x = {double(xs[2 * i]), double(xs[2 * i + 1])};
          const std::string where = std::string(name(c.op)) + " imm " + std::to_string(imm) + " at (" +
                                    std::to_string(x[0]) + ", " + std::to_string(x[1]) + ")";
          expect_jacobian_near(std::vector<T>(jacs.begin() + 2 * i, jacs.begin() + 2 * i + 2), ref.jacobian(x), kRel, where);
          ASSERT_NEAR(double(values[i]), ref.value(x)[0], kRel * std::max(1.0, std::abs(ref.value(x)[0]))) << where;
        }
      }
    }
  }
};
using GradientBackends =
    ::testing::Types<testing::SingleGradientBackend<double>, testing::SingleGradientBackend<float>,
                     testing::BatchGradientBackend<double>, testing::BatchGradientBackend<float>>;
TYPED_TEST_SUITE(GradientAccuracy, GradientBackends, testing::EvalBackendName);

TYPED_TEST(GradientAccuracy, EveryOpcodeMatchesMpfr) { TestFixture::check_op_gradients(PointMath::Libm); }
TYPED_TEST(GradientAccuracy, VectorMathMatchesMpfr) { TestFixture::check_op_gradients(PointMath::Vector); }

TEST(GradientEvaluator, CompositeTapesMatchMpfr) {
  for (const Tape& t : composite_tapes())
    for (PointMath math : {PointMath::Libm, PointMath::Vector}) {
      GradientEvaluator<double> ev(t, math);
      MpfrTape ref(t);
      const int n = t.num_vars, m = t.num_outputs();
      for (const auto& p : random_points(n, 300, 17)) {
        if (!std::isfinite(p[0]) || std::abs(p[0]) > 10 || std::abs(p[0] - p[3]) < 0.05 ||
            std::abs(p[3]) < 0.01)
          continue;  // (x - w)^-3 and |w|^0.5 are singular there
        std::vector<double> value(m), jac(size_t(m) * n);
        ev.eval(p.data(), value.data(), jac.data());
        expect_jacobian_near(jac, ref.jacobian(p), 1e-11, "composite");
      }
    }
}

// Values from the gradient evaluators are the point evaluators' values, bit for bit.
TEST(GradientEvaluator, ValuesEqualPointValues) {
  for (const Tape& t : composite_tapes())
    for (PointMath math : {PointMath::Libm, PointMath::Vector}) {
      GradientEvaluator<double> g(t, math);
      PointEvaluator<double> p(t, math);
      const int n = t.num_vars, m = t.num_outputs();
      for (const auto& x : random_points(n, 500, 4)) {
        std::vector<double> v(m), jac(size_t(m) * n), pv(m);
        g.eval(x.data(), v.data(), jac.data());
        p.eval(x.data(), pv.data());
        for (int k = 0; k < m; ++k) ASSERT_TRUE(same(v[k], pv[k]));
      }
    }
}

template <typename T>
void check_batch_equals_single(const Tape& tape, PointMath math = PointMath::Libm) {
  const int n = tape.num_vars, m = tape.num_outputs();
  GradientEvaluator<T> single(tape, math);
  BatchGradientEvaluator<T> batch(tape, math);
  for (int count : {1, 7, 63, 64, 65, 200, 256, 1000}) {
    auto pts = random_points(n, count, 100 + count);
    std::vector<std::vector<T>> xs(n, std::vector<T>(count)), vals(m, std::vector<T>(count)),
        jacs(size_t(m) * n, std::vector<T>(count, T(-99)));
    std::vector<const T*> xp;
    std::vector<T*> vp, jp;
    for (int v = 0; v < n; ++v) {
      for (int i = 0; i < count; ++i) xs[v][i] = T(pts[i][v]);
      xp.push_back(xs[v].data());
    }
    for (auto& o : vals) vp.push_back(o.data());
    for (auto& o : jacs) jp.push_back(o.data());
    batch.eval(count, xp.data(), vp.data(), jp.data());
    std::vector<T> x(n), value(m), jac(size_t(m) * n);
    for (int i = 0; i < count; ++i) {
      for (int v = 0; v < n; ++v) x[v] = xs[v][i];
      single.eval(x.data(), value.data(), jac.data());
      for (int k = 0; k < m; ++k)
        ASSERT_TRUE(same(value[k], vals[k][i])) << "count " << count << " point " << i;
      for (size_t e = 0; e < jac.size(); ++e)
        ASSERT_TRUE(same(jac[e], jacs[e][i]))
            << "count " << count << " point " << i << " entry " << e;
    }
    // eval_chunk, a chunk at a time (whole chunks and the partial last one), reads the same
    // bits from the evaluator's own rows, structural zeros included.
    constexpr int C = BatchGradientEvaluator<T>::kChunk;
    for (int start = 0; start < count; start += C) {
      const int cn = std::min(C, count - start);
      std::vector<const T*> cx;
      for (int v = 0; v < n; ++v) cx.push_back(xs[v].data() + start);
      std::vector<const T*> cv(m), cj(size_t(m) * n);
      batch.eval_chunk(cn, cx.data(), cv.data(), cj.data());
      for (int i = 0; i < cn; ++i) {
        for (int k = 0; k < m; ++k)
          ASSERT_TRUE(same(cv[k][i], vals[k][start + i])) << "chunk of count " << count << " point " << start + i;
        for (size_t e = 0; e < cj.size(); ++e)
          ASSERT_TRUE(same(cj[e][i], jacs[e][start + i]))
              << "chunk of count " << count << " point " << start + i << " entry " << e;
      }
    }
  }
  if (n > 0) {
    std::vector<T> x(size_t(n) * (BatchGradientEvaluator<T>::kChunk + 1), T(0));
    std::vector<const T*> xp;
    for (int v = 0; v < n; ++v) xp.push_back(x.data() + size_t(v) * (BatchGradientEvaluator<T>::kChunk + 1));
    std::vector<const T*> cv(m), cj(size_t(m) * n);
    EXPECT_THROW(batch.eval_chunk(BatchGradientEvaluator<T>::kChunk + 1, xp.data(), cv.data(), cj.data()),
                 std::invalid_argument);
  }
}

TEST(BatchGradientEvaluator, EqualsSingleBitForBitOnEveryOpcode) {
  for (const GradCase& c : grad_cases())
    for (int imm : c.op == Opcode::PowInt ? kPowIntExponents : std::vector<int>{0}) {
      SCOPED_TRACE(std::string(name(c.op)) + " " + std::to_string(imm));
      for (PointMath math : {PointMath::Libm, PointMath::Vector}) {
        check_batch_equals_single<double>(op_tape(c.op, imm), math);
        check_batch_equals_single<float>(op_tape(c.op, imm), math);
      }
    }
}

TEST(BatchGradientEvaluator, EqualsSingleBitForBitOnCompositeTapes) {
  for (const Tape& t : composite_tapes())
    for (PointMath math : {PointMath::Libm, PointMath::Vector}) {
      check_batch_equals_single<double>(t, math);
      check_batch_equals_single<float>(t, math);
    }
}

TEST(GradientEvaluator, FloatAgreesWithDouble) {
  for (const Tape& t : composite_tapes()) {
    GradientEvaluator<double> d(t);
    GradientEvaluator<float> f(t);
    const int n = t.num_vars, m = t.num_outputs();
    for (const auto& p : random_points(n, 1000, 8)) {
      if (!std::isfinite(p[0]) || std::abs(p[0]) > 10 || std::abs(p[0] - p[3]) < 0.2 ||
          std::abs(p[3]) < 0.05)
        continue;
      std::vector<float> xf(p.begin(), p.end()), vf(m), jf(size_t(m) * n);
      std::vector<double> xd(xf.begin(), xf.end()), vd(m), jd(size_t(m) * n);
      d.eval(xd.data(), vd.data(), jd.data());
      f.eval(xf.data(), vf.data(), jf.data());
      for (size_t e = 0; e < jd.size(); ++e)
        EXPECT_NEAR(jf[e], jd[e], 1e-4 * (1 + std::abs(jd[e])));
    }
  }
}

// d/dx and d/dy of op(x, y) at one point.
std::array<double, 2> grad2(Opcode op, double x, double y, int imm = 0) {
  const Tape t = op_tape(op, imm);
  GradientEvaluator<double> ev(t);
  const double in[2] = {x, y};
  double v;
  std::array<double, 2> j;
  ev.eval(in, &v, j.data());
  return j;
}

TEST(GradientEvaluator, DerivativeConventions) {
  // abs: sign(x), 0 at 0.
  EXPECT_EQ(grad2(Opcode::Abs, 0.0, 0)[0], 0.0);
  EXPECT_EQ(grad2(Opcode::Abs, -0.0, 0)[0], 0.0);
  EXPECT_EQ(grad2(Opcode::Abs, -3.0, 0)[0], -1.0);
  // min/max: the partials of the selected operand.
  EXPECT_EQ(grad2(Opcode::Min, 1, 2), (std::array<double, 2>{1, 0}));
  EXPECT_EQ(grad2(Opcode::Min, 3, 2), (std::array<double, 2>{0, 1}));
  EXPECT_EQ(grad2(Opcode::Max, 1, 2), (std::array<double, 2>{0, 1}));
  EXPECT_EQ(grad2(Opcode::Max, 3, 2), (std::array<double, 2>{1, 0}));
  // pow(a, b): the b-derivative only where a > 0.
  EXPECT_EQ(grad2(Opcode::Pow, -2, 3), (std::array<double, 2>{12, 0}));
  EXPECT_EQ(grad2(Opcode::Pow, 0, 2.5), (std::array<double, 2>{0, 0}));
  EXPECT_DOUBLE_EQ(grad2(Opcode::Pow, 2, 3)[1], 8 * std::log(2.0));
  // x^0 = 1 has gradient 0 everywhere, even where x^-1 is infinite or x is NaN.
  EXPECT_EQ(grad2(Opcode::PowInt, 0, 0, 0)[0], 0.0);
  EXPECT_EQ(grad2(Opcode::PowInt, kNaN, 0, 0)[0], 0.0);
  EXPECT_EQ(grad2(Opcode::PowInt, 0, 0, 1)[0], 1.0);
  EXPECT_EQ(grad2(Opcode::PowInt, 2, 0, -2)[0], -2.0 / 8);
  EXPECT_EQ(grad2(Opcode::PowInt, 0, 0, 3)[0], 0.0);
  EXPECT_EQ(grad2(Opcode::PowInt, -0.0, 0, -1)[0], -kInf);
  // Outside the natural domain: NaN value and NaN partials, like the value.
  EXPECT_TRUE(std::isnan(grad2(Opcode::Sqrt, -1, 0)[0]));
  EXPECT_TRUE(std::isnan(grad2(Opcode::Asin, 2, 0)[0]));
  EXPECT_EQ(grad2(Opcode::Sqrt, 0, 0)[0], kInf);
  EXPECT_EQ(grad2(Opcode::Log, 0, 0)[0], kInf);
  // atan2 at the origin has no derivative.
  EXPECT_TRUE(std::isnan(grad2(Opcode::Atan2, 0, 0)[0]));
}

TEST(GradientEvaluator, StructuralZerosAreExactZeros) {
  // F = (x^2 + 1, z * w, y): each component depends on some variables only. Even where the
  // value is infinite or NaN, the partials it cannot depend on are +0.
  TapeBuilder tb(4);
  auto f1 = tb.op(Opcode::Add, tb.op(Opcode::Square, tb.var(0)), tb.constant(1));
  auto f2 = tb.op(Opcode::Mul, tb.var(2), tb.var(3));
  const Tape t = tb.build({f1, f2, tb.var(1)});
  GradientEvaluator<double> ev(t);
  BatchGradientEvaluator<double> bev(t);
  const std::vector<std::array<double, 4>> pts = {{1, 2, 3, 4}, {kInf, kNaN, kInf, 0}};
  const std::array<uint8_t, 12> nonzero = {1, 0, 0, 0, 0, 0, 1, 1, 0, 1, 0, 0};
  for (const auto& x : pts) {
    double v[3], j[12];
    ev.eval(x.data(), v, j);
    for (int e = 0; e < 12; ++e) {
      if (!nonzero[e]) {
        EXPECT_TRUE(j[e] == 0 && !std::signbit(j[e])) << e;
      }
    }
    EXPECT_EQ(j[1 * 4 + 2], x[3]);
    EXPECT_EQ(j[2 * 4 + 1], 1.0);
  }
  // The batched Jacobian overwrites every entry, structural zeros included.
  std::vector<std::vector<double>> xs(4, std::vector<double>(70, 0.5)),
      vs(3, std::vector<double>(70)), js(12, std::vector<double>(70, kNaN));
  std::vector<const double*> xp;
  std::vector<double*> vp, jp;
  for (auto& a : xs) xp.push_back(a.data());
  for (auto& a : vs) vp.push_back(a.data());
  for (auto& a : js) jp.push_back(a.data());
  bev.eval(70, xp.data(), vp.data(), jp.data());
  for (int e = 0; e < 12; ++e)
    for (int i = 0; i < 70; ++i)
      EXPECT_EQ(js[e][i], nonzero[e] ? (e == 0 ? 1.0 : e == 9 ? 1.0 : 0.5) : 0.0);
}

TEST(GradientEvaluator, OtherDimensions) {
  // n = 1, 2 and 6: the evaluators are not specific to R4.
  for (int n : {1, 2, 6}) {
    TapeBuilder tb(n);
    auto acc = tb.op(Opcode::Sin, tb.var(0));
    for (int v = 1; v < n; ++v)
      acc = tb.op(Opcode::Add, acc,
                  tb.op(Opcode::Mul, tb.constant(v + 1), tb.op(Opcode::Square, tb.var(v))));
    const Tape t = tb.build({acc, tb.op(Opcode::Exp, tb.var(n - 1))});
    GradientEvaluator<double> ev(t);
    MpfrTape ref(t);
    for (const auto& p : random_points(n, 50, n)) {
      if (!std::isfinite(p[0]) || std::abs(p[0]) > 10) continue;
      std::vector<double> v(2), j(2 * size_t(n));
      ev.eval(p.data(), v.data(), j.data());
      expect_jacobian_near(j, ref.jacobian(p), 1e-12, "n = " + std::to_string(n));
    }
    check_batch_equals_single<double>(t);
  }
}

TEST(GradientEvaluator, RefusesMoreThan64Variables) {
  TapeBuilder tb(65);
  const Tape t = tb.build({tb.op(Opcode::Add, tb.var(0), tb.var(64))});
  EXPECT_THROW(GradientEvaluator<double>{t}, std::invalid_argument);
  EXPECT_THROW(BatchGradientEvaluator<double>{t}, std::invalid_argument);
  PointEvaluator<double> p(t);  // values have no such limit
  std::vector<double> x(65, 1.0);
  double out;
  p.eval(x.data(), &out);
  EXPECT_EQ(out, 2.0);
}

}  // namespace
}  // namespace surf4
