// Forward-mode interval derivatives: every slot carries its value interval and n partial
// intervals, and each clause applies its chain rule with the rigorous ivl:: operations.
// One clause walker serves the single-box and batched evaluators alike (same kernels).
//
// Non-smooth and singular points: abs' over a box containing 0 is [-1,1]; min/max take the
// hull of both partials where the operands overlap; where a derivative coefficient has no
// value although the function has one (sqrt' or log' at an argument touching only 0, asin' at
// an argument [1,1]), the coefficient is the whole line. A partial times [0,0] is exactly 0,
// so a variable a subexpression does not use keeps a zero partial through any of these.
// A slot whose value is empty has empty partials.
#include "core/eval/interval_jacobian_evaluator.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

#include "core/eval/detail/interval_plan.h"

namespace surf4 {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMax = std::numeric_limits<double>::max();

// A (lo, hi) pair of row pointers: one value or partial row, or one scratch row.
struct Row {
  double* lo;
  double* hi;
};

inline ivl::Rows rows(Row a, Row b, Row out) { return {a.lo, a.hi, b.lo, b.hi, out.lo, out.hi}; }
inline ivl::Rows rows(Row a, Row out) { return {a.lo, a.hi, nullptr, nullptr, out.lo, out.hi}; }

// Scratch rows used by the chain rules; kOnes holds [1,1] in every lane.
enum Temp { kT0, kT1, kT2, kT3, kP0, kP1, kOnes, kNumTemps };

// Which variables each slot depends on (bit j: x_j), all bits for more than 64 variables.
// The partials outside a slot's set are exactly [0, 0] and are not computed.
std::vector<uint64_t> dependency_masks(const Tape& tape) {
  std::vector<uint64_t> deps(tape.num_slots(), 0);
  const bool all = tape.num_vars > 64;
  for (int v = 0; v < tape.num_vars; ++v) deps[v] = all ? ~uint64_t{0} : uint64_t{1} << v;
  for (const Clause& c : tape.clauses)
    deps[c.out] = deps[c.a] | (arity(c.op) == 2 ? deps[c.b] : 0);
  return deps;
}

// The variables a clause's partials are computed for (no allocation up to 64 variables).
class ActiveSet {
 public:
  explicit ActiveSet(int n) : big_(n > 64 ? n : 0), index_(n > 64 ? big_.data() : small_) {}
  const int* begin() const { return index_; }
  const int* end() const { return index_ + size_; }
  void set(uint64_t mask, int n) {
    size_ = 0;
    for (int j = 0; j < n; ++j)
      if (n > 64 || ((mask >> j) & 1)) index_[size_++] = j;
  }

 private:
  int small_[64];
  std::vector<int> big_;
  int* index_;
  int size_ = 0;
};

// Runs every clause over `count` lanes. Store gives rows: value(s) and partial(s, j) of slot
// s, temp(k) of scratch k, clip() (a scratch flag row: the Jacobian does not report clips),
// and apply(op, imm, count, rows, clip), which runs one interval operation on rows: the
// batched store loops (ivl::run), the single store calls the same kernels once (ivl::one);
// apply_pair likewise for ivl::pair / ivl::pair_one.
template <class Store>
void walk_clauses(const Tape& tape, const std::vector<uint64_t>& deps, int count, Store& st) {
  const int n = tape.num_vars;
  uint8_t* clip = st.clip();
  ActiveSet active(n);
  auto run = [&](Opcode op, int32_t imm, const ivl::Rows& r) { st.apply(op, imm, count, r, clip); };
  auto fill = [&](Row r, double lo, double hi) {
    for (int i = 0; i < count; ++i) {
      r.lo[i] = lo;
      r.hi[i] = hi;
    }
  };
  // coef * partial(a, j) for every j: the chain rule of a unary op f, coef = f'(a).
  auto scale_partials = [&](Row coef, uint32_t a, uint32_t out) {
    for (int j : active) run(Opcode::Mul, 0, rows(coef, st.partial(a, j), st.partial(out, j)));
  };
  // A coefficient that came out empty while the clause has a value: the derivative is
  // unbounded there (e.g. sqrt' at 0), so use the whole line.
  auto unbounded_if_empty = [&](Row coef, Row value) {
    for (int i = 0; i < count; ++i) {
      const bool e = coef.lo[i] > coef.hi[i] && value.lo[i] <= value.hi[i];
      coef.lo[i] = e ? -kInf : coef.lo[i];
      coef.hi[i] = e ? kInf : coef.hi[i];
    }
  };
  // 2a: exact, except that a doubled lower bound beyond DBL_MAX stays DBL_MAX (canonical).
  auto twice = [&](Row a, Row out) {
    for (int i = 0; i < count; ++i) {
      const bool e = a.lo[i] > a.hi[i];
      const double l = 2.0 * a.lo[i], h = 2.0 * a.hi[i];
      out.lo[i] = e ? kInf : (l < kMax ? l : kMax);
      out.hi[i] = e ? -kInf : (h > -kMax ? h : -kMax);
    }
  };
  const Row ones = st.temp(kOnes);
  const Row t0 = st.temp(kT0), t1 = st.temp(kT1), t2 = st.temp(kT2), t3 = st.temp(kT3);
  const Row p0 = st.temp(kP0), p1 = st.temp(kP1);

  for (const Clause& c : tape.clauses) {
    const Opcode op = ivl::effective_op(c);
    active.set(deps[c.out], n);
    const bool binary = arity(op) == 2;
    const Row va = st.value(c.a), vout = st.value(c.out);
    const Row vb = binary ? st.value(c.b) : Row{nullptr, nullptr};
    // sin, cos, sinh, cosh: the value and the derivative's function in one pass (pair()).
    auto pair = [&](Row first, Row second) {
      st.apply_pair(ivl::pair_kind(op), count, rows(va, first), second);
    };
    const bool paired = op == Opcode::Sin || op == Opcode::Cos || op == Opcode::Sinh || op == Opcode::Cosh;
    if (!paired) run(op, c.imm, rows(va, vb, vout));

    switch (op) {
      case Opcode::Const:
      case Opcode::Var:
        for (int j : active) run(Opcode::Var, 0, rows(st.partial(c.a, j), st.partial(c.out, j)));
        break;
      case Opcode::Neg:
        for (int j : active) run(Opcode::Neg, 0, rows(st.partial(c.a, j), st.partial(c.out, j)));
        break;
      case Opcode::Add:
      case Opcode::Sub:
        for (int j : active) {
          const ivl::Rows r = rows(st.partial(c.a, j), st.partial(c.b, j), st.partial(c.out, j));
          run(op, 0, r);
        }
        break;
      case Opcode::Mul:  // a' b + a b'
        for (int j : active) {
          run(Opcode::Mul, 0, rows(st.partial(c.a, j), vb, p0));
          run(Opcode::Mul, 0, rows(va, st.partial(c.b, j), p1));
          run(Opcode::Add, 0, rows(p0, p1, st.partial(c.out, j)));
        }
        break;
      case Opcode::Div:  // (a' - q b') / b with q = a / b
        for (int j : active) {
          run(Opcode::Mul, 0, rows(vout, st.partial(c.b, j), p0));
          run(Opcode::Sub, 0, rows(st.partial(c.a, j), p0, p1));
          run(Opcode::Div, 0, rows(p1, vb, st.partial(c.out, j)));
        }
        break;
      case Opcode::Square:  // 2 a a'
        twice(va, t0);
        scale_partials(t0, c.a, c.out);
        break;
      case Opcode::PowInt: {  // n a^(n-1) a'
        if (c.imm == 0) {
          for (int j : active) fill(st.partial(c.out, j), 0.0, 0.0);
          break;
        }
        if (c.imm == std::numeric_limits<int32_t>::min()) {
          fill(t2, -kInf, kInf);  // a^(n-1) is not an int32 power: no tighter claim
        } else {
          run(Opcode::PowInt, c.imm - 1, rows(va, t0));
          fill(t1, c.imm, c.imm);
          run(Opcode::Mul, 0, rows(t0, t1, t2));
        }
        unbounded_if_empty(t2, vout);
        scale_partials(t2, c.a, c.out);
        break;
      }
      case Opcode::Pow: {  // b a^(b-1) a' + log(a) a^b b'
        // b - 1, exactly when b is a point integer so that a^(b-1) keeps pow's integer meaning.
        run(Opcode::Sub, 0, rows(vb, ones, t0));
        for (int i = 0; i < count; ++i) {
          const double b = vb.lo[i];
          if (b == vb.hi[i] && std::fabs(b) <= 2147483647.0 && b == std::floor(b))
            t0.lo[i] = t0.hi[i] = b - 1.0;
        }
        run(Opcode::Pow, 0, rows(va, t0, t1));
        run(Opcode::Mul, 0, rows(vb, t1, t2));  // t2 = b a^(b-1)
        unbounded_if_empty(t2, vout);
        run(Opcode::Log, 0, rows(va, t0));
        run(Opcode::Mul, 0, rows(t0, vout, t3));  // t3 = log(a) a^b
        unbounded_if_empty(t3, vout);
        for (int j : active) {
          run(Opcode::Mul, 0, rows(t2, st.partial(c.a, j), p0));
          run(Opcode::Mul, 0, rows(t3, st.partial(c.b, j), p1));
          run(Opcode::Add, 0, rows(p0, p1, st.partial(c.out, j)));
        }
        break;
      }
      case Opcode::Sqrt:  // a' / (2 sqrt a)
        twice(vout, t0);
        run(Opcode::Div, 0, rows(ones, t0, t1));
        unbounded_if_empty(t1, vout);
        scale_partials(t1, c.a, c.out);
        break;
      case Opcode::Exp:
        scale_partials(vout, c.a, c.out);
        break;
      case Opcode::Log:  // a' / a over the part of a inside the domain
        for (int i = 0; i < count; ++i) {
          t0.lo[i] = va.lo[i] < 0.0 ? 0.0 : va.lo[i];
          t0.hi[i] = va.hi[i];
        }
        run(Opcode::Div, 0, rows(ones, t0, t1));
        unbounded_if_empty(t1, vout);
        scale_partials(t1, c.a, c.out);
        break;
      case Opcode::Sin:  // cos(a) a'
        pair(vout, t0);
        scale_partials(t0, c.a, c.out);
        break;
      case Opcode::Cos:  // -sin(a) a'
        pair(t1, vout);
        run(Opcode::Neg, 0, rows(t1, t0));
        scale_partials(t0, c.a, c.out);
        break;
      case Opcode::Tan:  // (1 + tan^2) a'
        run(Opcode::Square, 0, rows(vout, t1));
        run(Opcode::Add, 0, rows(ones, t1, t0));
        scale_partials(t0, c.a, c.out);
        break;
      case Opcode::Sinh:  // cosh(a) a'
        pair(vout, t0);
        scale_partials(t0, c.a, c.out);
        break;
      case Opcode::Cosh:  // sinh(a) a'
        pair(t0, vout);
        scale_partials(t0, c.a, c.out);
        break;
      case Opcode::Tanh:  // (1 - tanh^2) a'
        run(Opcode::Square, 0, rows(vout, t1));
        run(Opcode::Sub, 0, rows(ones, t1, t0));
        scale_partials(t0, c.a, c.out);
        break;
      case Opcode::Asin:
      case Opcode::Acos: {  // +-a' / sqrt(1 - a^2) over a clipped to [-1, 1]
        for (int i = 0; i < count; ++i) {
          t0.lo[i] = va.lo[i] < -1.0 ? -1.0 : va.lo[i];
          t0.hi[i] = va.hi[i] > 1.0 ? 1.0 : va.hi[i];
        }
        run(Opcode::Square, 0, rows(t0, t1));
        run(Opcode::Sub, 0, rows(ones, t1, t2));
        run(Opcode::Sqrt, 0, rows(t2, t3));
        run(Opcode::Div, 0, rows(ones, t3, t0));
        unbounded_if_empty(t0, vout);
        if (op == Opcode::Acos) {
          run(Opcode::Neg, 0, rows(t0, t1));
          scale_partials(t1, c.a, c.out);
        } else {
          scale_partials(t0, c.a, c.out);
        }
        break;
      }
      case Opcode::Atan:  // a' / (1 + a^2)
        run(Opcode::Square, 0, rows(va, t1));
        run(Opcode::Add, 0, rows(ones, t1, t2));
        run(Opcode::Div, 0, rows(ones, t2, t0));
        scale_partials(t0, c.a, c.out);
        break;
      case Opcode::Atan2:  // y = a, x = b: (x y' - y x') / (x^2 + y^2)
        run(Opcode::Square, 0, rows(vb, t0));
        run(Opcode::Square, 0, rows(va, t1));
        run(Opcode::Add, 0, rows(t0, t1, t2));
        run(Opcode::Div, 0, rows(vb, t2, t0));  // x / r^2
        run(Opcode::Div, 0, rows(va, t2, t1));  // y / r^2
        unbounded_if_empty(t0, vout);
        unbounded_if_empty(t1, vout);
        for (int j : active) {
          run(Opcode::Mul, 0, rows(t0, st.partial(c.a, j), p0));
          run(Opcode::Mul, 0, rows(t1, st.partial(c.b, j), p1));
          run(Opcode::Sub, 0, rows(p0, p1, st.partial(c.out, j)));
        }
        break;
      case Opcode::Abs:
        for (int i = 0; i < count; ++i) {
          const bool pos = va.lo[i] > 0.0, neg = va.hi[i] < 0.0;
          t0.lo[i] = pos ? 1.0 : -1.0;
          t0.hi[i] = neg ? -1.0 : 1.0;
        }
        scale_partials(t0, c.a, c.out);
        break;
      case Opcode::Min:
      case Opcode::Max:
        // Which operand is the result: a alone where a lies strictly on the chosen side of b,
        // b alone where b does, the hull of both partials where they overlap.
        for (int j : active) {
          const Row pa = st.partial(c.a, j), pb = st.partial(c.b, j), po = st.partial(c.out, j);
          for (int i = 0; i < count; ++i) {
            const bool a_only = op == Opcode::Min ? va.hi[i] < vb.lo[i] : va.lo[i] > vb.hi[i];
            const bool b_only = op == Opcode::Min ? vb.hi[i] < va.lo[i] : vb.lo[i] > va.hi[i];
            const double hl = pa.lo[i] < pb.lo[i] ? pa.lo[i] : pb.lo[i];
            const double hh = pa.hi[i] > pb.hi[i] ? pa.hi[i] : pb.hi[i];
            po.lo[i] = a_only ? pa.lo[i] : (b_only ? pb.lo[i] : hl);
            po.hi[i] = a_only ? pa.hi[i] : (b_only ? pb.hi[i] : hh);
          }
        }
        break;
    }
    // Partials through variables the clause does not depend on are exactly 0.
    for (int j = 0; j < n; ++j)
      if (n <= 64 && !((deps[c.out] >> j) & 1)) fill(st.partial(c.out, j), 0.0, 0.0);
    // No value, no derivative.
    for (int j = 0; j < n; ++j) {
      const Row po = st.partial(c.out, j);
      for (int i = 0; i < count; ++i) {
        const bool e = vout.lo[i] > vout.hi[i];
        po.lo[i] = e ? kInf : po.lo[i];
        po.hi[i] = e ? -kInf : po.hi[i];
      }
    }
  }
}

// The value and partials of a variable or constant slot, one lane.
inline void seed(Interval v, int slot_var, int n, Interval* value, Interval* partial) {
  *value = v;
  for (int j = 0; j < n; ++j) {
    const double p = j == slot_var ? 1.0 : 0.0;
    partial[j] = v.empty() ? Interval::make_empty() : Interval(p, p);
  }
}

}  // namespace

// ---- one box per call: slots_ holds (value, partial 0..n-1) per slot, one lane each ----

namespace {
struct SingleStore {
  Interval* slots;
  int stride;  // 1 + n
  Interval* temps;
  uint8_t* flag;
  Row value(uint32_t s) { return at(slots[size_t{s} * stride]); }
  Row partial(uint32_t s, int j) { return at(slots[size_t{s} * stride + 1 + j]); }
  Row temp(int k) { return at(temps[k]); }
  uint8_t* clip() { return flag; }
  static Row at(Interval& v) { return {&v.lo, &v.hi}; }
  void apply(Opcode op, int32_t imm, int, const ivl::Rows& r, uint8_t*) {
    const Interval b = r.blo ? Interval(*r.blo, *r.bhi) : Interval();
    bool clipped = false;
    const Interval v = ivl::one(op, imm, Interval(*r.alo, *r.ahi), b, clipped);
    *r.olo = v.lo;
    *r.ohi = v.hi;
  }
  void apply_pair(Opcode op, int, const ivl::Rows& r, Row second) {
    Interval first, other;
    ivl::pair_one(op, Interval(*r.alo, *r.ahi), first, other);
    *r.olo = first.lo;
    *r.ohi = first.hi;
    *second.lo = other.lo;
    *second.hi = other.hi;
  }
};
}  // namespace

IntervalJacobianEvaluator::IntervalJacobianEvaluator(const Tape& tape)
    : tape_(&tape), slots_(static_cast<size_t>(tape.num_slots()) * (1 + tape.num_vars)) {
  ivl::validate_tape(tape);
  deps_ = dependency_masks(tape);
  const int n = tape.num_vars;
  for (size_t k = 0; k < tape.constants.size(); ++k) {
    const TapeConstant& c = tape.constants[k];
    Interval* s = &slots_[(tape.first_constant_slot() + k) * (1 + n)];
    seed(canonical(Interval(c.lo, c.hi)), -1, n, s, s + 1);
  }
}

void IntervalJacobianEvaluator::eval(const Interval* box, Interval* value, Interval* jac) {
  const Tape& t = *tape_;
  const int n = t.num_vars;
  for (int v = 0; v < n; ++v) {
    Interval* s = &slots_[size_t(v) * (1 + n)];
    seed(canonical(box[v]), v, n, s, s + 1);
  }
  Interval temps[kNumTemps];
  temps[kOnes] = Interval(1.0, 1.0);
  uint8_t flag = 0;
  SingleStore st{slots_.data(), 1 + n, temps, &flag};
  walk_clauses(t, deps_, 1, st);
  for (int k = 0; k < t.num_outputs(); ++k) {
    const Interval* s = &slots_[size_t{t.outputs[k]} * (1 + n)];
    value[k] = s[0];
    for (int j = 0; j < n; ++j) jac[k * n + j] = s[1 + j];
  }
}

// ---- batched: row (slot, component) of kMaxBatch lanes, component 0 the value ----

namespace {
struct BatchStore {
  double* lo;
  double* hi;
  int stride;  // 1 + n
  double* tlo;
  double* thi;
  uint8_t* flags;
  static constexpr size_t kLanes = BatchIntervalJacobianEvaluator::kMaxBatch;
  Row row(size_t r) { return {lo + r * kLanes, hi + r * kLanes}; }
  Row value(uint32_t s) { return row(size_t{s} * stride); }
  Row partial(uint32_t s, int j) { return row(size_t{s} * stride + 1 + j); }
  Row temp(int k) { return {tlo + size_t(k) * kLanes, thi + size_t(k) * kLanes}; }
  uint8_t* clip() { return flags; }
  void apply(Opcode op, int32_t imm, int count, const ivl::Rows& r, uint8_t* clip) {
    ivl::run(op, imm, count, r, clip);
  }
  void apply_pair(Opcode op, int count, const ivl::Rows& r, Row second) {
    ivl::pair(op, count, r, second.lo, second.hi);
  }
};
}  // namespace

BatchIntervalJacobianEvaluator::BatchIntervalJacobianEvaluator(const Tape& tape)
    : tape_(&tape),
      lo_(static_cast<size_t>(tape.num_slots()) * (1 + tape.num_vars) * kMaxBatch),
      hi_(lo_.size()),
      tlo_(size_t{kNumTemps} * kMaxBatch),
      thi_(size_t{kNumTemps} * kMaxBatch),
      flags_(kMaxBatch, 0) {
  ivl::validate_tape(tape);
  deps_ = dependency_masks(tape);
  const int n = tape.num_vars;
  BatchStore st{lo_.data(), hi_.data(), 1 + n, tlo_.data(), thi_.data(), flags_.data()};
  for (size_t k = 0; k < tape.constants.size(); ++k) {
    const TapeConstant& c = tape.constants[k];
    const uint32_t slot = tape.first_constant_slot() + static_cast<uint32_t>(k);
    Interval v[1], p[1];
    seed(canonical(Interval(c.lo, c.hi)), -1, 1, v, p);  // the same value and zero partial
    for (int i = 0; i < kMaxBatch; ++i) {
      st.value(slot).lo[i] = v[0].lo;
      st.value(slot).hi[i] = v[0].hi;
      for (int j = 0; j < n; ++j) {
        st.partial(slot, j).lo[i] = p[0].lo;
        st.partial(slot, j).hi[i] = p[0].hi;
      }
    }
  }
  for (int i = 0; i < kMaxBatch; ++i) {
    st.temp(kOnes).lo[i] = 1.0;
    st.temp(kOnes).hi[i] = 1.0;
  }
}

void BatchIntervalJacobianEvaluator::eval(int count, const double* const* lo,
                                          const double* const* hi, double* const* value_lo,
                                          double* const* value_hi, double* const* jac_lo,
                                          double* const* jac_hi) {
  if (count < 0 || count > kMaxBatch) throw std::invalid_argument("batch count out of range");
  if (count == 0) return;
  const Tape& t = *tape_;
  const int n = t.num_vars;
  BatchStore st{lo_.data(), hi_.data(), 1 + n, tlo_.data(), thi_.data(), flags_.data()};
  for (int v = 0; v < n; ++v) {
    const Row val = st.value(static_cast<uint32_t>(v));
    for (int i = 0; i < count; ++i) {
      const Interval c = canonical(Interval(lo[v][i], hi[v][i]));
      val.lo[i] = c.lo;
      val.hi[i] = c.hi;
    }
    for (int j = 0; j < n; ++j) {
      const Row p = st.partial(static_cast<uint32_t>(v), j);
      const double unit = j == v ? 1.0 : 0.0;
      for (int i = 0; i < count; ++i) {
        const bool e = val.lo[i] > val.hi[i];
        p.lo[i] = e ? kInf : unit;
        p.hi[i] = e ? -kInf : unit;
      }
    }
  }
  walk_clauses(t, deps_, count, st);
  for (int k = 0; k < t.num_outputs(); ++k) {
    const uint32_t s = t.outputs[k];
    std::memcpy(value_lo[k], st.value(s).lo, sizeof(double) * count);
    std::memcpy(value_hi[k], st.value(s).hi, sizeof(double) * count);
    for (int j = 0; j < n; ++j) {
      std::memcpy(jac_lo[k * n + j], st.partial(s, j).lo, sizeof(double) * count);
      std::memcpy(jac_hi[k * n + j], st.partial(s, j).hi, sizeof(double) * count);
    }
  }
}

}  // namespace surf4
