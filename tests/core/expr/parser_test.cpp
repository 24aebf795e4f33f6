// Parser and compiler: accepted forms, precedence and associativity, deduplication and
// folding, and every rejected form with the column of its fault.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/expr/compile.h"
#include "core/expr/presets.h"

namespace surf4 {
namespace {

// Evaluates a tape at a point with plain doubles, independently of the evaluator classes,
// so parser semantics are checked against hand-written C++.
double eval_at(const Tape& t, int out, double x, double y = 0, double z = 0, double w = 0) {
  std::vector<double> s(t.num_slots());
  double v[4] = {x, y, z, w};
  for (int i = 0; i < t.num_vars; ++i) s[i] = v[i];
  for (size_t k = 0; k < t.constants.size(); ++k) s[t.first_constant_slot() + k] = t.constants[k].value;
  for (const Clause& c : t.clauses) {
    double a = s[c.a], b = s[c.b], r = 0;
    switch (c.op) {
      case Opcode::Neg: r = -a; break;
      case Opcode::Add: r = a + b; break;
      case Opcode::Sub: r = a - b; break;
      case Opcode::Mul: r = a * b; break;
      case Opcode::Div: r = a / b; break;
      case Opcode::Square: r = a * a; break;
      case Opcode::PowInt: r = std::pow(a, c.imm); break;
      case Opcode::Pow: r = std::pow(a, b); break;
      case Opcode::Sqrt: r = std::sqrt(a); break;
      case Opcode::Exp: r = std::exp(a); break;
      case Opcode::Log: r = std::log(a); break;
      case Opcode::Sin: r = std::sin(a); break;
      case Opcode::Cos: r = std::cos(a); break;
      case Opcode::Tan: r = std::tan(a); break;
      case Opcode::Sinh: r = std::sinh(a); break;
      case Opcode::Cosh: r = std::cosh(a); break;
      case Opcode::Tanh: r = std::tanh(a); break;
      case Opcode::Asin: r = std::asin(a); break;
      case Opcode::Acos: r = std::acos(a); break;
      case Opcode::Atan: r = std::atan(a); break;
      case Opcode::Atan2: r = std::atan2(a, b); break;
      case Opcode::Abs: r = std::fabs(a); break;
      case Opcode::Min: r = std::fmin(a, b); break;
      case Opcode::Max: r = std::fmax(a, b); break;
      default: ADD_FAILURE() << "unexpected op in tape";
    }
    s[c.out] = r;
  }
  return s[t.outputs[out]];
}

double eval1(const std::string& text, double x, double y = 0, double z = 0, double w = 0) {
  return eval_at(compile_scalar(text), 0, x, y, z, w);
}

TEST(Parser, PrecedenceAndAssociativity) {
  EXPECT_DOUBLE_EQ(eval1("1 + 2*3", 0), 7);
  EXPECT_DOUBLE_EQ(eval1("(1 + 2)*3", 0), 9);
  EXPECT_DOUBLE_EQ(eval1("8 - 3 - 2", 0), 3);      // left associative
  EXPECT_DOUBLE_EQ(eval1("16 / 4 / 2", 0), 2);     // left associative
  EXPECT_DOUBLE_EQ(eval1("2^3^2", 0), 512);        // right associative: 2^(3^2)
  EXPECT_DOUBLE_EQ(eval1("-x^2", 3), -9);          // -(x^2)
  EXPECT_DOUBLE_EQ(eval1("(-x)^2", 3), 9);
  EXPECT_DOUBLE_EQ(eval1("2^-1", 0), 0.5);         // unary minus in an exponent
  EXPECT_DOUBLE_EQ(eval1("2^-x^2", 1), 0.5);       // 2^(-(x^2))
  EXPECT_DOUBLE_EQ(eval1("--x", 2), 2);
  EXPECT_DOUBLE_EQ(eval1("+x", 2), 2);
  EXPECT_DOUBLE_EQ(eval1("x*-y", 2, 3), -6);
  EXPECT_DOUBLE_EQ(eval1("-2*x + 1", 2), -3);
  EXPECT_DOUBLE_EQ(eval1("x - -y", 2, 3), 5);
}

TEST(Parser, NumbersConstantsFunctions) {
  EXPECT_DOUBLE_EQ(eval1("1e-3", 0), 1e-3);
  EXPECT_DOUBLE_EQ(eval1("2.5E+2", 0), 250);
  EXPECT_DOUBLE_EQ(eval1(".5", 0), 0.5);
  EXPECT_DOUBLE_EQ(eval1("3.", 0), 3);
  EXPECT_DOUBLE_EQ(eval1("pi", 0), M_PI);
  EXPECT_DOUBLE_EQ(eval1("e", 0), M_E);
  EXPECT_DOUBLE_EQ(eval1("atan2(y, x)", 1, 1), M_PI / 4);
  EXPECT_DOUBLE_EQ(eval1("pow(x, 0.5)", 4), 2);
  EXPECT_DOUBLE_EQ(eval1("min(x, y) + max(x, y)", 2, 5), 7);
  EXPECT_DOUBLE_EQ(eval1("abs(x) + sqrt(y) + exp(0) + log(e)", -2, 9), 7);
  EXPECT_NEAR(eval1("sin(x)^2 + cos(x)^2", 0.7), 1, 1e-15);
  EXPECT_NEAR(eval1("cosh(x)^2 - sinh(x)^2", 0.7), 1, 1e-14);
  EXPECT_NEAR(eval1("tan(x) - sin(x)/cos(x)", 0.7), 0, 1e-15);
  EXPECT_NEAR(eval1("tanh(asin(x)) + acos(x) + atan(x)", 0.3),
              std::tanh(std::asin(0.3)) + std::acos(0.3) + std::atan(0.3), 1e-15);
}

TEST(Parser, VariablesAndMaps) {
  Tape t = compile_map("y - 2*z*w, x - z^2 + w^2");
  ASSERT_EQ(t.num_outputs(), 2);
  EXPECT_DOUBLE_EQ(eval_at(t, 0, 1, 2, 3, 4), 2 - 24);
  EXPECT_DOUBLE_EQ(eval_at(t, 1, 1, 2, 3, 4), 1 - 9 + 16);
  // x1..x4 alias x y z w.
  Tape u = compile_map("x1 + 10*x2 + 100*x3 + 1000*x4");
  EXPECT_DOUBLE_EQ(eval_at(u, 0, 1, 2, 3, 4), 4321);
  // Other dimensions: x1..xn; x y z for n = 3.
  Tape v = compile_map("x6 - x1, x + y + z", 6);
  EXPECT_EQ(v.num_vars, 6);
  EXPECT_EQ(v.var_names[5], "x6");
  Tape r3 = compile_map("x^2 + y^2 + z^2 - 1", 3);
  EXPECT_EQ(r3.num_vars, 3);
  EXPECT_THROW(compile_map("w", 3), ExprError);
  EXPECT_THROW(compile_map("x5", 4), ExprError);
  EXPECT_THROW(compile_map("x0", 4), ExprError);
}

TEST(Compiler, DeduplicatesAcrossComponents) {
  // x*y appears three times; one clause computes it.
  Tape t = compile_map("x*y + 1, sin(x*y), y*x");
  int muls = 0;
  for (const Clause& c : t.clauses) muls += c.op == Opcode::Mul;
  EXPECT_EQ(muls, 1) << t.to_string();
  EXPECT_EQ(t.outputs.size(), 3u);
}

TEST(Compiler, FoldsConstantsAndRecognisesPowers) {
  Tape t = compile_scalar("2*3 + x^2 + x^3 + x^1 + x^0 + pow(x, 2)");
  int square = 0, powi = 0, pow = 0, mul = 0;
  for (const Clause& c : t.clauses) {
    square += c.op == Opcode::Square;
    powi += c.op == Opcode::PowInt;
    pow += c.op == Opcode::Pow;
    mul += c.op == Opcode::Mul;
  }
  EXPECT_EQ(square, 1) << t.to_string();  // x^2 and pow(x,2) are one node
  EXPECT_EQ(powi, 1);
  EXPECT_EQ(pow, 0);
  EXPECT_EQ(mul, 0);  // 2*3 folded
  EXPECT_DOUBLE_EQ(eval_at(t, 0, 2), 6 + 4 + 8 + 2 + 1 + 4);
  Tape c = compile_scalar("(1 + 2) * pi");
  EXPECT_TRUE(c.clauses.empty());
  ASSERT_EQ(c.constants.size(), 1u);
  EXPECT_LT(c.constants[0].lo, c.constants[0].hi);  // inexact: a true enclosure of 3*pi
  EXPECT_LE(c.constants[0].lo, 3 * M_PI);
  EXPECT_GE(c.constants[0].hi, 3 * M_PI);
  Tape neg = compile_scalar("x^-2");
  ASSERT_EQ(neg.clauses.size(), 1u);
  EXPECT_EQ(neg.clauses[0].op, Opcode::PowInt);
  EXPECT_EQ(neg.clauses[0].imm, -2);
  Tape real = compile_scalar("x^0.5");
  EXPECT_EQ(real.clauses.back().op, Opcode::Pow);
}

TEST(Compiler, LiteralEnclosures) {
  auto only_constant = [](const std::string& s) {
    Tape t = compile_scalar(s);
    EXPECT_EQ(t.constants.size(), 1u) << s;
    return t.constants.at(0);
  };
  TapeConstant half = only_constant("0.5");
  EXPECT_EQ(half.lo, 0.5);
  EXPECT_EQ(half.hi, 0.5);
  TapeConstant big = only_constant("1.44e2");  // 144, exact
  EXPECT_EQ(big.lo, 144);
  EXPECT_EQ(big.hi, 144);
  TapeConstant tenth = only_constant("0.1");  // not a dyadic: a two-ulp enclosure
  EXPECT_LT(tenth.lo, 0.1);
  EXPECT_GT(tenth.hi, 0.1);
  EXPECT_EQ(tenth.value, 0.1);
  TapeConstant q = only_constant("1.250");
  EXPECT_EQ(q.lo, 1.25);
  EXPECT_EQ(q.hi, 1.25);
}

TEST(Compiler, AllPresetsCompile) {
  for (const Preset& p : presets()) {
    Tape t = compile_map(p.map);
    EXPECT_EQ(t.num_outputs(), 2) << p.name;
    EXPECT_GT(t.clauses.size(), 1u) << p.name;
  }
  // Preset a at a point on its surface: (x, y) = ((z+iw)^2).
  Tape a = compile_map(find_preset("a")->map);
  double z = 0.3, w = -1.1;
  EXPECT_NEAR(eval_at(a, 0, z * z - w * w, 2 * z * w, z, w), 0, 1e-15);
  EXPECT_NEAR(eval_at(a, 1, z * z - w * w, 2 * z * w, z, w), 0, 1e-15);
  EXPECT_EQ(find_preset("nope"), nullptr);
}

struct BadCase {
  const char* text;
  int column;           // 0-based
  const char* message;  // a substring of the message
};

class ParserErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(ParserErrors, NamesTheColumnWithACaret) {
  const BadCase& c = GetParam();
  try {
    compile_map(c.text);
    FAIL() << "accepted: " << c.text;
  } catch (const ExprError& e) {
    EXPECT_EQ(e.column(), c.column) << c.text << "\n" << e.what();
    EXPECT_NE(e.message().find(c.message), std::string::npos) << e.what();
    std::string what = e.what();
    EXPECT_NE(what.find("column " + std::to_string(c.column + 1)), std::string::npos) << what;
    // The caret line puts '^' under the column.
    std::string caret = "\n  " + std::string(c.column, ' ') + "^";
    EXPECT_NE(what.find(caret), std::string::npos) << what;
  }
}

INSTANTIATE_TEST_SUITE_P(
    All, ParserErrors,
    ::testing::Values(BadCase{"2x", 1, "implicit multiplication"},
                      BadCase{"x + 2(y)", 5, "implicit multiplication"},
                      BadCase{"(x)(y)", 3, "implicit multiplication"},
                      BadCase{"x y", 2, "implicit multiplication"},
                      BadCase{"2exp(x)", 1, "implicit multiplication"},
                      BadCase{"foo(x)", 0, "unknown function 'foo'"},
                      BadCase{"x + q", 4, "unknown variable 'q'"},
                      BadCase{"sin x", 0, "needs parentheses"},
                      BadCase{"(x + 1", 0, "never closed"},
                      BadCase{"x + 1)", 5, "')' without '('"},
                      BadCase{"sin(x", 3, "never closed"},
                      BadCase{"atan2(x)", 0, "takes 2 arguments, given 1"},
                      BadCase{"sin(x, y)", 0, "takes 1 argument, given 2"},
                      BadCase{"min()", 0, "takes 2 arguments, given 0"},
                      BadCase{"", 0, "empty expression"},
                      BadCase{"   ", 3, "empty expression"},
                      BadCase{"x,", 2, "empty component"},
                      BadCase{",x", 0, "empty component"},
                      BadCase{"x +", 3, "unexpected end"},
                      BadCase{"x * / y", 4, "expected an operand"},
                      BadCase{"1e", 0, "malformed number"},
                      BadCase{"1e+", 0, "malformed number"},
                      BadCase{"1.2.3", 3, "more than one decimal point"},
                      BadCase{"x ** 2", 2, "'**'"},
                      BadCase{"x # 2", 2, "unexpected character '#'"},
                      BadCase{"1e999", 0, "out of range"},
                      BadCase{"()", 1, "empty parentheses"},
                      BadCase{"x + (y, z)", 6, "','"}));

TEST(Parser, ScalarRejectsMaps) {
  EXPECT_THROW(compile_scalar("x, y"), ExprError);
}

TEST(Parser, DeepNestingDoesNotOverflow) {
  auto nested = [](int n) {
    std::string s;
    for (int i = 0; i < n; ++i) s += "(";
    s += "x";
    for (int i = 0; i < n; ++i) s += "+1)";
    return s;
  };
  EXPECT_NO_THROW(compile_scalar(nested(500)));
  EXPECT_THROW(compile_scalar(nested(20000)), ExprError);  // an error, not a stack overflow
  std::string sins;
  for (int i = 0; i < 20000; ++i) sins += "sin(";
  EXPECT_THROW(compile_scalar(sins + "x"), ExprError);
}

}  // namespace
}  // namespace surf4
