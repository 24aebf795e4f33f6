// Test support for the point and gradient evaluators: tapes built by hand (independent of the
// parser), and a 256-bit MPFR interpreter of a tape that gives reference values and gradients.
#pragma once

#include <mpfr.h>

#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/expr/tape.h"

namespace surf4::testing {

// Builds a Tape in the compiler's layout (variables, constants, clauses) from refs to nodes
// created in any order.
class TapeBuilder {
 public:
  struct Ref {
    int kind;  // 0 var, 1 constant, 2 clause
    uint32_t index;
  };
  explicit TapeBuilder(int num_vars) : num_vars_(num_vars) {}
  Ref var(int i) const { return {0, static_cast<uint32_t>(i)}; }
  Ref constant(double v) {
    constants_.push_back(v);
    return {1, static_cast<uint32_t>(constants_.size() - 1)};
  }
  Ref op(Opcode op, Ref a, Ref b = {0, 0}, int32_t imm = 0) {
    clauses_.push_back({op, imm, a, b});
    return {2, static_cast<uint32_t>(clauses_.size() - 1)};
  }
  Ref op(Opcode o, Ref a, int32_t imm) { return op(o, a, Ref{0, 0}, imm); }
  Tape build(const std::vector<Ref>& outputs) const {
    Tape t;
    t.num_vars = num_vars_;
    static const char* names[] = {"x", "y", "z", "w"};
    for (int i = 0; i < num_vars_; ++i)
      t.var_names.push_back(i < 4 ? names[i] : "x" + std::to_string(i + 1));
    for (double c : constants_) t.constants.push_back({c, c, c});
    for (size_t i = 0; i < clauses_.size(); ++i) {
      const auto& c = clauses_[i];
      t.clauses.push_back({c.op, c.imm, t.first_clause_slot() + static_cast<uint32_t>(i),
                           slot(t, c.a), slot(t, c.b)});
    }
    for (Ref r : outputs) t.outputs.push_back(slot(t, r));
    return t;
  }

 private:
  struct Pending {
    Opcode op;
    int32_t imm;
    Ref a, b;
  };
  uint32_t slot(const Tape& t, Ref r) const {
    return r.kind == 0   ? r.index
           : r.kind == 1 ? t.first_constant_slot() + r.index
                         : t.first_clause_slot() + r.index;
  }
  int num_vars_;
  std::vector<double> constants_;
  std::vector<Pending> clauses_;
};

// A 256-bit evaluation of a tape, and its gradient by a central difference with step 1e-30
// (truncation error ~1e-60 times the third derivative, rounding ~1e-47: far below double).
class MpfrTape {
 public:
  static constexpr mpfr_prec_t kPrec = 256;
  explicit MpfrTape(const Tape& t) : t_(t), slots_(t.num_slots()) {
    for (auto& s : slots_) mpfr_init2(&s, kPrec);
    mpfr_init2(h_, kPrec);
    mpfr_init2(tmp_, kPrec);
    mpfr_set_str(h_, "1e-30", 10, MPFR_RNDN);
  }
  ~MpfrTape() {
    for (auto& s : slots_) mpfr_clear(&s);
    mpfr_clear(h_);
    mpfr_clear(tmp_);
  }
  MpfrTape(const MpfrTape&) = delete;
  MpfrTape& operator=(const MpfrTape&) = delete;

  // F at x (exact doubles), rounded to double.
  std::vector<double> value(const std::vector<double>& x) {
    eval_at(x, -1, 0);
    std::vector<double> out;
    for (uint32_t o : t_.outputs) out.push_back(mpfr_get_d(&slots_[o], MPFR_RNDN));
    return out;
  }

  // jac[k*n + j] = dF_k/dx_j, rounded to double.
  std::vector<double> jacobian(const std::vector<double>& x) {
    const int n = t_.num_vars, m = t_.num_outputs();
    std::vector<double> jac(size_t(n) * m);
    std::vector<__mpfr_struct> plus(m);
    for (auto& p : plus) mpfr_init2(&p, kPrec);
    for (int j = 0; j < n; ++j) {
      eval_at(x, j, +1);
      for (int k = 0; k < m; ++k) mpfr_set(&plus[k], &slots_[t_.outputs[k]], MPFR_RNDN);
      eval_at(x, j, -1);
      for (int k = 0; k < m; ++k) {
        mpfr_sub(tmp_, &plus[k], &slots_[t_.outputs[k]], MPFR_RNDN);
        mpfr_div(tmp_, tmp_, h_, MPFR_RNDN);
        mpfr_div_ui(tmp_, tmp_, 2, MPFR_RNDN);
        jac[size_t(k) * n + j] = mpfr_get_d(tmp_, MPFR_RNDN);
      }
    }
    for (auto& p : plus) mpfr_clear(&p);
    return jac;
  }

 private:
  // Evaluates with x_j moved by dir * h (dir 0: no move).
  void eval_at(const std::vector<double>& x, int j, int dir) {
    const mpfr_rnd_t r = MPFR_RNDN;
    for (int v = 0; v < t_.num_vars; ++v) {
      mpfr_set_d(&slots_[v], x[v], r);
      if (v == j && dir > 0) mpfr_add(&slots_[v], &slots_[v], h_, r);
      if (v == j && dir < 0) mpfr_sub(&slots_[v], &slots_[v], h_, r);
    }
    for (size_t k = 0; k < t_.constants.size(); ++k)
      mpfr_set_d(&slots_[t_.first_constant_slot() + k], t_.constants[k].value, r);
    for (const Clause& c : t_.clauses) {
      mpfr_ptr o = &slots_[c.out];
      mpfr_srcptr a = &slots_[c.a], b = &slots_[c.b];
      switch (c.op) {
        case Opcode::Const:
        case Opcode::Var:
          mpfr_set(o, a, r);
          break;
        case Opcode::Neg:
          mpfr_neg(o, a, r);
          break;
        case Opcode::Add:
          mpfr_add(o, a, b, r);
          break;
        case Opcode::Sub:
          mpfr_sub(o, a, b, r);
          break;
        case Opcode::Mul:
          mpfr_mul(o, a, b, r);
          break;
        case Opcode::Div:
          mpfr_div(o, a, b, r);
          break;
        case Opcode::Square:
          mpfr_sqr(o, a, r);
          break;
        case Opcode::PowInt:
          mpfr_pow_si(o, a, c.imm, r);
          break;
        case Opcode::Pow:
          mpfr_pow(o, a, b, r);
          break;
        case Opcode::Sqrt:
          mpfr_sqrt(o, a, r);
          break;
        case Opcode::Exp:
          mpfr_exp(o, a, r);
          break;
        case Opcode::Log:
          mpfr_log(o, a, r);
          break;
        case Opcode::Sin:
          mpfr_sin(o, a, r);
          break;
        case Opcode::Cos:
          mpfr_cos(o, a, r);
          break;
        case Opcode::Tan:
          mpfr_tan(o, a, r);
          break;
        case Opcode::Sinh:
          mpfr_sinh(o, a, r);
          break;
        case Opcode::Cosh:
          mpfr_cosh(o, a, r);
          break;
        case Opcode::Tanh:
          mpfr_tanh(o, a, r);
          break;
        case Opcode::Asin:
          mpfr_asin(o, a, r);
          break;
        case Opcode::Acos:
          mpfr_acos(o, a, r);
          break;
        case Opcode::Atan:
          mpfr_atan(o, a, r);
          break;
        case Opcode::Atan2:
          mpfr_atan2(o, a, b, r);
          break;
        case Opcode::Abs:
          mpfr_abs(o, a, r);
          break;
        case Opcode::Min:
          mpfr_min(o, a, b, r);
          break;
        case Opcode::Max:
          mpfr_max(o, a, b, r);
          break;
      }
    }
  }

  const Tape& t_;
  std::vector<__mpfr_struct> slots_;
  mpfr_t h_, tmp_;
};

// A few composite tapes: preset f and the complex cosine (sin/cos and sinh/cosh of one
// argument: the fused pairs), and one with every other operation.
inline std::vector<Tape> composite_tapes() {
  std::vector<Tape> tapes;
  {  // f: x^2 + 3xz + cos(xw) - 3w + 1, 2wz + y^3 + xy
    TapeBuilder tb(4);
    auto x = tb.var(0), y = tb.var(1), z = tb.var(2), w = tb.var(3);
    auto three = tb.constant(3), one = tb.constant(1), two = tb.constant(2);
    auto f1 = tb.op(Opcode::Add,
                    tb.op(Opcode::Sub,
                          tb.op(Opcode::Add,
                                tb.op(Opcode::Add, tb.op(Opcode::Square, x),
                                      tb.op(Opcode::Mul, tb.op(Opcode::Mul, three, x), z)),
                                tb.op(Opcode::Cos, tb.op(Opcode::Mul, x, w))),
                          tb.op(Opcode::Mul, three, w)),
                    one);
    auto f2 = tb.op(Opcode::Add,
                    tb.op(Opcode::Add, tb.op(Opcode::Mul, tb.op(Opcode::Mul, two, w), z),
                          tb.op(Opcode::PowInt, y, 3)),
                    tb.op(Opcode::Mul, x, y));
    tapes.push_back(tb.build({f1, f2}));
  }
  {  // cos: z - cos(x)cosh(y), w + sin(x)sinh(y)
    TapeBuilder tb(4);
    auto x = tb.var(0), y = tb.var(1), z = tb.var(2), w = tb.var(3);
    auto f1 =
        tb.op(Opcode::Sub, z, tb.op(Opcode::Mul, tb.op(Opcode::Cos, x), tb.op(Opcode::Cosh, y)));
    auto f2 =
        tb.op(Opcode::Add, w, tb.op(Opcode::Mul, tb.op(Opcode::Sin, x), tb.op(Opcode::Sinh, y)));
    tapes.push_back(tb.build({f1, f2}));
  }
  {  // everything else, in a 3-component map over 4 variables
    TapeBuilder tb(4);
    auto x = tb.var(0), y = tb.var(1), z = tb.var(2), w = tb.var(3);
    auto half = tb.constant(0.5);
    auto r =
        tb.op(Opcode::Sqrt, tb.op(Opcode::Add, tb.op(Opcode::Square, x), tb.op(Opcode::Square, y)));
    auto g1 = tb.op(
        Opcode::Add, tb.op(Opcode::Atan2, y, x),
        tb.op(Opcode::Div, tb.op(Opcode::Exp, tb.op(Opcode::Neg, z)), tb.op(Opcode::Add, r, half)));
    auto g2 = tb.op(Opcode::Sub, tb.op(Opcode::Tanh, tb.op(Opcode::Mul, z, w)),
                    tb.op(Opcode::Pow, tb.op(Opcode::Abs, w), half));
    auto g3 =
        tb.op(Opcode::Max, tb.op(Opcode::Min, tb.op(Opcode::Atan, x), tb.op(Opcode::Tan, y)),
              tb.op(Opcode::Add, tb.op(Opcode::Log, tb.op(Opcode::Add, r, half)),
                    tb.op(Opcode::Mul,
                          tb.op(Opcode::Asin, tb.op(Opcode::Mul, half, tb.op(Opcode::Sin, z))),
                          tb.op(Opcode::Acos, tb.op(Opcode::Mul, half, tb.op(Opcode::Cos, w))))));
    auto g4 = tb.op(Opcode::PowInt, tb.op(Opcode::Sub, x, w), -3);
    tapes.push_back(tb.build({g1, g2, g3, g4, x}));
  }
  return tapes;
}

// Random points in [-2, 2]^n, plus a few special values.
inline std::vector<std::vector<double>> random_points(int n, int count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-2, 2);
  std::vector<std::vector<double>> pts(count, std::vector<double>(n));
  for (auto& p : pts)
    for (double& v : p) v = d(rng);
  if (count > 4)
    pts[1].assign(n, 0.0), pts[2].assign(n, std::numeric_limits<double>::quiet_NaN()),
        pts[3].assign(n, 1e300);
  return pts;
}

}  // namespace surf4::testing
