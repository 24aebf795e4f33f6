// The real builder of the shared grammar (core/expr/detail/grammar.h): tokens to nodes of an
// ExprGraph, with the functions of the opcode table and the variables x y z w / x1..xn.
#include "core/expr/detail/parser.h"

#include <numbers>

#include "core/expr/detail/grammar.h"

namespace surf4 {
namespace {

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

bool is_complex_only_function(std::string_view name) {
  return name == "conj" || name == "re" || name == "im" || name == "arg";
}

class RealBuilder {
 public:
  using Value = NodeId;
  RealBuilder(std::string_view text, ExprGraph& g) : text_(text), g_(g) {}

  Value number(const grammar::Token& t) { return g_.constant(t.value, t.lo, t.hi); }
  Value add(Value a, Value b) { return g_.binary(Opcode::Add, a, b); }
  Value sub(Value a, Value b) { return g_.binary(Opcode::Sub, a, b); }
  Value mul(Value a, Value b) { return g_.binary(Opcode::Mul, a, b); }
  Value div(Value a, Value b) { return g_.binary(Opcode::Div, a, b); }
  Value neg(Value a) { return g_.unary(Opcode::Neg, a); }
  Value power(Value a, Value b) { return g_.power(a, b); }

  bool is_function(const std::string& name) const { return find(name) != nullptr; }

  Value call(const std::string& name, const std::vector<Value>& args, int column) {
    const FunctionEntry& f = *find(name);
    if (static_cast<int>(args.size()) != f.arity)
      fail("'" + name + "' takes " + std::to_string(f.arity) + " argument" + (f.arity == 1 ? "" : "s") +
               ", given " + std::to_string(args.size()),
           column);
    return f.arity == 1 ? g_.unary(f.op, args[0]) : g_.binary(f.op, args[0], args[1]);
  }

  Value name(const std::string& name, int column, bool call_follows) {
    if (name == "pi") return g_.constant(std::numbers::pi, std::nextafter(std::numbers::pi, 0.0),
                                         std::nextafter(std::numbers::pi, 4.0));
    if (name == "e") return g_.constant(std::numbers::e, std::nextafter(std::numbers::e, 0.0),
                                        std::nextafter(std::numbers::e, 4.0));
    int v = variable_index(name);
    if (v >= 0) return g_.var(v);
    if (call_follows && is_complex_only_function(name))
      fail("'" + name + "' is a function of complex input: write the equation G(u, v) = 0 with --g \"G\" "
           "(real input takes x y z w)", column);
    if (call_follows) fail("unknown function '" + name + "'", column);
    if (g_.num_vars() == 4 && (name == "u" || name == "v" || name == "i"))
      fail("'" + name + "' belongs to complex input (u = x + i*y, v = z + i*w): write the equation G(u, v) = 0 "
           "with --g \"G\"; real input takes x y z w", column);
    fail("unknown variable '" + name + "' (variables: " + variable_list() + ")", column);
  }

 private:
  [[noreturn]] void fail(const std::string& msg, int column) const {
    throw ExprError(msg, std::string(text_), column);
  }
  const FunctionEntry* find(const std::string& name) const {
    for (const FunctionEntry& f : functions_)
      if (f.name == name) return &f;
    return nullptr;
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
  RealBuilder b(text, graph);
  return grammar::Parser<RealBuilder>(text, b).map();
}

}  // namespace surf4
