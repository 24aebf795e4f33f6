// The expression graph: an immutable, hash-consed DAG of operations with constant folding
// and a few exact simplifications, flattened to a Tape. Identical subexpressions (within one
// component or across the components of a map) become one node.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/ops/interval.h"
#include "core/ops/opcode.h"
#include "core/expr/tape.h"

namespace surf4 {

using NodeId = uint32_t;

class ExprGraph {
 public:
  struct Node {
    Opcode op;
    int32_t imm;      // Var: variable index; PowInt: exponent
    NodeId a, b;      // operands (unused ones are 0)
    double value;     // Const: nearest double
    Interval enclosure;  // Const: rigorous enclosure of the exact value
  };

  explicit ExprGraph(int num_vars) : num_vars_(num_vars) {}

  NodeId var(int index);
  // A constant whose exact value lies in [lo, hi] (lo <= value <= hi).
  NodeId constant(double value, double lo, double hi);
  NodeId constant(double exact) { return constant(exact, exact, exact); }
  NodeId unary(Opcode op, NodeId a);
  NodeId binary(Opcode op, NodeId a, NodeId b);
  // a^b with the exponent's node: integer constant exponents become Square/PowInt/1/a.
  NodeId power(NodeId a, NodeId b);
  NodeId powi(NodeId a, int n);

  const Node& node(NodeId id) const { return nodes_[id]; }
  bool is_const(NodeId id) const { return nodes_[id].op == Opcode::Const; }
  int num_vars() const { return num_vars_; }

  // Flatten the nodes reachable from `outputs` into a tape (post-order, each node once).
  Tape flatten(const std::vector<NodeId>& outputs, std::vector<std::string> var_names) const;

 private:
  NodeId intern(const Node& n);
  // Folds op over constant operands; returns false (no fold) when the result is not a
  // finite, well-defined constant (e.g. log(-1)), leaving it to the evaluators.
  bool fold(Opcode op, NodeId a, NodeId b, int32_t imm, Node& out) const;

  struct Key {
    Opcode op;
    int32_t imm;
    NodeId a, b;
    uint64_t v, lo, hi;  // bit patterns of a constant
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const;
  };

  int num_vars_;
  std::vector<Node> nodes_;
  std::unordered_map<Key, NodeId, KeyHash> index_;
};

}  // namespace surf4
