// Forward-mode gradients over points: F and its Jacobian at a point, single and batched,
// in double or float.
#pragma once

#include <vector>

#include "core/expr/tape.h"

namespace surf4 {

template <typename T>
class GradientEvaluator {
 public:
  explicit GradientEvaluator(const Tape& tape);
  // x[n] -> value[m], jac[m*n] row-major (jac[k*n + j] = dF_k/dx_j).
  void eval(const T* x, T* value, T* jac);

 private:
  const Tape* tape_;
  std::vector<T> slots_;  // num_slots x (1 + n)
};

template <typename T>
class BatchGradientEvaluator {
 public:
  static constexpr int kMaxBatch = 256;
  explicit BatchGradientEvaluator(const Tape& tape);
  // x[v][i]; value[k][i]; jac[k*n + j][i] = dF_k/dx_j at point i.
  void eval(int count, const T* const* x, T* const* value, T* const* jac);

 private:
  const Tape* tape_;
  std::vector<T> slots_;  // num_slots x (1 + n) x kMaxBatch
};

extern template class GradientEvaluator<double>;
extern template class GradientEvaluator<float>;
extern template class BatchGradientEvaluator<double>;
extern template class BatchGradientEvaluator<float>;

}  // namespace surf4
