// Interval evaluation of a tape, one box per call and batched. Both walk the tape once and
// run the same ivl:: per-lane kernels (the single evaluator directly, the batched one in
// loops over its boxes that vectorise), so their results agree bit for bit.
#include "core/eval/interval_evaluator.h"

#include <cstring>
#include <stdexcept>

#include "core/eval/detail/interval_plan.h"

namespace surf4 {

IntervalEvaluator::IntervalEvaluator(const Tape& tape) : tape_(&tape), slots_(tape.num_slots()) {
  ivl::validate_tape(tape);
  fused_ = ivl::fused_plan(tape);
  for (size_t k = 0; k < tape.constants.size(); ++k) {
    const TapeConstant& c = tape.constants[k];
    slots_[tape.first_constant_slot() + k] = canonical(Interval(c.lo, c.hi));
  }
}

bool IntervalEvaluator::eval(const Interval* box, Interval* out) {
  const Tape& t = *tape_;
  for (int v = 0; v < t.num_vars; ++v) slots_[v] = canonical(box[v]);
  bool clipped = false;
  for (size_t i = 0; i < t.clauses.size(); ++i) {
    const Clause& c = t.clauses[i];
    if (fused_[i] == ivl::kFusedLater) continue;
    if (fused_[i] >= 0) {  // sin and cos (sinh and cosh) of one slot; neither clips
      const Clause& p = t.clauses[fused_[i]];
      const bool first = ivl::gives_first(c.op);
      ivl::pair_one(ivl::pair_kind(c.op), slots_[c.a], slots_[first ? c.out : p.out],
                    slots_[first ? p.out : c.out]);
      continue;
    }
    const Opcode op = ivl::effective_op(c);
    const Interval b = arity(op) == 2 ? slots_[c.b] : Interval();
    slots_[c.out] = ivl::one(op, c.imm, slots_[c.a], b, clipped);  // slots are canonical
  }
  for (int k = 0; k < t.num_outputs(); ++k) out[k] = slots_[t.outputs[k]];
  return clipped;
}

BatchIntervalEvaluator::BatchIntervalEvaluator(const Tape& tape)
    : tape_(&tape),
      lo_(static_cast<size_t>(tape.num_slots()) * kMaxBatch),
      hi_(static_cast<size_t>(tape.num_slots()) * kMaxBatch),
      clip_(kMaxBatch, 0) {
  ivl::validate_tape(tape);
  fused_ = ivl::fused_plan(tape);
  // Constants are the same in every lane: written once here, never overwritten.
  for (size_t k = 0; k < tape.constants.size(); ++k) {
    const TapeConstant& c = tape.constants[k];
    const Interval v = canonical(Interval(c.lo, c.hi));
    const size_t row = (tape.first_constant_slot() + k) * kMaxBatch;
    for (int i = 0; i < kMaxBatch; ++i) {
      lo_[row + i] = v.lo;
      hi_[row + i] = v.hi;
    }
  }
}

void BatchIntervalEvaluator::eval(int count, const double* const* lo, const double* const* hi,
                                  double* const* out_lo, double* const* out_hi) {
  if (count < 0 || count > kMaxBatch) throw std::invalid_argument("batch count out of range");
  if (count == 0) return;
  const Tape& t = *tape_;
  double* L = lo_.data();
  double* H = hi_.data();
  for (int v = 0; v < t.num_vars; ++v) {
    double* __restrict rl = L + static_cast<size_t>(v) * kMaxBatch;
    double* __restrict rh = H + static_cast<size_t>(v) * kMaxBatch;
    const double* __restrict il = lo[v];
    const double* __restrict ih = hi[v];
    for (int i = 0; i < count; ++i) {
      const Interval c = canonical(Interval(il[i], ih[i]));
      rl[i] = c.lo;
      rh[i] = c.hi;
    }
  }
  std::memset(clip_.data(), 0, static_cast<size_t>(count));
  for (size_t i = 0; i < t.clauses.size(); ++i) {
    const Clause& c = t.clauses[i];
    if (fused_[i] == ivl::kFusedLater) continue;
    if (fused_[i] >= 0) {
      const Clause& p = t.clauses[fused_[i]];
      const bool first = ivl::gives_first(c.op);
      const size_t o1 = size_t{first ? c.out : p.out} * kMaxBatch;
      const size_t o2 = size_t{first ? p.out : c.out} * kMaxBatch;
      const ivl::Rows rows{L + size_t{c.a} * kMaxBatch, H + size_t{c.a} * kMaxBatch, nullptr,
                           nullptr, L + o1, H + o1};
      ivl::pair(ivl::pair_kind(c.op), count, rows, L + o2, H + o2);
      continue;
    }
    const Opcode op = ivl::effective_op(c);
    const bool binary = arity(op) == 2;
    const ivl::Rows rows{L + size_t{c.a} * kMaxBatch, H + size_t{c.a} * kMaxBatch,
                         binary ? L + size_t{c.b} * kMaxBatch : nullptr,
                         binary ? H + size_t{c.b} * kMaxBatch : nullptr,
                         L + size_t{c.out} * kMaxBatch, H + size_t{c.out} * kMaxBatch};
    ivl::run(op, c.imm, count, rows, clip_.data());
  }
  for (int k = 0; k < t.num_outputs(); ++k) {
    const size_t row = size_t{t.outputs[k]} * kMaxBatch;
    std::memcpy(out_lo[k], L + row, sizeof(double) * count);
    std::memcpy(out_hi[k], H + row, sizeof(double) * count);
  }
}

}  // namespace surf4
