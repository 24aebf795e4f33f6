// The one list of operations surf4 expressions are made of. Every evaluator, printer,
// parser table and test iterates this X-macro, so adding an operation is one line here
// plus its semantics in each evaluator.
#pragma once

#include <cstdint>
#include <string_view>

namespace surf4 {

// X(Name, printed name, arity, function name accepted by the parser or "" if none)
#define SURF4_OPCODES(X)                    \
  X(Const, "const", 0, "")                  \
  X(Var, "var", 0, "")                      \
  X(Neg, "neg", 1, "")                      \
  X(Add, "add", 2, "")                      \
  X(Sub, "sub", 2, "")                      \
  X(Mul, "mul", 2, "")                      \
  X(Div, "div", 2, "")                      \
  X(Square, "square", 1, "")                \
  X(PowInt, "powi", 1, "") /* imm = n */    \
  X(Pow, "pow", 2, "pow")                   \
  X(Sqrt, "sqrt", 1, "sqrt")                \
  X(Exp, "exp", 1, "exp")                   \
  X(Log, "log", 1, "log")                   \
  X(Sin, "sin", 1, "sin")                   \
  X(Cos, "cos", 1, "cos")                   \
  X(Tan, "tan", 1, "tan")                   \
  X(Sinh, "sinh", 1, "sinh")                \
  X(Cosh, "cosh", 1, "cosh")                \
  X(Tanh, "tanh", 1, "tanh")                \
  X(Asin, "asin", 1, "asin")                \
  X(Acos, "acos", 1, "acos")                \
  X(Atan, "atan", 1, "atan")                \
  X(Atan2, "atan2", 2, "atan2")             \
  X(Abs, "abs", 1, "abs")                   \
  X(Min, "min", 2, "min")                   \
  X(Max, "max", 2, "max")

enum class Opcode : uint8_t {
#define SURF4_OP_ENUM(name, str, arity, fn) name,
  SURF4_OPCODES(SURF4_OP_ENUM)
#undef SURF4_OP_ENUM
};

#define SURF4_OP_COUNT(name, str, arity, fn) +1
inline constexpr int kOpcodeCount = 0 SURF4_OPCODES(SURF4_OP_COUNT);
#undef SURF4_OP_COUNT

struct OpcodeInfo {
  std::string_view name;      // printed name
  int arity;                  // number of operands (0 for Const and Var)
  std::string_view function;  // name the parser accepts as f(...), empty if none
};

inline constexpr OpcodeInfo kOpcodeInfo[kOpcodeCount] = {
#define SURF4_OP_INFO(name, str, arity, fn) {str, arity, fn},
    SURF4_OPCODES(SURF4_OP_INFO)
#undef SURF4_OP_INFO
};

constexpr const OpcodeInfo& info(Opcode op) { return kOpcodeInfo[static_cast<int>(op)]; }
constexpr std::string_view name(Opcode op) { return info(op).name; }
constexpr int arity(Opcode op) { return info(op).arity; }

}  // namespace surf4
