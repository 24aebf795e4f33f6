// From a tape to a PointProgram: alias removal, sin/cos and sinh/cosh fusion, gradient
// sparsity masks, then liveness and register allocation.
#include "core/eval/point_program.h"

#include <stdexcept>
#include <string>
#include <unordered_map>

namespace surf4 {
namespace {

struct Node {
  Opcode op;
  int32_t imm;
  uint32_t out, a, b, out2;  // tape slots
};

[[noreturn]] void malformed(const std::string& what) {
  throw std::invalid_argument("malformed tape: " + what);
}

// The partner whose value a gradient needs anyway: d sin = cos, d sinh = cosh.
bool fusable(Opcode op) {
  return op == Opcode::Sin || op == Opcode::Cos || op == Opcode::Sinh || op == Opcode::Cosh;
}
Opcode primary(Opcode op) {
  return (op == Opcode::Sin || op == Opcode::Cos) ? Opcode::Sin : Opcode::Sinh;
}

}  // namespace

PointProgram PointProgram::build(const Tape& tape) {
  if (tape.num_vars < 0) malformed("negative variable count");
  const uint32_t n = static_cast<uint32_t>(tape.num_vars);
  const uint32_t first_clause = tape.first_clause_slot();
  const uint32_t num_slots = tape.num_slots();

  // Var/Const clauses (the compiler emits none: variables and constants are slots) are
  // aliases of their operand; every later reference goes to the operand directly.
  std::vector<uint32_t> canon(num_slots);
  for (uint32_t s = 0; s < num_slots; ++s) canon[s] = s;

  std::vector<Node> nodes;
  nodes.reserve(tape.clauses.size());
  // (primary op, operand slot) -> index in nodes of a fusable node still lacking a partner
  std::unordered_map<uint64_t, size_t> pending;
  for (size_t i = 0; i < tape.clauses.size(); ++i) {
    const Clause& c = tape.clauses[i];
    const uint32_t slot = first_clause + static_cast<uint32_t>(i);
    if (static_cast<int>(c.op) >= kOpcodeCount)
      malformed("unknown opcode in clause " + std::to_string(i));
    if (c.out != slot) malformed("clause " + std::to_string(i) + " does not write its own slot");
    const int ar = arity(c.op);
    if (c.a >= slot || (ar == 2 && c.b >= slot))
      malformed("clause " + std::to_string(i) + " reads a slot that is not computed before it");
    if (c.op == Opcode::Var || c.op == Opcode::Const) {
      canon[slot] = canon[c.a];
      continue;
    }
    Node node{c.op, c.imm, slot, canon[c.a], ar == 2 ? canon[c.b] : canon[c.a], kNoRegister};
    if (fusable(c.op)) {
      const uint64_t key = (uint64_t(primary(c.op)) << 32) | node.a;
      auto it = pending.find(key);
      if (it != pending.end() && nodes[it->second].op != c.op) {
        // The earlier node becomes the fused pair: out = sin/sinh, out2 = cos/cosh.
        Node& f = nodes[it->second];
        const bool this_is_primary = c.op == primary(c.op);
        const uint32_t first = f.out;
        f.op = primary(c.op);
        f.out = this_is_primary ? slot : first;
        f.out2 = this_is_primary ? first : slot;
        pending.erase(it);
        continue;
      }
      pending.emplace(key, nodes.size());
    }
    nodes.push_back(node);
  }
  for (uint32_t o : tape.outputs)
    if (o >= num_slots) malformed("output slot out of range");

  // Liveness: index of the last node reading each slot; outputs live to the end.
  constexpr size_t kNever = ~size_t(0), kForever = kNever - 1;
  std::vector<size_t> last_use(num_slots, kNever);
  for (size_t i = 0; i < nodes.size(); ++i) {
    last_use[nodes[i].a] = i;
    if (arity(nodes[i].op) == 2) last_use[nodes[i].b] = i;
  }
  for (uint32_t o : tape.outputs) last_use[canon[o]] = kForever;

  PointProgram p;
  p.num_vars = tape.num_vars;
  const bool masked = tape.num_vars <= kMaxMaskVars;
  std::vector<uint32_t> reg(num_slots, kNoRegister);
  std::vector<uint64_t> mask(num_slots, 0);
  for (uint32_t v = 0; v < n; ++v) {
    reg[v] = v;
    mask[v] = masked ? uint64_t(1) << v : 0;
  }
  for (size_t k = 0; k < tape.constants.size(); ++k) {
    reg[n + k] = n + static_cast<uint32_t>(k);
    p.constants.push_back(tape.constants[k].value);
  }
  uint32_t next = first_clause;
  std::vector<uint32_t> free_list;  // LIFO: the register freed last is still in cache
  auto alloc = [&]() {
    if (free_list.empty()) return next++;
    uint32_t r = free_list.back();
    free_list.pop_back();
    return r;
  };

  p.code.reserve(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) {
    const Node& nd = nodes[i];
    const bool binary = arity(nd.op) == 2;
    PointInstr in{};
    in.op = nd.op;
    in.imm = nd.imm;
    in.a = reg[nd.a];
    in.b = reg[nd.b];
    in.mask_a = mask[nd.a];
    in.mask_b = binary ? mask[nd.b] : 0;
    // x^0 = 1 everywhere: its gradient is structurally zero.
    in.mask = (nd.op == Opcode::PowInt && nd.imm == 0) ? 0 : (in.mask_a | in.mask_b);
    // Results are allocated before the operands are freed, so out never aliases a or b
    // (the kernels rely on that: their pointers are __restrict).
    in.out = reg[nd.out] = alloc();
    mask[nd.out] = in.mask;
    in.out2 = kNoRegister;
    if (nd.out2 != kNoRegister) {
      in.out2 = reg[nd.out2] = alloc();
      mask[nd.out2] = in.mask;
    }
    if (last_use[nd.a] == i && nd.a >= first_clause) free_list.push_back(reg[nd.a]);
    if (binary && nd.b != nd.a && last_use[nd.b] == i && nd.b >= first_clause)
      free_list.push_back(reg[nd.b]);
    if (last_use[nd.out] == kNever) free_list.push_back(in.out);
    if (nd.out2 != kNoRegister && last_use[nd.out2] == kNever) free_list.push_back(in.out2);
    p.code.push_back(in);
  }
  p.num_registers = next;
  for (uint32_t o : tape.outputs) {
    p.outputs.push_back(reg[canon[o]]);
    p.output_masks.push_back(mask[canon[o]]);
  }
  return p;
}

}  // namespace surf4
