// Lexer and recursive-descent parser for surf4 expressions. Grammar, loosest first:
//   map := expr (',' expr)*       expr := term (('+'|'-') term)*
//   term := unary (('*'|'/') unary)*      unary := ('-'|'+') unary | power
//   power := primary ('^' unary)?  (right associative; -x^2 = -(x^2); 2^-x allowed)
//   primary := number | pi | e | variable | function '(' args ')' | '(' expr ')'
#include "core/expr/detail/parser.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <numbers>

#include "core/expr/compile.h"
#include "core/util/printable.h"

namespace surf4 {
namespace {

enum class Tok { Number, Ident, Plus, Minus, Star, Slash, Caret, LParen, RParen, Comma, End };

struct Token {
  Tok kind;
  int column;
  std::string_view text;
  double value = 0, lo = 0, hi = 0;  // numbers: nearest double and exact-value enclosure
};

// Rigorous enclosure of a decimal literal M * 10^E: exact when the double equals it,
// else the two neighbours of the correctly rounded strtod result.
void enclose_literal(std::string_view digits, int exp10, double value, double& lo, double& hi) {
  lo = hi = value;
  uint64_t m = 0;
  bool fits = true;
  for (char c : digits) {
    if (m > (UINT64_MAX - 9) / 10) { fits = false; break; }
    m = m * 10 + static_cast<uint64_t>(c - '0');
  }
  bool exact = false;
  if (fits && m == 0) {
    exact = true;
  } else if (fits && exp10 >= 0 && exp10 <= 19) {
    uint64_t p = 1;
    bool ok = true;
    for (int i = 0; i < exp10; ++i) {
      if (p > UINT64_MAX / 10) { ok = false; break; }
      p *= 10;
    }
    if (ok && m <= (uint64_t{1} << 53) / p) exact = true;  // m*10^E < 2^53: integer, exact
  } else if (fits && exp10 < 0 && exp10 >= -27) {
    uint64_t five = 1;
    for (int i = 0; i < -exp10; ++i) five *= 5;
    if (m % five == 0) {
      uint64_t q = m / five;  // value = q / 2^k exactly
      if (q <= (uint64_t{1} << 53) && std::ldexp(static_cast<double>(q), exp10) == value) exact = true;
    }
  }
  if (!exact) {
    lo = std::nextafter(value, -std::numeric_limits<double>::infinity());
    hi = std::nextafter(value, std::numeric_limits<double>::infinity());
  }
}

class Lexer {
 public:
  explicit Lexer(std::string_view text) : text_(text) {}

  std::vector<Token> run() {
    std::vector<Token> out;
    size_t i = 0;
    while (true) {
      while (i < text_.size() && std::isspace(static_cast<unsigned char>(text_[i]))) ++i;
      if (i >= text_.size()) break;
      char c = text_[i];
      int col = static_cast<int>(i);
      if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
        out.push_back(number(i));
        continue;
      }
      if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        size_t j = i;
        while (j < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[j])) || text_[j] == '_')) ++j;
        out.push_back({Tok::Ident, col, text_.substr(i, j - i)});
        i = j;
        continue;
      }
      Tok k;
      switch (c) {
        case '+': k = Tok::Plus; break;
        case '-': k = Tok::Minus; break;
        case '*':
          if (i + 1 < text_.size() && text_[i + 1] == '*')
            throw ExprError("'**' is not an operator; write x^2 for powers", std::string(text_), col);
          k = Tok::Star;
          break;
        case '/': k = Tok::Slash; break;
        case '^': k = Tok::Caret; break;
        case '(': k = Tok::LParen; break;
        case ')': k = Tok::RParen; break;
        case ',': k = Tok::Comma; break;
        default: {
          std::string msg = "unexpected character '";
          if (std::isprint(static_cast<unsigned char>(c))) msg += c;
          else msg += escape_byte(static_cast<unsigned char>(c));
          msg += "'";
          throw ExprError(msg, std::string(text_), col);
        }
      }
      out.push_back({k, col, text_.substr(i, 1)});
      ++i;
    }
    out.push_back({Tok::End, static_cast<int>(text_.size()), {}});
    return out;
  }

 private:
  Token number(size_t& i) {
    const size_t start = i;
    std::string digits;  // mantissa digits without the point
    int exp10 = 0;
    bool any_digit = false;
    while (i < text_.size() && std::isdigit(static_cast<unsigned char>(text_[i]))) {
      digits += text_[i++];
      any_digit = true;
    }
    if (i < text_.size() && text_[i] == '.') {
      ++i;
      while (i < text_.size() && std::isdigit(static_cast<unsigned char>(text_[i]))) {
        digits += text_[i++];
        --exp10;
        any_digit = true;
      }
    }
    if (!any_digit) throw ExprError("a number needs digits", std::string(text_), static_cast<int>(start));
    if (i < text_.size() && (text_[i] == 'e' || text_[i] == 'E')) {
      // Only an exponent if a digit (after an optional sign) follows; "2e" is malformed,
      // and "2exp(x)" is implicit multiplication, which the parser reports.
      size_t j = i + 1;
      if (j < text_.size() && (text_[j] == '+' || text_[j] == '-')) ++j;
      if (j < text_.size() && std::isdigit(static_cast<unsigned char>(text_[j]))) {
        bool neg = text_[i + 1] == '-';
        long e = 0;
        while (j < text_.size() && std::isdigit(static_cast<unsigned char>(text_[j]))) {
          if (e < 100000) e = e * 10 + (text_[j] - '0');
          ++j;
        }
        exp10 += static_cast<int>(neg ? -e : e);
        i = j;
      } else if (j == i + 1 && j < text_.size() && std::isalpha(static_cast<unsigned char>(text_[j]))) {
        // "2ex..." : leave the identifier for the implicit-multiplication error.
      } else {
        throw ExprError("malformed number: exponent needs digits (e.g. 1e-3)", std::string(text_),
                        static_cast<int>(start));
      }
    }
    if (i < text_.size() && text_[i] == '.')
      throw ExprError("malformed number: more than one decimal point", std::string(text_), static_cast<int>(i));
    std::string lexeme(text_.substr(start, i - start));
    errno = 0;
    double v = std::strtod(lexeme.c_str(), nullptr);
    if (std::isinf(v))
      throw ExprError("number out of range", std::string(text_), static_cast<int>(start));
    Token t{Tok::Number, static_cast<int>(start), text_.substr(start, i - start), v};
    // Strip leading zeros so the integer mantissa check sees the significant digits.
    size_t nz = digits.find_first_not_of('0');
    enclose_literal(nz == std::string::npos ? std::string_view("0") : std::string_view(digits).substr(nz),
                    exp10, v, t.lo, t.hi);
    return t;
  }

  std::string_view text_;
};

struct FunctionEntry {
  std::string_view name;
  Opcode op;
  int arity;
};

std::vector<FunctionEntry> function_table() {
  std::vector<FunctionEntry> out;
#define SURF4_FN_ENTRY(name, str, ar, fn) \
  if (std::string_view(fn).size()) out.push_back({fn, Opcode::name, ar});
  SURF4_OPCODES(SURF4_FN_ENTRY)
#undef SURF4_FN_ENTRY
  return out;
}

class Parser {
 public:
  Parser(std::string_view text, ExprGraph& g) : text_(text), g_(g), toks_(Lexer(text).run()) {}

  std::vector<NodeId> map() {
    std::vector<NodeId> out;
    if (peek().kind == Tok::End) fail("empty expression", peek().column);
    while (true) {
      if (peek().kind == Tok::Comma || peek().kind == Tok::End)
        fail("empty component: expected an expression", peek().column);
      out.push_back(expr());
      if (peek().kind == Tok::Comma) { next(); continue; }
      if (peek().kind == Tok::End) break;
      if (peek().kind == Tok::RParen) fail("unbalanced parentheses: ')' without '('", peek().column);
      fail("unexpected '" + std::string(peek().text) + "' after a complete expression", peek().column);
    }
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& msg, int column) const {
    throw ExprError(msg, std::string(text_), column);
  }
  const Token& peek() const { return toks_[pos_]; }
  const Token& next() { return toks_[pos_++]; }

  NodeId expr() {
    NodeId lhs = term();
    while (peek().kind == Tok::Plus || peek().kind == Tok::Minus) {
      Opcode op = next().kind == Tok::Plus ? Opcode::Add : Opcode::Sub;
      lhs = g_.binary(op, lhs, term());
    }
    return lhs;
  }

  NodeId term() {
    NodeId lhs = unary();
    while (peek().kind == Tok::Star || peek().kind == Tok::Slash) {
      Opcode op = next().kind == Tok::Star ? Opcode::Mul : Opcode::Div;
      lhs = g_.binary(op, lhs, unary());
    }
    return lhs;
  }

  NodeId unary() {
    // Every nesting level (parentheses, calls, signs, exponents) passes through here; a
    // bound keeps hostile input from overflowing the stack.
    constexpr int kMaxNesting = 1000;
    struct Depth {
      int& d;
      explicit Depth(int& v) : d(v) { ++d; }
      ~Depth() { --d; }
    } guard(depth_);
    if (depth_ > kMaxNesting)
      fail("expression nested deeper than " + std::to_string(kMaxNesting) + " levels", peek().column);
    if (peek().kind == Tok::Minus) {
      next();
      return g_.unary(Opcode::Neg, unary());
    }
    if (peek().kind == Tok::Plus) {
      next();
      return unary();
    }
    return power();
  }

  NodeId power() {
    NodeId base = primary();
    if (peek().kind == Tok::Caret) {
      next();
      return g_.power(base, unary());  // right associative: a^b^c = a^(b^c)
    }
    return base;
  }

  // After a complete operand, another operand may not follow directly.
  void reject_juxtaposition() const {
    const Token& t = peek();
    if (t.kind == Tok::Number || t.kind == Tok::Ident || t.kind == Tok::LParen) {
      const Token& prev = toks_[pos_ - 1];
      std::string hint = std::string(prev.text) + "*" + std::string(t.text);
      fail("implicit multiplication is not supported; write '" + hint + "'", t.column);
    }
  }

  NodeId primary() {
    NodeId n = primary_inner();
    reject_juxtaposition();
    return n;
  }

  NodeId primary_inner() {
    const Token& t = peek();
    switch (t.kind) {
      case Tok::Number:
        next();
        return g_.constant(t.value, t.lo, t.hi);
      case Tok::LParen: {
        next();
        if (peek().kind == Tok::RParen) fail("empty parentheses", peek().column);
        NodeId inner = expr();
        if (peek().kind == Tok::Comma) fail("unexpected ',' inside parentheses", peek().column);
        if (peek().kind != Tok::RParen) fail("unbalanced parentheses: '(' is never closed", t.column);
        next();
        return inner;
      }
      case Tok::Ident:
        return identifier();
      case Tok::RParen:
        fail("unbalanced parentheses: ')' without '('", t.column);
      case Tok::End:
        fail("unexpected end of expression: expected an operand", t.column);
      default:
        fail("expected an operand, found '" + std::string(t.text) + "'", t.column);
    }
  }

  NodeId identifier() {
    const Token t = next();
    const std::string name(t.text);
    for (const FunctionEntry& f : functions_) {
      if (f.name != name) continue;
      if (peek().kind != Tok::LParen) {
        std::string msg = "function '";
        msg += name;
        msg += "' needs parentheses: ";
        msg += name;
        msg += "(...)";
        fail(msg, t.column);
      }
      const Token open = next();
      std::vector<NodeId> args;
      if (peek().kind != Tok::RParen) {
        while (true) {
          if (peek().kind == Tok::Comma || peek().kind == Tok::RParen)
            fail("missing argument of '" + name + "'", peek().column);
          args.push_back(expr());
          if (peek().kind == Tok::Comma) { next(); continue; }
          break;
        }
      }
      if (peek().kind != Tok::RParen) fail("unbalanced parentheses: '(' is never closed", open.column);
      next();
      if (static_cast<int>(args.size()) != f.arity)
        fail("'" + name + "' takes " + std::to_string(f.arity) + " argument" + (f.arity == 1 ? "" : "s") +
                 ", given " + std::to_string(args.size()),
             t.column);
      return f.arity == 1 ? g_.unary(f.op, args[0]) : g_.binary(f.op, args[0], args[1]);
    }
    if (name == "pi") return g_.constant(std::numbers::pi, std::nextafter(std::numbers::pi, 0.0),
                                         std::nextafter(std::numbers::pi, 4.0));
    if (name == "e") return g_.constant(std::numbers::e, std::nextafter(std::numbers::e, 0.0),
                                        std::nextafter(std::numbers::e, 4.0));
    int v = variable_index(name);
    if (v >= 0) return g_.var(v);
    if (peek().kind == Tok::LParen) fail("unknown function '" + name + "'", t.column);
    fail("unknown variable '" + name + "' (variables: " + variable_list() + ")", t.column);
  }

  int variable_index(const std::string& name) const {
    static constexpr std::string_view kXyzw[] = {"x", "y", "z", "w"};
    const int n = g_.num_vars();
    for (int i = 0; i < 4 && i < n; ++i)
      if (name == kXyzw[i]) return i;
    if (name.size() >= 2 && name[0] == 'x' && name[1] != '0') {
      int k = 0;
      for (size_t i = 1; i < name.size(); ++i) {
        if (!std::isdigit(static_cast<unsigned char>(name[i])) || k > 1000) return -1;
        k = k * 10 + (name[i] - '0');
      }
      if (k >= 1 && k <= n) return k - 1;
    }
    return -1;
  }

  std::string variable_list() const {
    const int n = g_.num_vars();
    std::string s;
    for (const std::string& v : variable_names(n)) s += (s.empty() ? "" : " ") + v;
    if (n <= 4) s += n == 1 ? " or x1" : " or x1..x" + std::to_string(n);
    return s;
  }

  std::string_view text_;
  ExprGraph& g_;
  std::vector<Token> toks_;
  size_t pos_ = 0;
  int depth_ = 0;
  std::vector<FunctionEntry> functions_ = function_table();
};

}  // namespace

std::vector<std::string> variable_names(int num_vars) {
  std::vector<std::string> out;
  if (num_vars > 0) out.reserve(static_cast<std::size_t>(num_vars));
  static constexpr const char* kXyzw[] = {"x", "y", "z", "w"};
  for (int i = 0; i < num_vars; ++i)
    out.push_back(num_vars <= 4 ? std::string(kXyzw[i]) : std::string("x").append(std::to_string(i + 1)));
  return out;
}

std::vector<NodeId> parse_map(std::string_view text, ExprGraph& graph) {
  return Parser(text, graph).map();
}

}  // namespace surf4
