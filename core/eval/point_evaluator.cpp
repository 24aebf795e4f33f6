// Point evaluation of a PointProgram: one kernel, run over one lane (PointEvaluator) or over
// up to kMaxBatch lanes of structure-of-arrays registers (BatchPointEvaluator).
#include "core/eval/point_evaluator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/ops/point_ops.h"

namespace surf4 {
namespace {

using namespace point_ops;

// Register r's lanes start at regs + r * stride. kLanes > 0 fixes the lane count at compile
// time (1 for the single-point evaluator); 0 takes m at run time. tmp: m lanes of scratch.
template <typename T, int kLanes>
SURF4_LANE_INLINE void run_values(const PointProgram& p, T* regs, size_t stride, int m_runtime,
                                  T* tmp, LaneMathSwitch<T> M) {
  const int m = kLanes > 0 ? kLanes : m_runtime;
  for (const PointInstr& in : p.code) {
    T* c = regs + in.out * stride;
    const T* a = regs + in.a * stride;
    const T* b = regs + in.b * stride;
    switch (in.op) {
      case Opcode::Const:
      case Opcode::Var: break;  // never in a program: build() makes them aliases
      case Opcode::Neg:
        map1(m, a, c, [](T x) { return -x; });
        break;
      case Opcode::Add:
        map2(m, a, b, c, [](T x, T y) { return x + y; });
        break;
      case Opcode::Sub:
        map2(m, a, b, c, [](T x, T y) { return x - y; });
        break;
      case Opcode::Mul:
        map2(m, a, b, c, [](T x, T y) { return x * y; });
        break;
      case Opcode::Div:
        map2(m, a, b, c, [](T x, T y) { return x / y; });
        break;
      case Opcode::Square:
        map1(m, a, c, [](T x) { return x * x; });
        break;
      case Opcode::PowInt:
        powi_lanes(m, a, in.imm, c, tmp);
        break;
      case Opcode::Pow:
        M.pow(m, a, b, c);
        break;
      case Opcode::Sqrt:
        map1(m, a, c, [](T x) { return std::sqrt(x); });
        break;
      case Opcode::Exp:
        M.exp(m, a, c);
        break;
      case Opcode::Log:
        M.log(m, a, c);
        break;
      case Opcode::Sin:
        if (in.out2 != kNoRegister)
          M.sincos(m, a, c, regs + in.out2 * stride);
        else
          M.sin(m, a, c);
        break;
      case Opcode::Cos:
        M.cos(m, a, c);
        break;
      case Opcode::Tan:
        M.tan(m, a, c);
        break;
      case Opcode::Sinh:
        M.sinh(m, a, c);
        if (in.out2 != kNoRegister) M.cosh(m, a, regs + in.out2 * stride);
        break;
      case Opcode::Cosh:
        M.cosh(m, a, c);
        break;
      case Opcode::Tanh:
        M.tanh(m, a, c);
        break;
      case Opcode::Asin:
        M.asin(m, a, c);
        break;
      case Opcode::Acos:
        M.acos(m, a, c);
        break;
      case Opcode::Atan:
        M.atan(m, a, c);
        break;
      case Opcode::Atan2:
        M.atan2(m, a, b, c);
        break;
      case Opcode::Abs:
        map1(m, a, c, [](T x) { return std::fabs(x); });
        break;
      case Opcode::Min:
        map2(m, a, b, c, [](T x, T y) { return point_ops::min(x, y); });
        break;
      case Opcode::Max:
        map2(m, a, b, c, [](T x, T y) { return point_ops::max(x, y); });
        break;
    }
  }
}

// Lanes past a batch's count are computed too (on whatever the registers hold: earlier
// points, or zeros), so that loops run over whole vectors of 16 floats / 8 doubles.
constexpr int kLaneGranule = 16;

}  // namespace

template <typename T>
PointEvaluator<T>::PointEvaluator(const Tape& tape) : PointEvaluator(tape, PointMath::Libm) {}

template <typename T>
PointEvaluator<T>::PointEvaluator(const Tape& tape, PointMath math)
    : tape_(&tape),
      math_(math),
      program_(PointProgram::build(tape)),
      slots_(program_.num_registers + 1, T(0)) {
  for (size_t k = 0; k < program_.constants.size(); ++k)
    slots_[program_.num_vars + k] = static_cast<T>(program_.constants[k]);
}

template <typename T>
void PointEvaluator<T>::eval(const T* x, T* out) {
  T* regs = slots_.data();
  std::copy(x, x + program_.num_vars, regs);
  run_values<T, 1>(program_, regs, 1, 1, regs + program_.num_registers,
                   {math_ == PointMath::Vector});
  for (size_t k = 0; k < program_.outputs.size(); ++k) out[k] = regs[program_.outputs[k]];
}

template <typename T>
BatchPointEvaluator<T>::BatchPointEvaluator(const Tape& tape)
    : BatchPointEvaluator(tape, PointMath::Libm) {}

template <typename T>
BatchPointEvaluator<T>::BatchPointEvaluator(const Tape& tape, PointMath math)
    : tape_(&tape),
      math_(math),
      program_(PointProgram::build(tape)),
      slots_(size_t(program_.num_registers + 1) * kMaxBatch, T(0)) {
  for (size_t k = 0; k < program_.constants.size(); ++k)
    std::fill_n(slots_.data() + (program_.num_vars + k) * kMaxBatch, kMaxBatch,
                static_cast<T>(program_.constants[k]));
}

template <typename T>
void BatchPointEvaluator<T>::eval(int count, const T* const* x, T* const* out) {
  T* regs = slots_.data();
  T* tmp = regs + size_t(program_.num_registers) * kMaxBatch;
  // More than kMaxBatch points are taken kMaxBatch at a time.
  for (int start = 0; start < count; start += kMaxBatch) {
    const int mc = std::min(kMaxBatch, count - start);
    const int m = std::min(kMaxBatch, (mc + kLaneGranule - 1) / kLaneGranule * kLaneGranule);
    for (int v = 0; v < program_.num_vars; ++v)
      std::copy(x[v] + start, x[v] + start + mc, regs + size_t(v) * kMaxBatch);
    run_values<T, 0>(program_, regs, kMaxBatch, m, tmp, {math_ == PointMath::Vector});
    for (size_t k = 0; k < program_.outputs.size(); ++k) {
      const T* r = regs + size_t(program_.outputs[k]) * kMaxBatch;
      std::copy(r, r + mc, out[k] + start);
    }
  }
}

template class PointEvaluator<double>;
template class PointEvaluator<float>;
template class BatchPointEvaluator<double>;
template class BatchPointEvaluator<float>;

}  // namespace surf4
