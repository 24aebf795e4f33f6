// A tape rewritten for the point and gradient evaluators: clauses on a small set of reused
// registers, sin/cos and sinh/cosh of one argument fused, and the sparsity of each gradient.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

#include "core/expr/tape.h"

namespace surf4 {

inline constexpr uint32_t kNoRegister = ~uint32_t(0);

// How the point and gradient evaluators compute transcendental functions (sin ... pow).
// Libm: std:: functions lane by lane, libm's scalar results exactly (the default).
// Vector: glibc's libmvec, 4 doubles or 8 floats per call: at most 4 ulp from the exact
// value and about ten times faster; where libmvec is unavailable it is Libm.
// Arithmetic, sqrt and integer powers are the same in both. In either mode the batched and
// single-point evaluators agree bit for bit.
enum class PointMath { Libm, Vector };

// Register files are 64-byte aligned so that vector loads never split a cache line.
template <typename T>
struct CacheAlignedAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlign{64};
  CacheAlignedAllocator() = default;
  template <typename U>
  CacheAlignedAllocator(const CacheAlignedAllocator<U>&) {}
  T* allocate(std::size_t count) {
    return static_cast<T*>(::operator new(count * sizeof(T), kAlign));
  }
  void deallocate(T* p, std::size_t) { ::operator delete(p, kAlign); }
  template <typename U>
  bool operator==(const CacheAlignedAllocator<U>&) const {
    return true;
  }
};
template <typename T>
using AlignedVector = std::vector<T, CacheAlignedAllocator<T>>;

// One operation on registers. `out2` is the second result of a fused pair: for Sin it
// receives cos(a), for Sinh cosh(a) (kNoRegister when the pair is not fused).
// mask / mask_a / mask_b: bit j set when the partial d/dx_j of out / a / b may be nonzero;
// a partial outside the mask is exactly zero and is neither stored nor read.
struct PointInstr {
  Opcode op;
  int32_t imm;
  uint32_t out, a, b;
  uint32_t out2;
  uint64_t mask, mask_a, mask_b;
};

// Registers 0..n-1 hold the variables and the next ones the constants, for the whole
// evaluation; clause results share the rest, a register being reused once its value is
// dead. That keeps the working set of a batch small enough to stay in L1 whatever the tape.
struct PointProgram {
  int num_vars = 0;
  uint32_t num_registers = 0;
  std::vector<double> constants;  // register num_vars + k holds constants[k]
  std::vector<PointInstr> code;
  std::vector<uint32_t> outputs;       // register of each component of F
  std::vector<uint64_t> output_masks;  // gradient sparsity of each component

  // Throws std::invalid_argument for a malformed tape (an operand that is not an earlier
  // slot, an output out of range). Masks are computed for num_vars <= kMaxMaskVars (the
  // gradient evaluators refuse more variables); beyond that they are zero.
  static PointProgram build(const Tape& tape);
  static constexpr int kMaxMaskVars = 64;
};

}  // namespace surf4
