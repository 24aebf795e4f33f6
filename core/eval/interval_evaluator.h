// Rigorous interval evaluation of a tape: one box per call (IntervalEvaluator) and many
// boxes per call in structure-of-arrays layout (BatchIntervalEvaluator).
#pragma once

#include <cstdint>
#include <vector>

#include "core/ops/interval.h"
#include "core/expr/tape.h"

namespace surf4 {

// Cheap to build; own one per thread (holds its scratch slots).
class IntervalEvaluator {
 public:
  explicit IntervalEvaluator(const Tape& tape);
  // box[num_vars] -> out[num_outputs]. Returns true when some operation clipped its
  // operand to a natural domain (part of the box lies outside F's domain).
  bool eval(const Interval* box, Interval* out);

 private:
  const Tape* tape_;
  std::vector<Interval> slots_;
  std::vector<int32_t> fused_;   // sin/cos and sinh/cosh pairs run together (ivl::fused_plan)
};

class BatchIntervalEvaluator {
 public:
  static constexpr int kMaxBatch = 256;
  explicit BatchIntervalEvaluator(const Tape& tape);
  // count <= kMaxBatch boxes. lo[v][i], hi[v][i]: variable v of box i.
  // out_lo[k][i], out_hi[k][i]: component k of F over box i.
  // Results are bit for bit those of IntervalEvaluator on each box.
  void eval(int count, const double* const* lo, const double* const* hi, double* const* out_lo,
            double* const* out_hi);
  // After eval: whether box i (i < count) clipped, as IntervalEvaluator::eval would return.
  bool clipped(int i) const { return clip_[i] != 0; }

 private:
  const Tape* tape_;
  std::vector<double> lo_, hi_;  // num_slots x kMaxBatch
  std::vector<uint8_t> clip_;    // kMaxBatch flags of the last eval
  std::vector<int32_t> fused_;   // sin/cos and sinh/cosh pairs run together (ivl::fused_plan)
};

}  // namespace surf4
