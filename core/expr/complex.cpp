// The complex builder of the shared grammar: every complex operation written as real nodes of
// an ExprGraph (docs/DESIGN.md §1, "Complex input"). Zero parts are structural: a real value has
// the exact constant 0 as its imaginary part, and products and sums with it are never built, so
// real sub-expressions cost what they cost in real input.
#include "core/expr/complex.h"

#include <numbers>
#include <string>
#include <vector>

#include "core/expr/compile.h"
#include "core/expr/detail/grammar.h"
#include "core/expr/detail/graph.h"
#include "core/expr/detail/parser.h"

namespace surf4 {
namespace {

// A complex value: real and imaginary part, and whether it is known to be a real >= 0 (then
// sqrt, log and real powers stay real).
struct Complex {
  NodeId re, im;
  bool nonneg = false;
};

constexpr std::string_view kComplexFunctions = "exp log sqrt sin cos tan sinh cosh tanh conj re im abs arg";
constexpr std::string_view kRealOnlyFunctions = "asin acos atan atan2 min max pow";

bool listed(std::string_view list, std::string_view name) {
  size_t pos = 0;
  while (pos <= list.size()) {
    size_t end = list.find(' ', pos);
    if (end == std::string_view::npos) end = list.size();
    if (list.substr(pos, end - pos) == name) return true;
    pos = end + 1;
  }
  return false;
}

class ComplexBuilder {
 public:
  using Value = Complex;
  ComplexBuilder(std::string_view text, ExprGraph& g) : text_(text), g_(g), zero_(g.constant(0.0)) {}

  bool real(const Complex& a) const { return is_zero(a.im); }

  Value number(const grammar::Token& t) {
    return {g_.constant(t.value, t.lo, t.hi), zero_, t.lo >= 0.0};
  }
  Value add(Value a, Value b) { return {radd(a.re, b.re), radd(a.im, b.im), a.nonneg && b.nonneg}; }
  Value sub(Value a, Value b) { return {rsub(a.re, b.re), rsub(a.im, b.im)}; }
  Value neg(Value a) { return {rneg(a.re), rneg(a.im)}; }
  Value mul(Value a, Value b) {
    if (a.re == b.re && a.im == b.im) return square(a);
    const bool nonneg = a.nonneg && b.nonneg;
    return {rsub(rmul(a.re, b.re), rmul(a.im, b.im)), radd(rmul(a.re, b.im), rmul(a.im, b.re)), nonneg};
  }
  Value div(Value a, Value b) {
    if (real(b)) return {rdiv(a.re, b.re), rdiv(a.im, b.re), a.nonneg && b.nonneg};
    const NodeId d = radd(sq(b.re), sq(b.im));
    return {rdiv(radd(rmul(a.re, b.re), rmul(a.im, b.im)), d), rdiv(rsub(rmul(a.im, b.re), rmul(a.re, b.im)), d)};
  }
  Value power(Value a, Value b) {
    constexpr int kMaxIntPower = 64;
    const ExprGraph::Node& nb = g_.node(b.re);
    if (real(b) && nb.op == Opcode::Const && nb.enclosure.lo == nb.enclosure.hi &&
        nb.value == std::nearbyint(nb.value) && std::fabs(nb.value) <= kMaxIntPower)
      return powi(a, static_cast<int>(nb.value));
    if (real(a) && real(b) && a.nonneg) return {g_.power(a.re, b.re), zero_, true};
    return exp(mul(b, log(a)));  // the principal a^b
  }

  bool is_function(const std::string& name) const {
    return listed(kComplexFunctions, name) || listed(kRealOnlyFunctions, name);
  }

  Value call(const std::string& name, const std::vector<Value>& args, int column) {
    const int arity = name == "atan2" || name == "min" || name == "max" || name == "pow" ? 2 : 1;
    if (static_cast<int>(args.size()) != arity)
      fail("'" + name + "' takes " + std::to_string(arity) + " argument" + (arity == 1 ? "" : "s") + ", given " +
               std::to_string(args.size()),
           column);
    const Complex& a = args[0];
    if (name == "pow") return power(args[0], args[1]);
    if (listed(kRealOnlyFunctions, name)) {
      for (const Complex& x : args)
        if (!real(x))
          fail("'" + name + "' takes real arguments in complex input, and this one is complex (take re(), im(), "
               "abs() or arg() of it; complex functions: " + std::string(kComplexFunctions) + ")",
               column);
      const Opcode op = name == "asin" ? Opcode::Asin : name == "acos" ? Opcode::Acos : name == "atan" ? Opcode::Atan
                        : name == "atan2" ? Opcode::Atan2 : name == "min" ? Opcode::Min : Opcode::Max;
      if (arity == 1) return {g_.unary(op, a.re), zero_};
      return {g_.binary(op, args[0].re, args[1].re), zero_};
    }
    if (name == "exp") return exp(a);
    if (name == "log") return log(a);
    if (name == "sqrt") return sqrt(a);
    if (name == "sin") return real(a) ? Complex{un(Opcode::Sin, a.re), zero_}
                                      : Complex{rmul(un(Opcode::Sin, a.re), un(Opcode::Cosh, a.im)),
                                                rmul(un(Opcode::Cos, a.re), un(Opcode::Sinh, a.im))};
    if (name == "cos") return real(a) ? Complex{un(Opcode::Cos, a.re), zero_}
                                      : Complex{rmul(un(Opcode::Cos, a.re), un(Opcode::Cosh, a.im)),
                                                rneg(rmul(un(Opcode::Sin, a.re), un(Opcode::Sinh, a.im)))};
    if (name == "sinh") return real(a) ? Complex{un(Opcode::Sinh, a.re), zero_}
                                       : Complex{rmul(un(Opcode::Sinh, a.re), un(Opcode::Cos, a.im)),
                                                 rmul(un(Opcode::Cosh, a.re), un(Opcode::Sin, a.im))};
    if (name == "cosh") return real(a) ? Complex{un(Opcode::Cosh, a.re), zero_, true}
                                       : Complex{rmul(un(Opcode::Cosh, a.re), un(Opcode::Cos, a.im)),
                                                 rmul(un(Opcode::Sinh, a.re), un(Opcode::Sin, a.im))};
    if (name == "tan" || name == "tanh") {
      if (real(a)) return {un(name == "tan" ? Opcode::Tan : Opcode::Tanh, a.re), zero_};
      // tan(x+iy) = (sin 2x + i sinh 2y) / (cos 2x + cosh 2y); tanh swaps the roles.
      const NodeId x2 = rmul(constant(2.0), a.re), y2 = rmul(constant(2.0), a.im);
      const bool t = name == "tan";
      const NodeId d = radd(un(t ? Opcode::Cos : Opcode::Cosh, x2), un(t ? Opcode::Cosh : Opcode::Cos, y2));
      return {rdiv(un(t ? Opcode::Sin : Opcode::Sinh, x2), d), rdiv(un(t ? Opcode::Sinh : Opcode::Sin, y2), d)};
    }
    if (name == "conj") return {a.re, rneg(a.im), a.nonneg};
    if (name == "re") return {a.re, zero_, a.nonneg};
    if (name == "im") return {a.im, zero_};
    if (name == "abs") return {abs(a), zero_, true};
    // arg: the principal argument in (-pi, pi], pi on the negative real axis.
    return {g_.binary(Opcode::Atan2, a.im, a.re), zero_};
  }

  Value name(const std::string& name, int column, bool call_follows) {
    if (name == "u") return {g_.var(0), g_.var(1)};
    if (name == "v") return {g_.var(2), g_.var(3)};
    if (name == "i") return {zero_, constant(1.0)};
    if (name == "x" || name == "y" || name == "z" || name == "w")
      return {g_.var(name == "x" ? 0 : name == "y" ? 1 : name == "z" ? 2 : 3), zero_};
    if (name == "pi")
      return {g_.constant(std::numbers::pi, std::nextafter(std::numbers::pi, 0.0), std::nextafter(std::numbers::pi, 4.0)),
              zero_, true};
    if (name == "e")
      return {g_.constant(std::numbers::e, std::nextafter(std::numbers::e, 0.0), std::nextafter(std::numbers::e, 4.0)),
              zero_, true};
    if (call_follows)
      fail("unknown function '" + name + "' in complex input (functions: " + std::string(kComplexFunctions) +
               "; of real arguments also " + std::string(kRealOnlyFunctions) + ")",
           column);
    fail("unknown variable '" + name +
             "' in complex input (u = x + i*y, v = z + i*w, the unit i, and the real x y z w; maps in x1..xn are real "
             "input, --f)",
         column);
  }

 private:
  [[noreturn]] void fail(const std::string& msg, int column) const {
    throw ExprError(msg, std::string(text_), column);
  }

  NodeId constant(double c) { return g_.constant(c); }
  bool is_zero(NodeId n) const {
    const ExprGraph::Node& k = g_.node(n);
    return k.op == Opcode::Const && k.value == 0.0 && k.enclosure.lo == 0.0 && k.enclosure.hi == 0.0;
  }
  bool is_neg(NodeId n) const { return g_.node(n).op == Opcode::Neg; }

  // Real node operations that never build a node for a structural zero, and fold a negation
  // into the sum or difference it feeds (a - (-b) = a + b exactly, in every evaluator).
  NodeId radd(NodeId a, NodeId b) {
    if (is_zero(a)) return b;
    if (is_zero(b)) return a;
    if (is_neg(b)) return rsub(a, g_.node(b).a);
    if (is_neg(a)) return rsub(b, g_.node(a).a);
    return g_.binary(Opcode::Add, a, b);
  }
  NodeId rsub(NodeId a, NodeId b) {
    if (is_zero(b)) return a;
    if (is_zero(a)) return rneg(b);
    if (is_neg(b)) return radd(a, g_.node(b).a);
    return g_.binary(Opcode::Sub, a, b);
  }
  NodeId rneg(NodeId a) { return is_zero(a) ? zero_ : g_.unary(Opcode::Neg, a); }
  NodeId rmul(NodeId a, NodeId b) {
    if (is_zero(a) || is_zero(b)) return zero_;
    return g_.binary(Opcode::Mul, a, b);
  }
  NodeId rdiv(NodeId a, NodeId b) { return is_zero(a) ? zero_ : g_.binary(Opcode::Div, a, b); }
  NodeId sq(NodeId a) { return is_zero(a) ? zero_ : g_.unary(Opcode::Square, a); }
  NodeId un(Opcode op, NodeId a) { return g_.unary(op, a); }

  NodeId abs(const Complex& a) {
    if (real(a)) return a.nonneg ? a.re : un(Opcode::Abs, a.re);
    return un(Opcode::Sqrt, radd(sq(a.re), sq(a.im)));
  }

  Complex square(const Complex& a) {
    if (real(a)) return {sq(a.re), zero_, true};
    return {rsub(sq(a.re), sq(a.im)), rmul(constant(2.0), rmul(a.re, a.im))};
  }

  // z^n by products: z^3 = x(x^2 - 3y^2) + i y(3x^2 - y^2) (fewer clauses than z^2·z), other
  // exponents by repeated squaring, negative ones as 1 / z^|n|.
  Complex powi(const Complex& a, int n) {
    if (real(a)) return {g_.powi(a.re, n), zero_, a.nonneg || n % 2 == 0};
    if (n < 0) return div({constant(1.0), zero_, true}, powi(a, -n));
    if (n == 0) return {constant(1.0), zero_, true};
    if (n == 1) return a;
    if (n == 2) return square(a);
    if (n == 3) {
      const NodeId x2 = sq(a.re), y2 = sq(a.im), three = constant(3.0);
      return {rmul(a.re, rsub(x2, rmul(three, y2))), rmul(a.im, rsub(rmul(three, x2), y2))};
    }
    Complex r{}, base = a;
    bool have = false;
    for (unsigned k = static_cast<unsigned>(n); k; k >>= 1) {
      if (k & 1u) {
        r = have ? mul(r, base) : base;
        have = true;
      }
      if (k > 1) base = square(base);
    }
    return r;
  }

  Complex exp(const Complex& a) {
    if (real(a)) return {un(Opcode::Exp, a.re), zero_, true};
    if (is_zero(a.re)) return {un(Opcode::Cos, a.im), un(Opcode::Sin, a.im)};
    const NodeId e = un(Opcode::Exp, a.re);
    return {rmul(e, un(Opcode::Cos, a.im)), rmul(e, un(Opcode::Sin, a.im))};
  }

  // The principal logarithm: log|z| + i arg z, arg in (-pi, pi].
  Complex log(const Complex& a) {
    if (real(a) && a.nonneg) return {un(Opcode::Log, a.re), zero_};
    if (real(a)) return {un(Opcode::Log, un(Opcode::Abs, a.re)), g_.binary(Opcode::Atan2, zero_, a.re)};
    return {rmul(constant(0.5), un(Opcode::Log, radd(sq(a.re), sq(a.im)))), g_.binary(Opcode::Atan2, a.im, a.re)};
  }

  // The principal square root (Re >= 0, cut on the negative real axis): sqrt|z| (cos, sin) of
  // arg(z)/2. Through the angle, not (|z| ± x)/2: no cancellation next to the cut, and the
  // interval atan2 encloses both sides of the cut, so the enclosure does too. A real z of
  // either sign takes the same path (arg 0 or pi): sqrt(max(±z, 0)) would have NaN partials.
  Complex sqrt(const Complex& a) {
    if (real(a) && a.nonneg) return {un(Opcode::Sqrt, a.re), zero_, true};
    const NodeId r = un(Opcode::Sqrt, abs(a));
    const NodeId h = rmul(constant(0.5), g_.binary(Opcode::Atan2, a.im, a.re));
    return {rmul(r, un(Opcode::Cos, h)), rmul(r, un(Opcode::Sin, h))};
  }

  std::string_view text_;
  ExprGraph& g_;
  NodeId zero_;
};

// The column of the first comma outside parentheses (the start of a second expression).
int top_level_comma(std::string_view text) {
  int depth = 0;
  for (size_t k = 0; k < text.size(); ++k) {
    if (text[k] == '(') ++depth;
    if (text[k] == ')') --depth;
    if (text[k] == ',' && depth == 0) return static_cast<int>(k);
  }
  return 0;
}

struct Lowered {
  ExprGraph graph{4};
  Complex value{};
  bool real = false;
};

Lowered lower(std::string_view text, const char* what) {
  Lowered out;
  ComplexBuilder b(text, out.graph);
  const std::vector<Complex> values = grammar::Parser<ComplexBuilder>(text, b).map();
  if (values.size() != 1)
    throw ExprError(std::string(what) + " found " + std::to_string(values.size()) +
                        " comma-separated expressions (one complex equation G = 0 stands for both real ones, "
                        "Re G = 0 and Im G = 0; a real map \"F1, F2\" in x y z w goes to --f)",
                    std::string(text), top_level_comma(text));
  out.value = values[0];
  out.real = b.real(values[0]);
  return out;
}

}  // namespace

Tape compile_complex_equation(std::string_view text) {
  Lowered l = lower(text, "complex input takes one equation G(u, v) = 0:");
  if (l.real)
    throw ExprError("this G is real-valued, so G = 0 is one real equation (a 3-manifold in R4, not a surface): "
                    "write a complex equation such as \"v^2 - u\", or a real map \"F1, F2\" with --f",
                    std::string(text), 0);
  return l.graph.flatten({l.value.re, l.value.im}, variable_names(4));
}

Tape compile_complex_value(std::string_view text) {
  Lowered l = lower(text, "a complex value is one expression:");
  return l.graph.flatten({l.value.re, l.value.im}, variable_names(4));
}

Tape compile_complex_real(std::string_view text) {
  Lowered l = lower(text, "expected one expression:");
  if (!l.real)
    throw ExprError("this expression has complex values; a real value is needed here: take re(), im(), abs() "
                    "or arg() of it",
                    std::string(text), 0);
  return l.graph.flatten({l.value.re}, variable_names(4));
}

bool uses_complex_input(std::string_view text) {
  for (size_t k = 0; k < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[k]);
    if (std::isdigit(c) || c == '.') {
      // A number, with its exponent: "1e-3" names no variable e.
      while (k < text.size() && (std::isalnum(static_cast<unsigned char>(text[k])) || text[k] == '.')) ++k;
      continue;
    }
    if (std::isalpha(c) || c == '_') {
      size_t j = k;
      while (j < text.size() && (std::isalnum(static_cast<unsigned char>(text[j])) || text[j] == '_')) ++j;
      const std::string_view word = text.substr(k, j - k);
      if (word == "u" || word == "v" || word == "i" || word == "conj" || word == "re" || word == "im" || word == "arg")
        return true;
      k = j;
      continue;
    }
    ++k;
  }
  return false;
}

Tape compile_real_expression(std::string_view text) {
  return uses_complex_input(text) ? compile_complex_real(text) : compile_scalar(text, 4);
}

}  // namespace surf4
