// Forward-mode gradients over points: F and its Jacobian at a point, single and batched,
// in double or float.
#pragma once

#include <vector>

#include "core/eval/point_program.h"
#include "core/expr/tape.h"

namespace surf4 {

// Cheap to build (the tape must outlive the evaluator); each holds its own registers, so own
// one per thread. Math mode: see PointMath (Libm unless asked). Values are bit for bit those
// of the point evaluators in the same mode. Both classes throw std::invalid_argument for
// tapes with more than PointProgram::kMaxMaskVars variables.
template <typename T>
class GradientEvaluator {
 public:
  explicit GradientEvaluator(const Tape& tape);
  GradientEvaluator(const Tape& tape, PointMath math);
  // x[n] -> value[m], jac[m*n] row-major (jac[k*n + j] = dF_k/dx_j).
  void eval(const T* x, T* value, T* jac);

 private:
  const Tape* tape_;
  PointMath math_;
  PointProgram program_;
  std::vector<T> slots_;  // registers x (1 + n), then scratch
};

template <typename T>
class BatchGradientEvaluator {
 public:
  static constexpr int kMaxBatch = 256;
  explicit BatchGradientEvaluator(const Tape& tape);
  BatchGradientEvaluator(const Tape& tape, PointMath math);
  // x[v][i]; value[k][i]; jac[k*n + j][i] = dF_k/dx_j at point i. count <= kMaxBatch
  // (larger counts are accepted too).
  void eval(int count, const T* const* x, T* const* value, T* const* jac);

  // Points are evaluated kChunk at a time, so that the live registers of even a long tape
  // (value and n partials each) stay in L1.
  static constexpr int kChunk = 64;
  // One chunk without the copies out, for a caller that uses each chunk's results at once:
  // evaluates count <= kChunk points x[v][i] and points value[k] and jac[k*n + j] at the
  // evaluator's own rows of results (a row of zeros where dF_k/dx_j is structurally zero),
  // valid until the next call. The values are those eval() writes, bit for bit.
  void eval_chunk(int count, const T* const* x, const T** value, const T** jac);

 private:
  const Tape* tape_;
  PointMath math_;
  PointProgram program_;
  AlignedVector<T> slots_;  // registers x (1 + n) x kChunk, then scratch lanes
  std::vector<const T*> rows_;  // eval's view of each chunk's results (eval_chunk's value, jac)
};

extern template class GradientEvaluator<double>;
extern template class GradientEvaluator<float>;
extern template class BatchGradientEvaluator<double>;
extern template class BatchGradientEvaluator<float>;

}  // namespace surf4
