// Point evaluation of a tape in double or float: one point per call, and many points per
// call in structure-of-arrays layout, written so the compiler vectorises the inner loops.
#pragma once

#include <vector>

#include "core/eval/point_program.h"
#include "core/expr/tape.h"

namespace surf4 {

// Cheap to build (the tape must outlive the evaluator); each holds its own registers, so own
// one per thread. Math mode: see PointMath (Libm unless asked).
template <typename T>
class PointEvaluator {
 public:
  explicit PointEvaluator(const Tape& tape);
  PointEvaluator(const Tape& tape, PointMath math);
  // x[num_vars] -> out[num_outputs]
  void eval(const T* x, T* out);

 private:
  const Tape* tape_;
  PointMath math_;
  PointProgram program_;
  std::vector<T> slots_;  // one per register of program_
};

template <typename T>
class BatchPointEvaluator {
 public:
  static constexpr int kMaxBatch = 256;
  explicit BatchPointEvaluator(const Tape& tape);
  BatchPointEvaluator(const Tape& tape, PointMath math);
  // count <= kMaxBatch points; x[v][i] = variable v of point i; out[k][i] = F_k(point i).
  // (Larger counts are evaluated kMaxBatch points at a time.)
  void eval(int count, const T* const* x, T* const* out);

 private:
  const Tape* tape_;
  PointMath math_;
  PointProgram program_;
  AlignedVector<T> slots_;  // registers x kMaxBatch, then scratch lanes
};

extern template class PointEvaluator<double>;
extern template class PointEvaluator<float>;
extern template class BatchPointEvaluator<double>;
extern template class BatchPointEvaluator<float>;

}  // namespace surf4
