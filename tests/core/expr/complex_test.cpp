// Complex input: F = (Re G, Im G) and its Jacobian against std::complex<long double>, Cauchy–
// Riemann for analytic G, interval soundness across the branch cuts (MPFR values of the tape
// and the complex oracle), the presets' complex forms (clauses, values, samples), and errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "core/eval/gradient_evaluator.h"
#include "core/eval/interval_evaluator.h"
#include "core/eval/point_evaluator.h"
#include "core/expr/compile.h"
#include "core/expr/complex.h"
#include "core/expr/presets.h"
#include "core/sample/sampler.h"
#include "tests/support/interval_test_oracle.h"

namespace surf4 {
namespace {

using C = std::complex<long double>;
const C I(0.0L, 1.0L);

struct Case {
  const char* text;
  std::function<C(C u, C v)> g;
  bool analytic;
  bool has_cut;  // a branch cut along the negative real axis of u (or v, see cut_on_v)
  bool cut_on_v = false;
};

// Every operation and function of complex input, each against its textbook definition.
const std::vector<Case>& cases() {
  static const std::vector<Case> k = {
      {"u*v + 2.5", [](C u, C v) { return u * v + 2.5L; }, true, false},
      {"u/v - u", [](C u, C v) { return u / v - u; }, true, false},
      {"u^2 - v^2 - 0.5", [](C u, C v) { return u * u - v * v - 0.5L; }, true, false},
      {"u^3 - v", [](C u, C v) { return u * u * u - v; }, true, false},
      {"v^2 - u^5 + u", [](C u, C v) { return v * v - u * u * u * u * u + u; }, true, false},
      {"u^-2 + v^7", [](C u, C v) { return 1.0L / (u * u) + std::pow(v, 7); }, true, false},
      {"exp(v) - sin(u) - (1 + 0.5*i)", [](C u, C v) { return std::exp(v) - std::sin(u) - C(1.0L, 0.5L); }, true, false},
      {"log(u) - v", [](C u, C v) { return std::log(u) - v; }, true, true},
      {"v - sqrt(u)", [](C u, C v) { return v - std::sqrt(u); }, true, true},
      {"cos(u) + v", [](C u, C v) { return std::cos(u) + v; }, true, false},
      {"tan(u) - v", [](C u, C v) { return std::tan(u) - v; }, true, false},
      {"sinh(u) + cosh(v)", [](C u, C v) { return std::sinh(u) + std::cosh(v); }, true, false},
      {"tanh(u)*v", [](C u, C v) { return std::tanh(u) * v; }, true, false},
      {"u^v", [](C u, C v) { return std::exp(v * std::log(u)); }, true, true},
      {"u^0.5 + 2^v", [](C u, C v) { return std::exp(0.5L * std::log(u)) + std::exp(v * std::log(2.0L)); }, true, true},
      {"i*u - conj(v)", [](C u, C v) { return I * u - std::conj(v); }, false, false},
      {"re(u) + i*im(v) - u*v", [](C u, C v) { return u.real() + I * v.imag() - u * v; }, false, false},
      {"abs(u) + i*arg(v)", [](C u, C v) { return std::abs(u) + I * std::arg(v); }, false, true, true},
      {"x*u + i*w - y", [](C u, C v) { return u.real() * u + I * v.imag() - u.imag(); }, false, false},
      {"sqrt(x) + i*log(-2)*v", [](C u, C v) { return std::sqrt(C(u.real(), 0.0L)) + I * std::log(C(-2.0L, 0.0L)) * v; },
       false, false},
      {"pow(u, 2) + atan2(y, x)*v", [](C u, C v) { return u * u + std::atan2(u.imag(), u.real()) * v; }, false, true},
  };
  return k;
}

C oracle(const Case& c, const long double* p) { return c.g(C(p[0], p[1]), C(p[2], p[3])); }

// Away from the cut (and the origin) by more than `margin`, where G is smooth.
bool near_cut(const Case& c, const double* p, double margin) {
  if (!c.has_cut) return false;
  const double re = c.cut_on_v ? p[2] : p[0], im = c.cut_on_v ? p[3] : p[1];
  return (re < margin && std::fabs(im) < margin) || std::hypot(p[0], p[1]) < margin || std::hypot(p[2], p[3]) < margin;
}

TEST(ComplexInput, ValuesAndJacobiansMatchComplexArithmetic) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-2.0, 2.0);
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.text);
    const Tape t = compile_complex_equation(c.text);
    ASSERT_EQ(t.num_outputs(), 2);
    GradientEvaluator<double> ge(t);
    int checked = 0;
    for (int k = 0; k < 400 && checked < 200; ++k) {
      double p[4] = {U(rng), U(rng), U(rng), U(rng)};
      if (near_cut(c, p, 0.05) || std::hypot(p[2], p[3]) < 0.1) continue;  // u/v, v^-n: away from v = 0
      const long double lp[4] = {p[0], p[1], p[2], p[3]};
      const C g = oracle(c, lp);
      if (!(std::abs(g) < 1e6L)) continue;  // tan near a pole
      double F[2], J[8];
      ge.eval(p, F, J);
      const double scale = 1.0 + static_cast<double>(std::abs(g));
      EXPECT_NEAR(F[0], static_cast<double>(g.real()), 1e-12 * scale);
      EXPECT_NEAR(F[1], static_cast<double>(g.imag()), 1e-12 * scale);
      // Partials by central differences in long double.
      for (int j = 0; j < 4; ++j) {
        const long double h = 1e-7L;
        long double a[4] = {lp[0], lp[1], lp[2], lp[3]}, b[4] = {lp[0], lp[1], lp[2], lp[3]};
        a[j] += h, b[j] -= h;
        const C d = (oracle(c, a) - oracle(c, b)) / (2 * h);
        const double dscale = 1.0 + static_cast<double>(std::abs(d));
        EXPECT_NEAR(J[j], static_cast<double>(d.real()), 1e-6 * dscale) << "dRe/dx" << j;
        EXPECT_NEAR(J[4 + j], static_cast<double>(d.imag()), 1e-6 * dscale) << "dIm/dx" << j;
      }
      if (c.analytic) {
        // Cauchy–Riemann in u = x + iy and in v = z + iw: dRe/dx = dIm/dy, dRe/dy = -dIm/dx.
        for (int j : {0, 2}) {
          const double s = 1.0 + std::fabs(J[j]) + std::fabs(J[j + 1]);
          EXPECT_NEAR(J[j], J[4 + j + 1], 1e-12 * s);
          EXPECT_NEAR(J[j + 1], -J[4 + j], 1e-12 * s);
        }
      }
      ++checked;
    }
    EXPECT_GE(checked, 100);
  }
}

TEST(ComplexInput, PrincipalBranchesOnTheCut) {
  // On the negative real axis the principal branch is the limit from above: arg = pi,
  // sqrt(-4) = 2i, log(-1) = i*pi.
  const Tape s = compile_complex_value("sqrt(u)"), l = compile_complex_value("log(u)");
  PointEvaluator<double> es(s), el(l);
  const double p[4] = {-4.0, 0.0, 0.0, 0.0}, q[4] = {-1.0, 0.0, 0.0, 0.0};
  double r[2];
  es.eval(p, r);
  EXPECT_NEAR(r[0], 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(r[1], 2.0);
  el.eval(q, r);
  EXPECT_DOUBLE_EQ(r[0], 0.0);
  EXPECT_DOUBLE_EQ(r[1], std::numbers::pi);
}

// Random boxes of every size, boxes across the cut of u (x < 0, y around 0) and boxes holding
// u = 0 or v = 0: each enclosure must hold the tape's exact (256-bit) value and the complex
// oracle's value at corners, interior points and points just above and below the cut.
TEST(ComplexInput, IntervalEnclosuresAreSoundAcrossCuts) {
  testing::BoxGen gen(11);
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.text);
    const Tape t = compile_complex_equation(c.text);
    IntervalEvaluator ie(t);
    testing::MpfrJacobian mp(t);
    int checked = 0;
    for (int k = 0; k < 120; ++k) {
      Interval box[4];
      const int kind = k % 4;
      for (int j = 0; j < 4; ++j) box[j] = gen.around(gen.uniform(-2.5, 2.5), gen.log_uniform(1e-6, 2.0));
      if (kind == 1) {  // across the negative real axis of u (and of v)
        box[0] = {-gen.uniform(0.5, 2.5), -gen.uniform(0.0, 0.4)};
        box[1] = {-gen.log_uniform(1e-12, 0.5), gen.log_uniform(1e-12, 0.5)};
        box[2] = {-gen.uniform(0.5, 2.5), gen.uniform(-0.4, 0.4)};
        box[3] = {-gen.log_uniform(1e-12, 0.5), gen.log_uniform(1e-12, 0.5)};
      } else if (kind == 2) {  // holding u = 0
        box[0] = {-gen.log_uniform(1e-9, 1.0), gen.log_uniform(1e-9, 1.0)};
        box[1] = {-gen.log_uniform(1e-9, 1.0), gen.log_uniform(1e-9, 1.0)};
      }
      Interval out[2];
      ie.eval(box, out);
      std::vector<double> xs[4];
      for (int j = 0; j < 4; ++j) xs[j] = gen.samples(box[j], 3);
      // Just above and just below the axis, and on it.
      for (int j : {1, 3})
        for (double e : {1e-300, -1e-300, 1e-9, -1e-9})
          if (box[j].contains(e)) xs[j].push_back(e);
      for (int s = 0; s < 60; ++s) {
        double p[4];
        for (int j = 0; j < 4; ++j) p[j] = xs[j][static_cast<size_t>(gen.pick(static_cast<int>(xs[j].size())))];
        if (mp.eval(p, 1) == testing::MpfrJacobian::kOutside) continue;
        for (int o = 0; o < 2; ++o) {
          ASSERT_TRUE(testing::encloses(out[o], mp.value(o)))
              << "component " << o << " at " << p[0] << "," << p[1] << "," << p[2] << "," << p[3] << " box "
              << box[0].lo << ".." << box[0].hi << " " << box[1].lo << ".." << box[1].hi << " " << box[2].lo << ".."
              << box[2].hi << " " << box[3].lo << ".." << box[3].hi << ": [" << out[o].lo << ", " << out[o].hi << "]";
        }
        const long double lp[4] = {p[0], p[1], p[2], p[3]};
        const C g = oracle(c, lp);
        if (std::isfinite(static_cast<double>(g.real())) && std::isfinite(static_cast<double>(g.imag()))) {
          const long double slack = 1e-15L * (1.0L + std::abs(g));
          EXPECT_LE(out[0].lo, g.real() + slack) << "at " << p[0] << "," << p[1] << "," << p[2] << "," << p[3];
          EXPECT_GE(out[0].hi, g.real() - slack);
          EXPECT_LE(out[1].lo, g.imag() + slack);
          EXPECT_GE(out[1].hi, g.imag() - slack);
        }
        ++checked;
      }
    }
    EXPECT_GT(checked, 400);
  }
}

TEST(ComplexInput, SqrtOverTheCutEnclosesBothSides) {
  const Tape t = compile_complex_value("sqrt(u)");
  IntervalEvaluator ie(t);
  const Interval box[4] = {{-2.0, -1.0}, {-0.01, 0.01}, {0.0, 0.0}, {0.0, 0.0}};
  Interval out[2];
  ie.eval(box, out);
  // Above the cut Im sqrt(u) is near +sqrt(2), below near -sqrt(2).
  EXPECT_LE(out[1].lo, -1.414);
  EXPECT_GE(out[1].hi, 1.414);
  EXPECT_LE(out[0].lo, 0.0);
}

TEST(ComplexInput, PresetFormsAreNoLongerAndEqualTheRealForms) {
  int forms = 0;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-2.0, 2.0);
  for (const Preset& p : presets()) {
    if (p.complex_form.empty()) continue;
    SCOPED_TRACE(std::string(p.name));
    ++forms;
    const Tape real = compile_map(p.map), cx = compile_complex_equation(p.complex_form);
    EXPECT_LE(cx.clauses.size(), real.clauses.size()) << cx.to_string() << "\nvs\n" << real.to_string();
    PointEvaluator<double> er(real), ec(cx);
    for (int k = 0; k < 100; ++k) {
      const double x[4] = {U(rng), U(rng), U(rng), U(rng)};
      double a[2], b[2];
      er.eval(x, a);
      ec.eval(x, b);
      // The same two equations, in either order (preset a lists Im first).
      const double same = std::max(std::fabs(a[0] - b[0]), std::fabs(a[1] - b[1]));
      const double swapped = std::max(std::fabs(a[0] - b[1]), std::fabs(a[1] - b[0]));
      EXPECT_LT(std::min(same, swapped), 1e-12 * (1 + std::fabs(a[0]) + std::fabs(a[1])));
    }
  }
  EXPECT_EQ(forms, 6);  // a, c, e, h, i, cos
}

double nearest_sq(const PointSet& ps, const float* q) {
  double best = INFINITY;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const float* p = ps.point(i);
    double d = 0;
    for (int j = 0; j < 4; ++j) d += (double(p[j]) - q[j]) * (double(p[j]) - q[j]);
    best = std::min(best, d);
  }
  return best;
}

double directed_hausdorff(const PointSet& a, const PointSet& b) {
  double h = 0;
  for (std::size_t i = 0; i < a.size(); ++i) h = std::max(h, nearest_sq(b, a.point(i)));
  return std::sqrt(h);
}

TEST(ComplexInput, PresetFormsSampleTheSameSurface) {
  SampleOptions opt;
  opt.depth = 14;
  opt.refine = 0;
  opt.threads = 2;
  const Box domain = Box::cube(4, -2, 2);
  for (const Preset& p : presets()) {
    if (p.complex_form.empty()) continue;
    SCOPED_TRACE(std::string(p.name));
    const PointSet a = sample(compile_map(p.map), domain, opt), b = sample(compile_complex_equation(p.complex_form), domain, opt);
    ASSERT_GT(a.size(), 50u);
    ASSERT_GT(b.size(), 50u);
    EXPECT_LT(directed_hausdorff(a, b), a.leaf_diagonal);
    EXPECT_LT(directed_hausdorff(b, a), a.leaf_diagonal);
  }
}

TEST(ComplexInput, SquareRootGraphHasOnlyTheRightHalfPlane) {
  SampleOptions opt;
  opt.depth = 16;
  opt.refine = 1;
  opt.threads = 2;
  const PointSet ps = sample(compile_complex_equation("v - sqrt(u)"), Box::cube(4, -2, 2), opt);
  ASSERT_GT(ps.size(), 200u);
  float min_re_v = INFINITY;
  for (std::size_t i = 0; i < ps.size(); ++i) min_re_v = std::min(min_re_v, ps.point(i)[2]);
  EXPECT_GE(min_re_v, -1e-6f);
  EXPECT_LT(min_re_v, 0.1f);  // and it reaches the cut's image, Re v = 0
}

int error_column(const std::function<void()>& f) {
  try {
    f();
  } catch (const ExprError& e) {
    return e.column();
  }
  return -1;
}

std::string error_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const ExprError& e) {
    return e.what();
  }
  return "";
}

TEST(ComplexInput, ErrorsNameTheColumnAndTheExpectedForm) {
  EXPECT_EQ(error_column([] { compile_complex_equation("v^2 - u^3 +"); }), 11);
  EXPECT_EQ(error_column([] { compile_complex_equation("u - v, atan2(x, y)"); }), 5);
  EXPECT_NE(error_message([] { compile_complex_equation("u - v, u + v"); }).find("one equation"), std::string::npos);
  EXPECT_EQ(error_column([] { compile_complex_equation("u + 2v"); }), 5);
  EXPECT_NE(error_message([] { compile_complex_equation("u + foo(v)"); }).find("unknown function 'foo' in complex input"),
            std::string::npos);
  EXPECT_NE(error_message([] { compile_complex_equation("u + a"); }).find("unknown variable 'a'"), std::string::npos);
  EXPECT_NE(error_message([] { compile_complex_equation("atan(u) - v"); }).find("takes real arguments"), std::string::npos);
  EXPECT_NE(error_message([] { compile_complex_equation("abs(u) - 1"); }).find("real-valued"), std::string::npos);
  EXPECT_NE(error_message([] { compile_complex_real("u^2"); }).find("complex values"), std::string::npos);
  // u and v in real input say where they belong.
  EXPECT_NE(error_message([] { compile_map("x - u, y"); }).find("--g"), std::string::npos);
  EXPECT_EQ(error_column([] { compile_map("x - u, y"); }), 4);
  EXPECT_NE(error_message([] { compile_map("conj(x), y"); }).find("complex input"), std::string::npos);
}

TEST(ComplexInput, RealExpressionsOfComplexSubexpressions) {
  EXPECT_TRUE(uses_complex_input("arg(u)"));
  EXPECT_TRUE(uses_complex_input("abs(v)"));
  EXPECT_TRUE(uses_complex_input("re(v) + 1e-3"));
  EXPECT_FALSE(uses_complex_input("atan2(y, x) + 1e-3"));
  EXPECT_FALSE(uses_complex_input("sqrt(x^2 + y^2)"));
  const double p[4] = {-1.0, 0.5, 0.3, -2.0};
  double r = 0;
  PointEvaluator<double> arg(compile_real_expression("arg(u)"));
  arg.eval(p, &r);
  EXPECT_DOUBLE_EQ(r, std::atan2(0.5, -1.0));
  PointEvaluator<double> abs(compile_real_expression("abs(v)"));
  abs.eval(p, &r);
  EXPECT_DOUBLE_EQ(r, std::sqrt(0.3 * 0.3 + 4.0));
  PointEvaluator<double> rev(compile_real_expression("re(v^2)"));
  rev.eval(p, &r);
  EXPECT_DOUBLE_EQ(r, 0.3 * 0.3 - 4.0);
  PointEvaluator<double> plain(compile_real_expression("atan2(y, x)"));  // real input is unchanged
  plain.eval(p, &r);
  EXPECT_DOUBLE_EQ(r, std::atan2(0.5, -1.0));
}

}  // namespace
}  // namespace surf4
