// Hash-consing, constant folding and flattening of the expression graph.
#include "core/expr/detail/graph.h"

#include "core/ops/point_ops.h"

#include <bit>
#include <cmath>
#include <stdexcept>

namespace surf4 {
namespace {

// True when v = op(a, b) is exactly the real result for exact operands, so the folded
// constant stays exact (2*3 is 6, -2 is -2, 1/4 is 0.25); error-free transformations
// (fma residuals) decide it for + - * /.
bool exact_result(Opcode op, const ExprGraph::Node& a, const ExprGraph::Node& b, double v) {
  bool a_exact = a.enclosure.lo == a.enclosure.hi;
  bool b_exact = b.enclosure.lo == b.enclosure.hi;
  if (!a_exact) return false;
  switch (op) {
    case Opcode::Neg:
    case Opcode::Abs: return true;
    case Opcode::Square: return std::fma(a.value, a.value, -v) == 0.0;
    case Opcode::Add:
    case Opcode::Sub: {
      if (!b_exact) return false;
      double bb = op == Opcode::Add ? b.value : -b.value;
      double z = v - a.value;  // two-sum: the rounding error of a + bb is exactly err
      double err = (a.value - (v - z)) + (bb - z);
      return err == 0.0;
    }
    case Opcode::Mul: return b_exact && std::fma(a.value, b.value, -v) == 0.0;
    case Opcode::Div: return b_exact && b.value != 0.0 && std::fma(v, b.value, -a.value) == 0.0;
    case Opcode::Min:
    case Opcode::Max: return b_exact;
    default: return false;
  }
}

bool commutative(Opcode op) {
  return op == Opcode::Add || op == Opcode::Mul || op == Opcode::Min || op == Opcode::Max;
}

}  // namespace

size_t ExprGraph::KeyHash::operator()(const Key& k) const {
  uint64_t h = static_cast<uint64_t>(k.op) * 0x9E3779B97F4A7C15ull;
  auto mix = [&h](uint64_t v) { h = (h ^ v) * 0xBF58476D1CE4E5B9ull; h ^= h >> 31; };
  mix(static_cast<uint32_t>(k.imm));
  mix((static_cast<uint64_t>(k.a) << 32) | k.b);
  mix(k.v);
  mix(k.lo);
  mix(k.hi);
  return static_cast<size_t>(h);
}

NodeId ExprGraph::intern(const Node& n) {
  Key key{n.op, n.imm, n.a, n.b, 0, 0, 0};
  if (n.op == Opcode::Const) {
    // +0 and -0 are different constants (1/x differs), so compare bit patterns.
    key.v = std::bit_cast<uint64_t>(n.value);
    key.lo = std::bit_cast<uint64_t>(n.enclosure.lo);
    key.hi = std::bit_cast<uint64_t>(n.enclosure.hi);
  }
  auto [it, inserted] = index_.try_emplace(key, static_cast<NodeId>(nodes_.size()));
  if (inserted) nodes_.push_back(n);
  return it->second;
}

NodeId ExprGraph::var(int index) {
  if (index < 0 || index >= num_vars_) throw std::out_of_range("ExprGraph::var: bad index");
  return intern(Node{Opcode::Var, index, 0, 0, 0.0, {}});
}

NodeId ExprGraph::constant(double value, double lo, double hi) {
  return intern(Node{Opcode::Const, 0, 0, 0, value, Interval(lo, hi)});
}

bool ExprGraph::fold(Opcode op, NodeId a, NodeId b, int32_t imm, Node& out) const {
  const Node& na = nodes_[a];
  const Node& nb = arity(op) == 2 ? nodes_[b] : nodes_[a];
  // The evaluators' own point semantics, so a folded constant is what they would compute.
  double v = point_ops::value<double>(op, na.value, nb.value, imm);
  if (std::isfinite(v) && exact_result(op, na, nb, v)) {
    out = Node{Opcode::Const, 0, 0, 0, v, Interval(v)};
    return true;
  }
  bool clipped = false;
  Interval enc = apply_interval(op, na.enclosure, nb.enclosure, imm, clipped);
  if (!std::isfinite(v) || clipped || enc.empty() || !std::isfinite(enc.lo) ||
      !std::isfinite(enc.hi))
    return false;
  // The enclosure must hold the value we evaluate with at points; widen if rounding of the
  // point evaluation fell outside (it cannot for a correct enclosure of the exact value
  // unless libm is off by more than the interval widening).
  out = Node{Opcode::Const, 0, 0, 0, v, Interval(std::fmin(enc.lo, v), std::fmax(enc.hi, v))};
  return true;
}

NodeId ExprGraph::unary(Opcode op, NodeId a) {
  if (arity(op) != 1) throw std::logic_error("ExprGraph::unary: not a unary op");
  if (op == Opcode::PowInt) throw std::logic_error("ExprGraph::unary: use powi");
  const Node& na = nodes_[a];
  if (op == Opcode::Neg && na.op == Opcode::Neg) return na.a;  // -(-x) = x
  if (na.op == Opcode::Const) {
    Node folded;
    if (fold(op, a, a, 0, folded)) return intern(folded);
  }
  return intern(Node{op, 0, a, 0, 0.0, {}});
}

NodeId ExprGraph::binary(Opcode op, NodeId a, NodeId b) {
  if (arity(op) != 2) throw std::logic_error("ExprGraph::binary: not a binary op");
  if (op == Opcode::Pow) return power(a, b);
  if (is_const(a) && is_const(b)) {
    Node folded;
    if (fold(op, a, b, 0, folded)) return intern(folded);
  }
  // Exact identities only: each holds for every real operand value, so point and
  // interval semantics are unchanged (x*0 is not simplified: inf*0 is NaN at points).
  auto is_exactly = [this](NodeId id, double c) {
    const Node& n = nodes_[id];
    return n.op == Opcode::Const && n.enclosure.lo == c && n.enclosure.hi == c;
  };
  switch (op) {
    case Opcode::Add:
      if (is_exactly(b, 0.0)) return a;
      if (is_exactly(a, 0.0)) return b;
      break;
    case Opcode::Sub:
      if (is_exactly(b, 0.0)) return a;
      if (is_exactly(a, 0.0)) return unary(Opcode::Neg, b);
      break;
    case Opcode::Mul:
      if (is_exactly(b, 1.0)) return a;
      if (is_exactly(a, 1.0)) return b;
      if (is_exactly(b, -1.0)) return unary(Opcode::Neg, a);
      if (is_exactly(a, -1.0)) return unary(Opcode::Neg, b);
      if (a == b) return unary(Opcode::Square, a);
      break;
    case Opcode::Div:
      if (is_exactly(b, 1.0)) return a;
      break;
    default: break;
  }
  if (commutative(op) && a > b) std::swap(a, b);
  return intern(Node{op, 0, a, b, 0.0, {}});
}

NodeId ExprGraph::powi(NodeId a, int n) {
  if (n == 1) return a;
  if (n == 0) return constant(1.0);  // x^0 = 1 for every x, as pow() defines it
  if (n == 2) return unary(Opcode::Square, a);
  if (is_const(a)) {
    Node folded;
    if (fold(Opcode::PowInt, a, a, n, folded)) return intern(folded);
  }
  return intern(Node{Opcode::PowInt, n, a, 0, 0.0, {}});
}

NodeId ExprGraph::power(NodeId a, NodeId b) {
  // Small integer exponents are exact powers (repeated products, tight intervals).
  constexpr int kMaxIntPower = 64;
  const Node& nb = nodes_[b];
  if (nb.op == Opcode::Const && nb.enclosure.lo == nb.enclosure.hi &&
      nb.value == std::nearbyint(nb.value) && std::fabs(nb.value) <= kMaxIntPower)
    return powi(a, static_cast<int>(nb.value));
  if (is_const(a) && is_const(b)) {
    Node folded;
    if (fold(Opcode::Pow, a, b, 0, folded)) return intern(folded);
  }
  return intern(Node{Opcode::Pow, 0, a, b, 0.0, {}});
}

Tape ExprGraph::flatten(const std::vector<NodeId>& outputs, std::vector<std::string> var_names) const {
  Tape tape;
  tape.num_vars = num_vars_;
  tape.var_names = std::move(var_names);

  // Post-order over the reachable nodes with an explicit stack (deep expressions must not
  // overflow the call stack).
  std::vector<int> order_of(nodes_.size(), -1);  // -1 unvisited, -2 on stack
  std::vector<NodeId> post;
  for (NodeId root : outputs) {
    std::vector<std::pair<NodeId, bool>> stack{{root, false}};
    while (!stack.empty()) {
      auto [id, expanded] = stack.back();
      stack.pop_back();
      if (order_of[id] >= 0) continue;
      const Node& n = nodes_[id];
      if (expanded) {
        order_of[id] = static_cast<int>(post.size());
        post.push_back(id);
        continue;
      }
      if (order_of[id] == -2) continue;
      order_of[id] = -2;
      stack.push_back({id, true});
      int ar = arity(n.op);
      if (ar == 2 && order_of[n.b] == -1) stack.push_back({n.b, false});
      if (ar >= 1 && order_of[n.a] == -1) stack.push_back({n.a, false});
    }
  }

  std::vector<uint32_t> slot(nodes_.size(), UINT32_MAX);
  for (NodeId id : post) {
    const Node& n = nodes_[id];
    if (n.op == Opcode::Var) slot[id] = static_cast<uint32_t>(n.imm);
  }
  for (NodeId id : post) {
    const Node& n = nodes_[id];
    if (n.op == Opcode::Const) {
      slot[id] = tape.first_constant_slot() + static_cast<uint32_t>(tape.constants.size());
      tape.constants.push_back({n.value, n.enclosure.lo, n.enclosure.hi});
    }
  }
  const uint32_t first = tape.first_clause_slot();
  for (NodeId id : post) {
    const Node& n = nodes_[id];
    if (n.op == Opcode::Const || n.op == Opcode::Var) continue;
    Clause c{n.op, n.imm, first + static_cast<uint32_t>(tape.clauses.size()), slot[n.a], 0};
    c.b = arity(n.op) == 2 ? slot[n.b] : c.a;
    slot[id] = c.out;
    tape.clauses.push_back(c);
  }
  for (NodeId root : outputs) tape.outputs.push_back(slot[root]);
  return tape;
}

}  // namespace surf4
