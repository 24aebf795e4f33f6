// The grammar shared by real and complex input (docs/DESIGN.md §1): the lexer and a
// recursive-descent parser over a Builder that gives the tokens their meaning. Loosest first:
//   map := expr (',' expr)*       expr := term (('+'|'-') term)*
//   term := unary (('*'|'/') unary)*      unary := ('-'|'+') unary | power
//   power := primary ('^' unary)?  (right associative; -x^2 = -(x^2); 2^-x allowed)
//   primary := number | name | function '(' args ')' | '(' expr ')'
// A Builder has a Value type and: number(token), add/sub/mul/div(a, b), neg(a),
// power(base, exponent), is_function(name), call(name, args, column), name(name, column);
// the last two throw ExprError for what they do not know.
#pragma once

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "core/expr/compile.h"
#include "core/util/printable.h"

namespace surf4::grammar {

enum class Tok { Number, Ident, Plus, Minus, Star, Slash, Caret, LParen, RParen, Comma, End };

struct Token {
  Tok kind;
  int column;
  std::string_view text;
  double value = 0, lo = 0, hi = 0;  // numbers: nearest double and exact-value enclosure
};

// Rigorous enclosure of a decimal literal M * 10^E: exact when the double equals it,
// else the two neighbours of the correctly rounded strtod result.
inline void enclose_literal(std::string_view digits, int exp10, double value, double& lo, double& hi) {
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

template <typename Builder>
class Parser {
 public:
  using Value = typename Builder::Value;
  Parser(std::string_view text, Builder& b) : text_(text), b_(b), toks_(Lexer(text).run()) {}

  std::vector<Value> map() {
    std::vector<Value> out;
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

  Value expr() {
    Value lhs = term();
    while (peek().kind == Tok::Plus || peek().kind == Tok::Minus) {
      const bool plus = next().kind == Tok::Plus;
      Value rhs = term();
      lhs = plus ? b_.add(lhs, rhs) : b_.sub(lhs, rhs);
    }
    return lhs;
  }

  Value term() {
    Value lhs = unary();
    while (peek().kind == Tok::Star || peek().kind == Tok::Slash) {
      const bool star = next().kind == Tok::Star;
      Value rhs = unary();
      lhs = star ? b_.mul(lhs, rhs) : b_.div(lhs, rhs);
    }
    return lhs;
  }

  Value unary() {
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
      return b_.neg(unary());
    }
    if (peek().kind == Tok::Plus) {
      next();
      return unary();
    }
    return power();
  }

  Value power() {
    Value base = primary();
    if (peek().kind == Tok::Caret) {
      next();
      return b_.power(base, unary());  // right associative: a^b^c = a^(b^c)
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

  Value primary() {
    Value n = primary_inner();
    reject_juxtaposition();
    return n;
  }

  Value primary_inner() {
    const Token& t = peek();
    switch (t.kind) {
      case Tok::Number:
        next();
        return b_.number(t);
      case Tok::LParen: {
        next();
        if (peek().kind == Tok::RParen) fail("empty parentheses", peek().column);
        Value inner = expr();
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

  Value identifier() {
    const Token t = next();
    const std::string name(t.text);
    if (b_.is_function(name)) {
      if (peek().kind != Tok::LParen) {
        std::string msg = "function '";
        msg += name;
        msg += "' needs parentheses: ";
        msg += name;
        msg += "(...)";
        fail(msg, t.column);
      }
      const Token open = next();
      std::vector<Value> args;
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
      return b_.call(name, args, t.column);
    }
    return b_.name(name, t.column, peek().kind == Tok::LParen);
  }

  std::string_view text_;
  Builder& b_;
  std::vector<Token> toks_;
  size_t pos_ = 0;
  int depth_ = 0;
};

}  // namespace surf4::grammar
