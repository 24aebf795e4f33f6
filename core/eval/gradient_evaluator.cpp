// Forward-mode gradients of a PointProgram: each register holds a value and its n partials,
// of which only those in the instruction's sparsity mask are computed. One kernel serves the
// single-point evaluator (one lane) and the batched one (kChunk lanes, vectorised).
#include "core/eval/gradient_evaluator.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

#include "core/ops/point_ops.h"

namespace surf4 {
namespace {

using namespace point_ops;

// Component c (0 = value, 1 + j = d/dx_j) of register r.
template <typename T>
struct Registers {
  T* base;
  size_t reg_stride, lane_stride;
  SURF4_LANE_INLINE T* operator()(uint32_t r, int c) const {
    return base + r * reg_stride + size_t(c) * lane_stride;
  }
};

template <typename T>
SURF4_LANE_INLINE void scale(int m, const T* __restrict f, const T* __restrict x, T* __restrict c) {
  for (int i = 0; i < m; ++i) c[i] = f[i] * x[i];
}
template <typename T>
SURF4_LANE_INLINE void combine(int m, const T* __restrict fa, const T* __restrict xa,
                               const T* __restrict fb, const T* __restrict xb, T* __restrict c) {
  for (int i = 0; i < m; ++i) c[i] = fa[i] * xa[i] + fb[i] * xb[i];
}

// d out = f * d a, for every partial of `out` (a unary op's mask is its operand's).
template <typename T, int kLanes>
void chain1(int m_runtime, const Registers<T>& R, uint64_t mask, uint32_t out, uint32_t a,
            const T* f) {
  const int m = kLanes > 0 ? kLanes : m_runtime;
  for (uint64_t mm = mask; mm; mm &= mm - 1) {
    const int j = std::countr_zero(mm);
    scale(m, f, R(a, j + 1), R(out, j + 1));
  }
}

// d out = fa * d a + fb * d b, skipping the terms whose partial is structurally zero.
template <typename T, int kLanes>
void chain2(int m_runtime, const Registers<T>& R, const PointInstr& in, const T* fa, const T* fb) {
  const int m = kLanes > 0 ? kLanes : m_runtime;
  for (uint64_t mm = in.mask; mm; mm &= mm - 1) {
    const int j = std::countr_zero(mm);
    const uint64_t bit = uint64_t(1) << j;
    T* cj = R(in.out, j + 1);
    if ((in.mask_a & bit) && (in.mask_b & bit))
      combine(m, fa, R(in.a, j + 1), fb, R(in.b, j + 1), cj);
    else if (in.mask_a & bit)
      scale(m, fa, R(in.a, j + 1), cj);
    else
      scale(m, fb, R(in.b, j + 1), cj);
  }
}

// d out = d a + sign * d b: the partials of + and -, without multiplications.
template <typename T, int kLanes, int kSign>
void sum_partials(int m_runtime, const Registers<T>& R, const PointInstr& in) {
  const int m = kLanes > 0 ? kLanes : m_runtime;
  for (uint64_t mm = in.mask; mm; mm &= mm - 1) {
    const int j = std::countr_zero(mm);
    const uint64_t bit = uint64_t(1) << j;
    T* __restrict cj = R(in.out, j + 1);
    const T* __restrict aj = R(in.a, j + 1);
    const T* __restrict bj = R(in.b, j + 1);
    if ((in.mask_a & bit) && (in.mask_b & bit)) {
      for (int i = 0; i < m; ++i) cj[i] = kSign > 0 ? aj[i] + bj[i] : aj[i] - bj[i];
    } else if (in.mask_a & bit) {
      for (int i = 0; i < m; ++i) cj[i] = aj[i];
    } else {
      for (int i = 0; i < m; ++i) cj[i] = kSign > 0 ? bj[i] : -bj[i];
    }
  }
}

// d out = sel ? d a : d b (min and max: the partials of the selected operand).
template <typename T, int kLanes>
void select_partials(int m_runtime, const Registers<T>& R, const PointInstr& in,
                     const T* __restrict sel) {
  const int m = kLanes > 0 ? kLanes : m_runtime;
  for (uint64_t mm = in.mask; mm; mm &= mm - 1) {
    const int j = std::countr_zero(mm);
    const uint64_t bit = uint64_t(1) << j;
    T* __restrict cj = R(in.out, j + 1);
    const T* __restrict aj = R(in.a, j + 1);
    const T* __restrict bj = R(in.b, j + 1);
    if ((in.mask_a & bit) && (in.mask_b & bit)) {
      for (int i = 0; i < m; ++i) cj[i] = sel[i] != T(0) ? aj[i] : bj[i];
    } else if (in.mask_a & bit) {
      for (int i = 0; i < m; ++i) cj[i] = sel[i] != T(0) ? aj[i] : T(0);
    } else {
      for (int i = 0; i < m; ++i) cj[i] = sel[i] != T(0) ? T(0) : bj[i];
    }
  }
}

// kLanes > 0 fixes the lane count at compile time (1 for the single-point evaluator); 0 takes
// m at run time. s0, s1, s2: m lanes of scratch each.
template <typename T, int kLanes>
SURF4_LANE_INLINE void run_gradients(const PointProgram& p, const Registers<T>& R, int m_runtime,
                                     T* s0, T* s1, T* s2, LaneMathSwitch<T> M) {
  const int m = kLanes > 0 ? kLanes : m_runtime;
  for (const PointInstr& in : p.code) {
    T* c = R(in.out, 0);
    const T* a = R(in.a, 0);
    const T* b = R(in.b, 0);
    switch (in.op) {
      case Opcode::Const:
      case Opcode::Var: break;  // never in a program: build() makes them aliases
      case Opcode::Neg:
        map1(m, a, c, [](T x) { return -x; });
        for (uint64_t mm = in.mask; mm; mm &= mm - 1) {
          const int j = std::countr_zero(mm);
          map1(m, R(in.a, j + 1), R(in.out, j + 1), [](T x) { return -x; });
        }
        break;
      case Opcode::Add:
        map2(m, a, b, c, [](T x, T y) { return x + y; });
        sum_partials<T, kLanes, +1>(m, R, in);
        break;
      case Opcode::Sub:
        map2(m, a, b, c, [](T x, T y) { return x - y; });
        sum_partials<T, kLanes, -1>(m, R, in);
        break;
      case Opcode::Mul:
        map2(m, a, b, c, [](T x, T y) { return x * y; });
        chain2<T, kLanes>(m, R, in, b, a);
        break;
      case Opcode::Div:
        map2(m, a, b, c, [](T x, T y) { return x / y; });
        map1(m, b, s0, [](T y) { return T(1) / y; });
        map2(m, c, s0, s1, [](T q, T r) { return -(q * r); });
        chain2<T, kLanes>(m, R, in, s0, s1);
        break;
      case Opcode::Square:
        map1(m, a, c, [](T x) { return x * x; });
        map1(m, a, s0, [](T x) { return x + x; });
        chain1<T, kLanes>(m, R, in.mask, in.out, in.a, s0);
        break;
      case Opcode::PowInt:
        powi_lanes(m, a, in.imm, c, s2);
        if (in.mask) {
          powi_lanes(m, a, int64_t(in.imm) - 1, s0, s2);
          const T n = static_cast<T>(in.imm);
          map1(m, s0, s1, [n](T x) { return n * x; });
          chain1<T, kLanes>(m, R, in.mask, in.out, in.a, s1);
        }
        break;
      case Opcode::Pow:
        M.pow(m, a, b, c);
        // d a^b = b a^(b-1) da + log(a) a^b db; the db term only where a > 0 (elsewhere a^b
        // is defined at integer b alone, where it has no derivative in b).
        if (in.mask_a) {
          map1(m, b, s2, [](T y) { return y - T(1); });
          M.pow(m, a, s2, s1);
          map2(m, b, s1, s0, [](T y, T p) { return y * p; });
        }
        if (in.mask_b) {
          M.log(m, a, s2);
          for (int i = 0; i < m; ++i) s1[i] = a[i] > T(0) ? s2[i] * c[i] : T(0);
        }
        chain2<T, kLanes>(m, R, in, s0, s1);
        break;
      case Opcode::Sqrt:
        map1(m, a, c, [](T x) { return std::sqrt(x); });
        map1(m, c, s0, [](T v) { return T(0.5) / v; });
        chain1<T, kLanes>(m, R, in.mask, in.out, in.a, s0);
        break;
      case Opcode::Exp:
        M.exp(m, a, c);
        chain1<T, kLanes>(m, R, in.mask, in.out, in.a, c);
        break;
      case Opcode::Log:
        M.log(m, a, c);
        map1(m, a, s0, [](T x) { return T(1) / x; });
        chain1<T, kLanes>(m, R, in.mask, in.out, in.a, s0);
        break;
      case Opcode::Sin:
        if (in.out2 != kNoRegister) {
          // Fused with cos(a) of the tape: out2 = cos a, d out = cos a da, d out2 = -sin a da.
          T* c2 = R(in.out2, 0);
          M.sincos(m, a, c, c2);
          map1(m, c, s1, [](T s) { return -s; });
          chain1<T, kLanes>(m, R, in.mask, in.out, in.a, c2);
          chain1<T, kLanes>(m, R, in.mask, in.out2, in.a, s1);
        } else {
          M.sincos(m, a, c, s0);
          chain1<T, kLanes>(m, R, in.mask, in.out, in.a, s0);
        }
        break;
      case Opcode::Cos:
        M.sincos(m, a, s0, c);
        map1(m, s0, s1, [](T s) { return -s; });
        chain1<T, kLanes>(m, R, in.mask, in.out, in.a, s1);
        break;
      case Opcode::Tan:
        M.tan(m, a, c);
        map1(m, c, s0, [](T t) { return T(1) + t * t; });
        chain1<T, kLanes>(m, R, in.mask, in.out, in.a, s0);
        break;
      case Opcode::Sinh:
        M.sinh(m, a, c);
        if (in.out2 != kNoRegister) {
          // Fused with cosh(a): each is the other's derivative.
          T* c2 = R(in.out2, 0);
          M.cosh(m, a, c2);
          chain1<T, kLanes>(m, R, in.mask, in.out, in.a, c2);
          chain1<T, kLanes>(m, R, in.mask, in.out2, in.a, c);
        } else {
          M.cosh(m, a, s0);
          chain1<T, kLanes>(m, R, in.mask, in.out, in.a, s0);
        }
        break;
      case Opcode::Cosh:
        M.cosh(m, a, c);
        M.sinh(m, a, s0);
        chain1<T, kLanes>(m, R, in.mask, in.out, in.a, s0);
        break;
      case Opcode::Tanh:
        M.tanh(m, a, c);
        map1(m, c, s0, [](T t) { return T(1) - t * t; });
        chain1<T, kLanes>(m, R, in.mask, in.out, in.a, s0);
        break;
      case Opcode::Asin:
        M.asin(m, a, c);
        map1(m, a, s0, [](T x) { return T(1) / std::sqrt(T(1) - x * x); });
        chain1<T, kLanes>(m, R, in.mask, in.out, in.a, s0);
        break;
      case Opcode::Acos:
        M.acos(m, a, c);
        map1(m, a, s0, [](T x) { return T(-1) / std::sqrt(T(1) - x * x); });
        chain1<T, kLanes>(m, R, in.mask, in.out, in.a, s0);
        break;
      case Opcode::Atan:
        M.atan(m, a, c);
        map1(m, a, s0, [](T x) { return T(1) / (T(1) + x * x); });
        chain1<T, kLanes>(m, R, in.mask, in.out, in.a, s0);
        break;
      case Opcode::Atan2:
        // atan2(y, x): d = (x dy - y dx) / (x^2 + y^2)
        M.atan2(m, a, b, c);
        map2(m, a, b, s2, [](T y, T x) { return y * y + x * x; });
        map2(m, b, s2, s0, [](T x, T d) { return x / d; });
        map2(m, a, s2, s1, [](T y, T d) { return -(y / d); });
        chain2<T, kLanes>(m, R, in, s0, s1);
        break;
      case Opcode::Abs:
        map1(m, a, c, [](T x) { return std::fabs(x); });
        map1(m, a, s0, [](T x) { return point_ops::sign(x); });
        chain1<T, kLanes>(m, R, in.mask, in.out, in.a, s0);
        break;
      case Opcode::Min:
        map2(m, a, b, c, [](T x, T y) { return point_ops::min(x, y); });
        map2(m, a, b, s0, [](T x, T y) { return min_selects_a(x, y) ? T(1) : T(0); });
        select_partials<T, kLanes>(m, R, in, s0);
        break;
      case Opcode::Max:
        map2(m, a, b, c, [](T x, T y) { return point_ops::max(x, y); });
        map2(m, a, b, s0, [](T x, T y) { return max_selects_a(x, y) ? T(1) : T(0); });
        select_partials<T, kLanes>(m, R, in, s0);
        break;
    }
  }
}

// Lanes past a batch's count are computed too (on whatever the registers hold: earlier
// points, or zeros), so that loops run over whole vectors of 16 floats / 8 doubles.
constexpr int kLaneGranule = 16;

// Copies mc <= kChunk lanes. A full chunk has a constant size, which the compiler expands into
// a few vector moves; std::copy of a run-time count is a libc call, and the projector's
// Newton loop makes some forty such copies of 64 lanes per step.
template <int kChunk, typename T>
SURF4_LANE_INLINE void copy_lanes(const T* src, int mc, T* dst) {
  if (mc == kChunk) __builtin_memcpy(dst, src, kChunk * sizeof(T));
  else std::copy(src, src + mc, dst);
}

void check_vars(const Tape& tape) {
  if (tape.num_vars > PointProgram::kMaxMaskVars)
    throw std::invalid_argument("gradient evaluation supports at most 64 variables");
}

}  // namespace

template <typename T>
GradientEvaluator<T>::GradientEvaluator(const Tape& tape)
    : GradientEvaluator(tape, PointMath::Libm) {}

template <typename T>
GradientEvaluator<T>::GradientEvaluator(const Tape& tape, PointMath math)
    : tape_(&tape), math_(math), program_((check_vars(tape), PointProgram::build(tape))) {
  const size_t width = size_t(program_.num_vars) + 1;
  slots_.assign(program_.num_registers * width + 3, T(0));
  for (int v = 0; v < program_.num_vars; ++v) slots_[v * width + 1 + v] = T(1);
  for (size_t k = 0; k < program_.constants.size(); ++k)
    slots_[(program_.num_vars + k) * width] = static_cast<T>(program_.constants[k]);
}

template <typename T>
void GradientEvaluator<T>::eval(const T* x, T* value, T* jac) {
  const int n = program_.num_vars;
  const size_t width = size_t(n) + 1;
  T* regs = slots_.data();
  for (int v = 0; v < n; ++v) regs[v * width] = x[v];
  T* s = regs + program_.num_registers * width;
  const Registers<T> R{regs, width, 1};
  run_gradients<T, 1>(program_, R, 1, s, s + 1, s + 2, {math_ == PointMath::Vector});
  for (size_t k = 0; k < program_.outputs.size(); ++k) {
    const T* r = regs + program_.outputs[k] * width;
    value[k] = r[0];
    for (int j = 0; j < n; ++j)
      jac[k * n + j] = (program_.output_masks[k] >> j) & 1 ? r[1 + j] : T(0);
  }
}

template <typename T>
BatchGradientEvaluator<T>::BatchGradientEvaluator(const Tape& tape)
    : BatchGradientEvaluator(tape, PointMath::Libm) {}

template <typename T>
BatchGradientEvaluator<T>::BatchGradientEvaluator(const Tape& tape, PointMath math)
    : tape_(&tape), math_(math), program_((check_vars(tape), PointProgram::build(tape))) {
  static_assert(kChunk % kLaneGranule == 0);
  const size_t width = size_t(program_.num_vars) + 1;
  // Registers, three rows of scratch, then a row of zeros (eval_chunk's structural zeros).
  slots_.assign((program_.num_registers * width + 4) * kChunk, T(0));
  rows_.resize(program_.outputs.size() * width);
  Registers<T> R{slots_.data(), width * kChunk, kChunk};
  for (int v = 0; v < program_.num_vars; ++v) std::fill_n(R(v, 1 + v), kChunk, T(1));
  for (size_t k = 0; k < program_.constants.size(); ++k)
    std::fill_n(R(program_.num_vars + k, 0), kChunk, static_cast<T>(program_.constants[k]));
}

template <typename T>
void BatchGradientEvaluator<T>::eval(int count, const T* const* x, T* const* value, T* const* jac) {
  const int n = program_.num_vars;
  const size_t outputs = program_.outputs.size();
  const T** vrow = rows_.data();
  const T** jrow = rows_.data() + outputs;
  // Any count is accepted; kChunk points at a time, each copied out of eval_chunk's rows.
  for (int start = 0; start < count; start += kChunk) {
    const int mc = std::min(kChunk, count - start);
    const T* xs[PointProgram::kMaxMaskVars];
    for (int v = 0; v < n; ++v) xs[v] = x[v] + start;
    eval_chunk(mc, xs, vrow, jrow);
    for (size_t k = 0; k < outputs; ++k) {
      copy_lanes<kChunk>(vrow[k], mc, value[k] + start);
      for (int j = 0; j < n; ++j) copy_lanes<kChunk>(jrow[k * n + j], mc, jac[k * n + j] + start);
    }
  }
}

template <typename T>
void BatchGradientEvaluator<T>::eval_chunk(int count, const T* const* x, const T** value, const T** jac) {
  if (count > kChunk) throw std::invalid_argument("BatchGradientEvaluator::eval_chunk: more than a chunk");
  const int n = program_.num_vars;
  const size_t width = size_t(n) + 1;
  Registers<T> R{slots_.data(), width * kChunk, kChunk};
  T* s = slots_.data() + program_.num_registers * width * kChunk;
  const T* zeros = s + 3 * kChunk;
  const int m = std::min(kChunk, (count + kLaneGranule - 1) / kLaneGranule * kLaneGranule);
  for (int v = 0; v < n; ++v) copy_lanes<kChunk>(x[v], count, R(v, 0));
  // A whole chunk with its lane count fixed at compile time: every loop of the kernel is a
  // fixed run of vector operations (the projector's chunks are nearly all whole).
  if (m == kChunk) run_gradients<T, kChunk>(program_, R, m, s, s + kChunk, s + 2 * kChunk, {math_ == PointMath::Vector});
  else run_gradients<T, 0>(program_, R, m, s, s + kChunk, s + 2 * kChunk, {math_ == PointMath::Vector});
  for (size_t k = 0; k < program_.outputs.size(); ++k) {
    const uint32_t r = program_.outputs[k];
    value[k] = R(r, 0);
    for (int j = 0; j < n; ++j) jac[k * n + j] = (program_.output_masks[k] >> j) & 1 ? R(r, 1 + j) : zeros;
  }
}

template class GradientEvaluator<double>;
template class GradientEvaluator<float>;
template class BatchGradientEvaluator<double>;
template class BatchGradientEvaluator<float>;

}  // namespace surf4
