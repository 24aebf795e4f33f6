// Point evaluation: every opcode against libm (a typed suite over every point evaluator
// backend), IEEE edge cases, batched against single bit for bit, float against double, and the
// register program the evaluators run.
#include "core/eval/point_evaluator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "core/ops/point_ops.h"
#include "core/eval/point_program.h"
#include "tests/support/eval_backends.h"
#include "tests/support/point_test_support.h"

namespace surf4 {
namespace {

using testing::composite_tapes;
using testing::random_points;
using testing::TapeBuilder;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Where each operation is sampled: operand a in [lo, hi], b in [blo, bhi]. The ranges go past
// the natural domains on purpose (NaN there is part of the contract).
struct OpCase {
  Opcode op;
  double lo, hi, blo, bhi;
};
const std::vector<OpCase>& op_cases() {
  static const std::vector<OpCase> cases = {
      {Opcode::Neg, -10, 10, 0, 0},    {Opcode::Add, -10, 10, -10, 10},
      {Opcode::Sub, -10, 10, -10, 10}, {Opcode::Mul, -10, 10, -10, 10},
      {Opcode::Div, -10, 10, -3, 3},   {Opcode::Square, -10, 10, 0, 0},
      {Opcode::PowInt, -3, 3, 0, 0},   {Opcode::Pow, -1, 4, -3, 3},
      {Opcode::Sqrt, -1, 9, 0, 0},     {Opcode::Exp, -20, 20, 0, 0},
      {Opcode::Log, -1, 10, 0, 0},     {Opcode::Sin, -50, 50, 0, 0},
      {Opcode::Cos, -50, 50, 0, 0},    {Opcode::Tan, -5, 5, 0, 0},
      {Opcode::Sinh, -10, 10, 0, 0},   {Opcode::Cosh, -10, 10, 0, 0},
      {Opcode::Tanh, -5, 5, 0, 0},     {Opcode::Asin, -1.2, 1.2, 0, 0},
      {Opcode::Acos, -1.2, 1.2, 0, 0}, {Opcode::Atan, -20, 20, 0, 0},
      {Opcode::Atan2, -3, 3, -3, 3},   {Opcode::Abs, -10, 10, 0, 0},
      {Opcode::Min, -10, 10, -10, 10}, {Opcode::Max, -10, 10, -10, 10},
  };
  return cases;
}
const std::vector<int> kPowIntExponents = {-5, -3, -2, -1, 0, 1, 3, 4, 5, 7, 10, 17};

// The reference: std:: functions called directly (the float overloads for float).
template <typename T>
T reference(Opcode op, T a, T b, int imm) {
  switch (op) {
    case Opcode::Neg:
      return -a;
    case Opcode::Add:
      return a + b;
    case Opcode::Sub:
      return a - b;
    case Opcode::Mul:
      return a * b;
    case Opcode::Div:
      return a / b;
    case Opcode::Square:
      return a * a;
    case Opcode::PowInt:
      return std::pow(a, T(imm));  // compared within ulps, see below
    case Opcode::Pow:
      return std::pow(a, b);
    case Opcode::Sqrt:
      return std::sqrt(a);
    case Opcode::Exp:
      return std::exp(a);
    case Opcode::Log:
      return std::log(a);
    case Opcode::Sin:
      return std::sin(a);
    case Opcode::Cos:
      return std::cos(a);
    case Opcode::Tan:
      return std::tan(a);
    case Opcode::Sinh:
      return std::sinh(a);
    case Opcode::Cosh:
      return std::cosh(a);
    case Opcode::Tanh:
      return std::tanh(a);
    case Opcode::Asin:
      return std::asin(a);
    case Opcode::Acos:
      return std::acos(a);
    case Opcode::Atan:
      return std::atan(a);
    case Opcode::Atan2:
      return std::atan2(a, b);
    case Opcode::Abs:
      return std::fabs(a);
    case Opcode::Min:
      return std::fmin(a, b);  // no NaN operands in the random sweep
    case Opcode::Max:
      return std::fmax(a, b);
    default:
      ADD_FAILURE() << "no reference for " << name(op);
      return a;
  }
}

Tape op_tape(Opcode op, int imm = 0) {
  TapeBuilder tb(2);
  auto r = arity(op) == 2 ? tb.op(op, tb.var(0), tb.var(1)) : tb.op(op, tb.var(0), tb.var(0), imm);
  return tb.build({r});
}

// Same bits, NaN equal to NaN.
template <typename T>
bool same(T a, T b) {
  return (std::isnan(a) && std::isnan(b)) || (a == b && std::signbit(a) == std::signbit(b));
}

TEST(PointEvaluator, EveryOpcodeHasATestCase) {
  std::set<Opcode> covered;
  for (const OpCase& c : op_cases()) covered.insert(c.op);
  for (int i = 0; i < kOpcodeCount; ++i) {
    const Opcode op = static_cast<Opcode>(i);
    if (op == Opcode::Const || op == Opcode::Var) continue;
    EXPECT_TRUE(covered.count(op)) << "no test case for " << name(op);
  }
}

// Distance in units in the last place (0 for equal values and for two NaNs).
template <typename T>
double ulps(T got, T want) {
  if (std::isnan(got) && std::isnan(want)) return 0;
  if (std::isnan(got) || std::isnan(want)) return std::numeric_limits<double>::infinity();
  if (got == want) return 0;
  const T scale = std::max(std::abs(want), std::numeric_limits<T>::min());
  return std::abs(double(got) - double(want)) / double(scale * std::numeric_limits<T>::epsilon());
}

// Libm mode: libm's bits exactly. Vector mode: libmvec's documented bound (4 ulp from the
// exact value, so within 5 of libm's result). A typed suite, run on every point evaluator
// backend (tests/support/eval_backends.h): a new backend is one adapter there and one entry here.
template <typename Backend>
class PointAccuracy : public ::testing::Test {
 protected:
  using T = typename Backend::Scalar;
  static void check_against_libm(PointMath math) {
    std::mt19937_64 rng(7);
    for (const OpCase& c : op_cases()) {
      const std::vector<int> imms = c.op == Opcode::PowInt ? kPowIntExponents : std::vector<int>{0};
      for (int imm : imms) {
        const Tape tape = op_tape(c.op, imm);
        Backend ev(tape, math);
        std::uniform_real_distribution<double> da(c.lo, c.hi), db(c.blo, c.bhi);
        constexpr int kCount = 2000;
        std::vector<T> x(2 * kCount), out(kCount);
        for (int i = 0; i < kCount; ++i) x[2 * i] = T(da(rng)), x[2 * i + 1] = T(db(rng));
        ev.eval(kCount, x.data(), out.data());
        for (int i = 0; i < kCount; ++i) {
          const T a = x[2 * i], b = x[2 * i + 1];
          const T want = reference<T>(c.op, a, b, imm);
          if (c.op == Opcode::PowInt) {
            // Products round once per step: a few ulps from pow's correctly rounded result.
            const T tol = 4 * std::abs(imm) * std::numeric_limits<T>::epsilon() * std::abs(want);
            ASSERT_NEAR(out[i], want, tol) << "x^" << imm << " at x = " << a;
          } else if (math == PointMath::Libm) {
            ASSERT_TRUE(same(out[i], want)) << name(c.op) << "(" << a << ", " << b << ") = " << out[i]
                                            << ", libm says " << want;
          } else {
            ASSERT_LE(ulps(out[i], want), 5.0) << name(c.op) << "(" << a << ", " << b << ") = " << out[i]
                                               << ", libm says " << want;
          }
        }
      }
    }
  }
};
using PointBackends = ::testing::Types<testing::SinglePointBackend<double>, testing::SinglePointBackend<float>,
                                       testing::BatchPointBackend<double>, testing::BatchPointBackend<float>>;
TYPED_TEST_SUITE(PointAccuracy, PointBackends, testing::EvalBackendName);

TYPED_TEST(PointAccuracy, EveryOpcodeMatchesLibm) { TestFixture::check_against_libm(PointMath::Libm); }
TYPED_TEST(PointAccuracy, VectorMathWithinUlpsOfLibm) { TestFixture::check_against_libm(PointMath::Vector); }

double eval1(Opcode op, double a, double b = 0, int imm = 0, PointMath math = PointMath::Libm) {
  const Tape t = op_tape(op, imm);
  PointEvaluator<double> ev(t, math);
  const double x[2] = {a, b};
  double out;
  ev.eval(x, &out);
  return out;
}

TEST(PointEvaluator, IeeeEdgeCases) {
  for (PointMath math : {PointMath::Libm, PointMath::Vector}) {
    SCOPED_TRACE(math == PointMath::Libm ? "libm" : "vector");
    auto f = [math](Opcode op, double a, double b = 0) { return eval1(op, a, b, 0, math); };
    EXPECT_TRUE(std::isnan(f(Opcode::Sqrt, -1)));
    EXPECT_TRUE(std::isnan(f(Opcode::Log, -1)));
    EXPECT_EQ(f(Opcode::Log, 0), -kInf);
    EXPECT_EQ(f(Opcode::Div, 1, 0), kInf);
    EXPECT_EQ(f(Opcode::Div, -1, 0), -kInf);
    EXPECT_TRUE(std::isnan(f(Opcode::Div, 0, 0)));
    EXPECT_TRUE(std::isnan(f(Opcode::Asin, 1.5)));
    EXPECT_TRUE(std::isnan(f(Opcode::Acos, -1.5)));
    EXPECT_TRUE(std::isnan(f(Opcode::Pow, -2, 0.5)));
    EXPECT_EQ(f(Opcode::Pow, -2, 3), -8);
    EXPECT_EQ(f(Opcode::Exp, -kInf), 0);
    EXPECT_EQ(f(Opcode::Exp, 1000), kInf);
    EXPECT_EQ(f(Opcode::Atan2, 0, 0), 0.0);
    EXPECT_NEAR(f(Opcode::Atan2, 1, 0), M_PI / 2, 1e-15);
    // A zero of either sign is 0: on the negative x-axis the angle is pi (as the interval
    // evaluator, which cannot tell -0 from 0, encloses it), never libm's -pi for y = -0.
    EXPECT_EQ(f(Opcode::Atan2, -0.0, -1), f(Opcode::Atan2, 0.0, -1));
    EXPECT_GT(f(Opcode::Atan2, -0.0, -1), 3.14);
    EXPECT_EQ(f(Opcode::Atan2, 0.0, -0.0), 0.0);
    EXPECT_EQ(f(Opcode::Atan2, -0.0, -0.0), 0.0);
    // min/max propagate NaN from either side.
    EXPECT_TRUE(std::isnan(f(Opcode::Min, kNaN, 1)));
    EXPECT_TRUE(std::isnan(f(Opcode::Min, 1, kNaN)));
    EXPECT_TRUE(std::isnan(f(Opcode::Max, kNaN, 1)));
    EXPECT_TRUE(std::isnan(f(Opcode::Max, 1, kNaN)));
    EXPECT_EQ(f(Opcode::Min, -kInf, 1), -kInf);
    EXPECT_EQ(f(Opcode::Max, -kInf, 1), 1);
  }
}

TEST(PointEvaluator, IntegerPowers) {
  // x^0 = 1 everywhere, as pow has it (NaN and inf included).
  for (double x : {0.0, -0.0, 2.5, -7.0, kInf, -kInf, kNaN})
    EXPECT_EQ(eval1(Opcode::PowInt, x, 0, 0), 1.0) << x;
  // Negative exponents are reciprocals of the products: x^-2 = 1/(x*x).
  for (double x : {0.1, -0.3, 3.0, 1e-5, 7.25}) {
    EXPECT_EQ(eval1(Opcode::PowInt, x, 0, -2), 1 / (x * x));
    EXPECT_EQ(eval1(Opcode::PowInt, x, 0, -1), 1 / x);
    EXPECT_EQ(eval1(Opcode::PowInt, x, 0, 3), x * (x * x));
    EXPECT_EQ(eval1(Opcode::PowInt, x, 0, 1), x);
  }
  EXPECT_EQ(eval1(Opcode::PowInt, 0.0, 0, -2), kInf);
  EXPECT_EQ(eval1(Opcode::PowInt, -0.0, 0, -1), -kInf);
  EXPECT_EQ(eval1(Opcode::PowInt, -2.0, 0, 3), -8.0);
  EXPECT_EQ(eval1(Opcode::PowInt, -2.0, 0, 10), 1024.0);
  EXPECT_EQ(eval1(Opcode::PowInt, 2.0, 0, -10), 1.0 / 1024);
  EXPECT_EQ(eval1(Opcode::PowInt, 10.0, 0, 400), kInf);
  EXPECT_EQ(eval1(Opcode::PowInt, 10.0, 0, -400), 0.0);
  // Extreme exponents must not overflow the exponent arithmetic.
  EXPECT_EQ(eval1(Opcode::PowInt, 1.0, 0, std::numeric_limits<int32_t>::min()), 1.0);
  EXPECT_EQ(eval1(Opcode::PowInt, -1.0, 0, std::numeric_limits<int32_t>::max()), -1.0);
}

// The fusion of sin/cos into one sincos call assumes glibc's sincos returns sin's and cos's
// bits exactly; if a libm ever breaks that, this says so before the evaluators disagree.
TEST(PointEvaluator, SincosMatchesSinAndCos) {
  std::mt19937_64 rng(3);
  for (double scale : {1e-8, 1.0, 10.0, 1e3, 1e6, 1e20}) {
    std::uniform_real_distribution<double> d(-scale, scale);
    for (int i = 0; i < 20000; ++i) {
      const double x = d(rng);
      double s, c;
      point_ops::sincos(x, &s, &c);
      ASSERT_TRUE(same(s, std::sin(x)) && same(c, std::cos(x))) << x;
      const float xf = float(x);
      float sf, cf;
      point_ops::sincos(xf, &sf, &cf);
      ASSERT_TRUE(same(sf, std::sin(xf)) && same(cf, std::cos(xf))) << xf;
    }
  }
}

template <typename T>
void check_batch_equals_single(const Tape& tape, PointMath math) {
  const int n = tape.num_vars, m = tape.num_outputs();
  PointEvaluator<T> single(tape, math);
  BatchPointEvaluator<T> batch(tape, math);
  for (int count : {1, 5, 16, 17, 255, 256, 300, 1000}) {
    auto pts = random_points(n, count, 11 + count);
    std::vector<std::vector<T>> xs(n, std::vector<T>(count)), outs(m, std::vector<T>(count));
    std::vector<const T*> xp;
    std::vector<T*> op;
    for (int v = 0; v < n; ++v) {
      for (int i = 0; i < count; ++i) xs[v][i] = T(pts[i][v]);
      xp.push_back(xs[v].data());
    }
    for (auto& o : outs) op.push_back(o.data());
    batch.eval(count, xp.data(), op.data());
    std::vector<T> x(n), out(m);
    for (int i = 0; i < count; ++i) {
      for (int v = 0; v < n; ++v) x[v] = xs[v][i];
      single.eval(x.data(), out.data());
      for (int k = 0; k < m; ++k)
        ASSERT_TRUE(same(out[k], outs[k][i]))
            << "count " << count << " point " << i << " output " << k;
    }
  }
}

TEST(BatchPointEvaluator, EqualsSingleBitForBitOnEveryOpcode) {
  for (const OpCase& c : op_cases())
    for (int imm : c.op == Opcode::PowInt ? kPowIntExponents : std::vector<int>{0}) {
      SCOPED_TRACE(std::string(name(c.op)) + " " + std::to_string(imm));
      for (PointMath math : {PointMath::Libm, PointMath::Vector}) {
        check_batch_equals_single<double>(op_tape(c.op, imm), math);
        check_batch_equals_single<float>(op_tape(c.op, imm), math);
      }
    }
}

TEST(BatchPointEvaluator, EqualsSingleBitForBitOnCompositeTapes) {
  for (const Tape& t : composite_tapes())
    for (PointMath math : {PointMath::Libm, PointMath::Vector}) {
      check_batch_equals_single<double>(t, math);
      check_batch_equals_single<float>(t, math);
    }
}

TEST(PointEvaluator, FloatAgreesWithDouble) {
  for (const Tape& t : composite_tapes()) {
    PointEvaluator<double> d(t);
    PointEvaluator<float> f(t);
    const int n = t.num_vars, m = t.num_outputs();
    for (const auto& p : random_points(n, 2000, 5)) {
      if (!std::isfinite(p[0]) || std::abs(p[0]) > 10) continue;
      std::vector<float> xf(p.begin(), p.end()), of(m);
      std::vector<double> xd(xf.begin(), xf.end()), od(m);  // the same (float) point
      d.eval(xd.data(), od.data());
      f.eval(xf.data(), of.data());
      for (int k = 0; k < m; ++k) {
        if (!std::isfinite(od[k])) continue;
        // x^-3 near its pole amplifies the rounding of x - w: relative tolerance there.
        EXPECT_NEAR(of[k], od[k], 1e-4 * (1 + std::abs(od[k]))) << "output " << k;
      }
    }
  }
}

TEST(PointEvaluator, FusedPairsGiveTheUnfusedValues) {
  // cos(x)*cosh(y) with and without sin(x), sinh(y) elsewhere in the tape.
  TapeBuilder alone(2), paired(2);
  auto a1 = alone.op(Opcode::Mul, alone.op(Opcode::Cos, alone.var(0)),
                     alone.op(Opcode::Cosh, alone.var(1)));
  auto p1 = paired.op(Opcode::Mul, paired.op(Opcode::Cos, paired.var(0)),
                      paired.op(Opcode::Cosh, paired.var(1)));
  auto p2 = paired.op(Opcode::Mul, paired.op(Opcode::Sin, paired.var(0)),
                      paired.op(Opcode::Sinh, paired.var(1)));
  const Tape ta = alone.build({a1}), tp = paired.build({p1, p2});
  PointProgram prog = PointProgram::build(tp);
  int fused = 0;
  for (const PointInstr& in : prog.code) fused += in.out2 != kNoRegister;
  EXPECT_EQ(fused, 2);
  EXPECT_EQ(prog.code.size(), tp.clauses.size() - 2);
  PointEvaluator<double> ea(ta), ep(tp);
  for (const auto& p : random_points(2, 500, 9)) {
    double va, vp[2];
    ea.eval(p.data(), &va);
    ep.eval(p.data(), vp);
    ASSERT_TRUE(same(va, vp[0]));
    ASSERT_TRUE(same(vp[1], std::sin(p[0]) * std::sinh(p[1])));
  }
}

TEST(PointProgram, ReusesRegistersOfDeadValues) {
  // sum_{k<500} (x + k)^2: 1000 clauses but only a handful of values live at any time.
  TapeBuilder tb(1);
  auto acc = tb.op(Opcode::Square, tb.var(0));
  double want_at_half = 0.25;
  for (int k = 1; k < 500; ++k) {
    acc = tb.op(Opcode::Add, acc,
                tb.op(Opcode::Square, tb.op(Opcode::Add, tb.var(0), tb.constant(k))));
    want_at_half += (0.5 + k) * (0.5 + k);
  }
  const Tape t = tb.build({acc});
  const PointProgram p = PointProgram::build(t);
  EXPECT_LE(p.num_registers, t.first_clause_slot() + 4);
  PointEvaluator<double> ev(t);
  const double x = 0.5;
  double out;
  ev.eval(&x, &out);
  EXPECT_DOUBLE_EQ(out, want_at_half);
}

TEST(PointProgram, OutputsMayBeVariablesConstantsOrRepeated) {
  TapeBuilder tb(2);
  auto s = tb.op(Opcode::Add, tb.var(0), tb.var(1));
  auto c = tb.constant(4.5);
  const Tape t = tb.build({tb.var(1), c, s, s});
  PointEvaluator<double> ev(t);
  BatchPointEvaluator<double> bev(t);
  const double x[2] = {1, 2};
  double out[4];
  ev.eval(x, out);
  EXPECT_EQ(out[0], 2);
  EXPECT_EQ(out[1], 4.5);
  EXPECT_EQ(out[2], 3);
  EXPECT_EQ(out[3], 3);
  const double* xp[2] = {&x[0], &x[1]};
  double o[4];
  double* op[4] = {&o[0], &o[1], &o[2], &o[3]};
  bev.eval(1, xp, op);
  EXPECT_EQ(o[0], 2);
  EXPECT_EQ(o[1], 4.5);
  EXPECT_EQ(o[3], 3);
}

TEST(PointProgram, RejectsMalformedTapes) {
  TapeBuilder tb(2);
  Tape t = tb.build({tb.op(Opcode::Add, tb.var(0), tb.var(1))});
  Tape bad = t;
  bad.clauses[0].a = bad.clauses[0].out;  // reads itself
  EXPECT_THROW(PointProgram::build(bad), std::invalid_argument);
  bad = t;
  bad.outputs[0] = 99;
  EXPECT_THROW(PointProgram::build(bad), std::invalid_argument);
  bad = t;
  bad.clauses[0].out = 0;
  EXPECT_THROW(PointEvaluator<double>{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace surf4
