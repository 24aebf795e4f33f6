// Forward-mode derivatives over intervals: rigorous enclosures of F and of its Jacobian
// over a box, one box per call and batched.
#pragma once

#include <cstdint>
#include <vector>

#include "core/ops/interval.h"
#include "core/expr/tape.h"

namespace surf4 {

class IntervalJacobianEvaluator {
 public:
  explicit IntervalJacobianEvaluator(const Tape& tape);
  // box[n] -> value[m], jac[m*n] row-major (jac[k*n + j] = dF_k/dx_j over the box).
  void eval(const Interval* box, Interval* value, Interval* jac);

 private:
  const Tape* tape_;
  std::vector<Interval> slots_;  // num_slots x (1 + n)
  std::vector<uint64_t> deps_;   // per slot: the variables it depends on (bit j)
};

class BatchIntervalJacobianEvaluator {
 public:
  static constexpr int kMaxBatch = 128;
  explicit BatchIntervalJacobianEvaluator(const Tape& tape);
  // Results are bit for bit those of IntervalJacobianEvaluator on each box.
  // SoA like BatchIntervalEvaluator; jac_lo[k*n + j][i] = lower bound of dF_k/dx_j on box i.
  void eval(int count, const double* const* lo, const double* const* hi, double* const* value_lo,
            double* const* value_hi, double* const* jac_lo, double* const* jac_hi);

 private:
  const Tape* tape_;
  std::vector<double> lo_, hi_;    // num_slots x (1 + n) x kMaxBatch
  std::vector<double> tlo_, thi_;  // scratch rows of the chain rules, x kMaxBatch
  std::vector<uint8_t> flags_;     // clip flags of the value pass (not reported)
  std::vector<uint64_t> deps_;     // per slot: the variables it depends on (bit j)
};

}  // namespace surf4
