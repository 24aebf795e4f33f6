// Test support for the interval evaluators: 256-bit MPFR values of every operation at a point
// (with the natural domains), tight MPFI ranges over boxes, forward-mode MPFR derivatives of a
// tape, and the random boxes the soundness tests draw (edges, poles, huge, tiny, points).
#pragma once

#include <mpfi.h>
#include <mpfr.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "core/ops/interval.h"
#include "core/ops/opcode.h"
#include "core/expr/tape.h"

namespace surf4::testing {

inline constexpr mpfr_prec_t kOraclePrec = 256;

// RAII wrappers.
struct Mp {
  mpfr_t v;
  Mp() { mpfr_init2(v, kOraclePrec); }
  explicit Mp(double d) : Mp() { mpfr_set_d(v, d + 0.0, MPFR_RNDN); }
  ~Mp() { mpfr_clear(v); }
  Mp(const Mp& o) : Mp() { mpfr_set(v, o.v, MPFR_RNDN); }
  Mp& operator=(const Mp& o) {
    mpfr_set(v, o.v, MPFR_RNDN);
    return *this;
  }
  operator mpfr_ptr() { return v; }
  operator mpfr_srcptr() const { return v; }
};

struct Mi {
  mpfi_t v;
  Mi() { mpfi_init2(v, kOraclePrec); }
  ~Mi() { mpfi_clear(v); }
  Mi(const Mi&) = delete;
  Mi& operator=(const Mi&) = delete;
  operator mpfi_ptr() { return v; }
};

// Whether the exact value x lies in [iv.lo, iv.hi] (compared exactly).
inline bool encloses(Interval iv, mpfr_srcptr x) {
  if (iv.empty() || mpfr_nan_p(x)) return false;
  return mpfr_cmp_d(x, iv.lo) >= 0 && mpfr_cmp_d(x, iv.hi) <= 0;
}

// Whether iv contains the MPFI interval m.
inline bool encloses(Interval iv, mpfi_srcptr m) {
  Mp l, r;
  mpfi_get_left(l, m);
  mpfi_get_right(r, m);
  if (iv.empty() || mpfr_nan_p(l) || mpfr_nan_p(r)) return false;
  return mpfr_cmp_d(l, iv.lo) >= 0 && mpfr_cmp_d(r, iv.hi) <= 0;
}

inline double mpfi_width(mpfi_srcptr m) {
  Mp w;
  mpfi_diam_abs(w, m);
  return mpfr_get_d(w, MPFR_RNDU);
}

// The exact value of op at a point; false when the point is outside op's natural domain
// (the same domains the interval operations clip to; a negative base of pow is in the domain
// only for an integer exponent, which the caller decides for intervals).
inline bool exact_op(Opcode op, int32_t imm, mpfr_srcptr a, mpfr_srcptr b, mpfr_ptr o) {
  const mpfr_rnd_t r = MPFR_RNDN;
  switch (op) {
    case Opcode::Const:
    case Opcode::Var: mpfr_set(o, a, r); return true;
    case Opcode::Neg: mpfr_neg(o, a, r); return true;
    case Opcode::Add: mpfr_add(o, a, b, r); return true;
    case Opcode::Sub: mpfr_sub(o, a, b, r); return true;
    case Opcode::Mul: mpfr_mul(o, a, b, r); return true;
    case Opcode::Div:
      if (mpfr_zero_p(b)) return false;
      mpfr_div(o, a, b, r);
      return true;
    case Opcode::Square: mpfr_sqr(o, a, r); return true;
    case Opcode::PowInt:
      if (imm < 0 && mpfr_zero_p(a)) return false;
      mpfr_pow_si(o, a, imm, r);
      return true;
    case Opcode::Pow:
      if (mpfr_sgn(a) < 0 && !mpfr_integer_p(b)) return false;
      if (mpfr_zero_p(a) && mpfr_sgn(b) <= 0) return false;
      mpfr_pow(o, a, b, r);
      return true;
    case Opcode::Sqrt:
      if (mpfr_sgn(a) < 0) return false;
      mpfr_sqrt(o, a, r);
      return true;
    case Opcode::Exp: mpfr_exp(o, a, r); return true;
    case Opcode::Log:
      if (mpfr_sgn(a) <= 0) return false;
      mpfr_log(o, a, r);
      return true;
    case Opcode::Sin: mpfr_sin(o, a, r); return true;
    case Opcode::Cos: mpfr_cos(o, a, r); return true;
    case Opcode::Tan: mpfr_tan(o, a, r); return true;  // a double is never a pole
    case Opcode::Sinh: mpfr_sinh(o, a, r); return true;
    case Opcode::Cosh: mpfr_cosh(o, a, r); return true;
    case Opcode::Tanh: mpfr_tanh(o, a, r); return true;
    case Opcode::Asin:
    case Opcode::Acos:
      if (mpfr_cmp_si(a, -1) < 0 || mpfr_cmp_si(a, 1) > 0) return false;
      op == Opcode::Asin ? mpfr_asin(o, a, r) : mpfr_acos(o, a, r);
      return true;
    case Opcode::Atan: mpfr_atan(o, a, r); return true;
    case Opcode::Atan2:
      if (mpfr_zero_p(a) && mpfr_zero_p(b)) return false;
      mpfr_atan2(o, a, b, r);  // zeros are +0 here (Mp normalises): atan2(0, x<0) = pi
      return true;
    case Opcode::Abs: mpfr_abs(o, a, r); return true;
    case Opcode::Min: mpfr_min(o, a, b, r); return true;
    case Opcode::Max: mpfr_max(o, a, b, r); return true;
  }
  return false;
}

// A point-integer exponent: pow's interval operation then means the integer power.
inline bool point_integer(Interval b) {
  return b.lo == b.hi && std::fabs(b.lo) <= 2147483647.0 && b.lo == std::floor(b.lo);
}

inline bool finite_box(Interval a) { return std::isfinite(a.lo) && std::isfinite(a.hi); }

// A tight enclosure of op's range over the natural-domain part of (a, b), when this oracle has
// one (finite boxes; not for division by an interval containing 0, pow on a base reaching 0,
// or atan2 on a box meeting the branch cut or the origin). Sets `empty` for an empty range.
inline bool tight_range(Opcode op, int32_t imm, Interval a, Interval b, mpfi_ptr out, bool& empty) {
  empty = false;
  if (a.empty() || !finite_box(a)) return false;
  const bool binary = arity(op) == 2;
  if (binary && (b.empty() || !finite_box(b))) return false;
  Mi A, B;
  mpfi_interv_d(A, a.lo, a.hi);
  if (binary) mpfi_interv_d(B, b.lo, b.hi);
  auto clip_to = [&](double lo, double hi) {  // a := a intersect [lo, hi]
    if (a.hi < lo || a.lo > hi) return false;
    mpfi_interv_d(A, std::fmax(a.lo, lo), std::fmin(a.hi, hi));
    return true;
  };
  switch (op) {
    case Opcode::Const:
    case Opcode::Var: mpfi_set(out, A); return true;
    case Opcode::Neg: mpfi_neg(out, A); return true;
    case Opcode::Add: mpfi_add(out, A, B); return true;
    case Opcode::Sub: mpfi_sub(out, A, B); return true;
    case Opcode::Mul: mpfi_mul(out, A, B); return true;
    case Opcode::Div:
      if (b.lo <= 0.0 && 0.0 <= b.hi) return false;
      mpfi_div(out, A, B);
      return true;
    case Opcode::Square: mpfi_sqr(out, A); return true;
    case Opcode::PowInt: {
      if (imm < 0 && a.lo <= 0.0 && 0.0 <= a.hi) return false;
      // Monotone between 0 and the endpoints: the hull of the endpoint values, and 0 for an
      // even power of an interval containing 0.
      Mp l, h, lu, hu, zero;
      mpfr_set_d(l, a.lo, MPFR_RNDN);
      mpfr_set_d(h, a.hi, MPFR_RNDN);
      mpfr_pow_si(lu, l, imm, MPFR_RNDD);
      mpfr_pow_si(hu, h, imm, MPFR_RNDD);
      Mp lo, hi;
      mpfr_min(lo, lu, hu, MPFR_RNDD);
      mpfr_pow_si(lu, l, imm, MPFR_RNDU);
      mpfr_pow_si(hu, h, imm, MPFR_RNDU);
      mpfr_max(hi, lu, hu, MPFR_RNDU);
      if (imm > 0 && imm % 2 == 0 && a.lo <= 0.0 && 0.0 <= a.hi) mpfr_set_zero(lo, 1);
      if (imm == 0) {
        mpfr_set_ui(lo, 1, MPFR_RNDN);
        mpfr_set_ui(hi, 1, MPFR_RNDN);
      }
      mpfi_interv_fr(out, lo, hi);
      return true;
    }
    case Opcode::Pow: {
      if (point_integer(b)) return tight_range(Opcode::PowInt, static_cast<int32_t>(b.lo), a, b, out, empty);
      if (a.hi < 0.0) return empty = true;
      if (a.lo <= 0.0) return false;
      Mi L;
      mpfi_log(L, A);
      mpfi_mul(L, L, B);
      mpfi_exp(out, L);
      return true;
    }
    case Opcode::Sqrt:
      if (!clip_to(0.0, std::numeric_limits<double>::infinity())) return empty = true;
      mpfi_sqrt(out, A);
      return true;
    case Opcode::Exp: mpfi_exp(out, A); return true;
    case Opcode::Log:
      if (a.hi <= 0.0) return empty = true;
      if (a.lo <= 0.0) return false;  // the range reaches -inf
      mpfi_log(out, A);
      return true;
    case Opcode::Sin: mpfi_sin(out, A); return true;
    case Opcode::Cos: mpfi_cos(out, A); return true;
    case Opcode::Tan: mpfi_tan(out, A); return true;
    case Opcode::Sinh: mpfi_sinh(out, A); return true;
    case Opcode::Cosh: mpfi_cosh(out, A); return true;
    case Opcode::Tanh: mpfi_tanh(out, A); return true;
    case Opcode::Asin:
      if (!clip_to(-1.0, 1.0)) return empty = true;
      mpfi_asin(out, A);
      return true;
    case Opcode::Acos:
      if (!clip_to(-1.0, 1.0)) return empty = true;
      mpfi_acos(out, A);
      return true;
    case Opcode::Atan: mpfi_atan(out, A); return true;
    case Opcode::Atan2:
      if (!(b.lo > 0.0 || a.lo > 0.0 || a.hi < 0.0)) return false;
      mpfi_atan2(out, A, B);
      return true;
    case Opcode::Abs: mpfi_abs(out, A); return true;
    case Opcode::Min: mpfi_interv_d(out, std::fmin(a.lo, b.lo), std::fmin(a.hi, b.hi)); return true;
    case Opcode::Max: mpfi_interv_d(out, std::fmax(a.lo, b.lo), std::fmax(a.hi, b.hi)); return true;
  }
  return false;
}

// Forward-mode derivatives of a tape at a point in 256-bit arithmetic, with each opcode's
// derivative written out by hand. Constants take the value `constant_pick` chooses from
// their enclosure (0: lo, 1: value, 2: hi). eval tells whether the point is outside F's
// natural domain, inside it, or inside with all derivatives existing (not so for abs at 0,
// min/max at a tie, sqrt at 0, ...).
class MpfrJacobian {
 public:
  enum Status { kOutside, kValueOnly, kSmooth };
  explicit MpfrJacobian(const Tape& t) : t_(t), n_(t.num_vars) {
    val_.resize(t.num_slots());
    der_.resize(size_t(t.num_slots()) * n_);
  }
  Status eval(const double* x, int constant_pick) {
    bool smooth = true;
    for (int v = 0; v < n_; ++v) {
      mpfr_set_d(val_[v], x[v] + 0.0, MPFR_RNDN);
      for (int j = 0; j < n_; ++j) mpfr_set_si(d(v, j), v == j ? 1 : 0, MPFR_RNDN);
    }
    for (size_t k = 0; k < t_.constants.size(); ++k) {
      const TapeConstant& c = t_.constants[k];
      const uint32_t s = t_.first_constant_slot() + static_cast<uint32_t>(k);
      mpfr_set_d(val_[s], constant_pick == 0 ? c.lo : constant_pick == 1 ? c.value : c.hi, MPFR_RNDN);
      for (int j = 0; j < n_; ++j) mpfr_set_zero(d(s, j), 1);
    }
    Mp f, g, t1, t2;
    const mpfr_rnd_t r = MPFR_RNDN;
    for (const Clause& c : t_.clauses) {
      Mp& a = val_[c.a];
      Mp& b = val_[arity(c.op) == 2 ? c.b : c.a];
      if (!exact_op(c.op, c.imm, a, b, val_[c.out])) return kOutside;
      if (!smooth) continue;  // values only from here on
      const Mp& v = val_[c.out];
      // f = d out / d a, g = d out / d b.
      mpfr_set_zero(g, 1);
      switch (c.op) {
        case Opcode::Const:
        case Opcode::Var: mpfr_set_ui(f, 1, r); break;
        case Opcode::Neg: mpfr_set_si(f, -1, r); break;
        case Opcode::Add: mpfr_set_ui(f, 1, r), mpfr_set_ui(g, 1, r); break;
        case Opcode::Sub: mpfr_set_ui(f, 1, r), mpfr_set_si(g, -1, r); break;
        case Opcode::Mul: mpfr_set(f, b, r), mpfr_set(g, a, r); break;
        case Opcode::Div:
          mpfr_ui_div(f, 1, b, r);
          mpfr_div(g, v, b, r);
          mpfr_neg(g, g, r);
          break;
        case Opcode::Square: mpfr_mul_ui(f, a, 2, r); break;
        case Opcode::PowInt:
          if (c.imm == 0) {
            mpfr_set_zero(f, 1);
          } else {
            mpfr_pow_si(f, a, c.imm - 1, r);
            mpfr_mul_si(f, f, c.imm, r);
          }
          break;
        case Opcode::Pow:
          if (mpfr_sgn(a.v) <= 0) { smooth = false; continue; }
          mpfr_sub_ui(t1, b, 1, r);
          mpfr_pow(f, a, t1, r);
          mpfr_mul(f, f, b, r);
          mpfr_log(g, a, r);
          mpfr_mul(g, g, v, r);
          break;
        case Opcode::Sqrt:
          if (mpfr_zero_p(v)) { smooth = false; continue; }
          mpfr_mul_ui(f, v, 2, r);
          mpfr_ui_div(f, 1, f, r);
          break;
        case Opcode::Exp: mpfr_set(f, v, r); break;
        case Opcode::Log: mpfr_ui_div(f, 1, a, r); break;
        case Opcode::Sin: mpfr_cos(f, a, r); break;
        case Opcode::Cos: mpfr_sin(f, a, r), mpfr_neg(f, f, r); break;
        case Opcode::Tan: mpfr_sqr(f, v, r), mpfr_add_ui(f, f, 1, r); break;
        case Opcode::Sinh: mpfr_cosh(f, a, r); break;
        case Opcode::Cosh: mpfr_sinh(f, a, r); break;
        case Opcode::Tanh: mpfr_sqr(f, v, r), mpfr_ui_sub(f, 1, f, r); break;
        case Opcode::Asin:
        case Opcode::Acos:
          mpfr_sqr(t1, a, r);
          mpfr_ui_sub(t1, 1, t1, r);
          if (mpfr_sgn(t1.v) <= 0) { smooth = false; continue; }
          mpfr_rec_sqrt(f, t1, r);
          if (c.op == Opcode::Acos) mpfr_neg(f, f, r);
          break;
        case Opcode::Atan: mpfr_sqr(t1, a, r), mpfr_add_ui(t1, t1, 1, r), mpfr_ui_div(f, 1, t1, r); break;
        case Opcode::Atan2:  // y = a, x = b
          mpfr_sqr(t1, a, r);
          mpfr_sqr(t2, b, r);
          mpfr_add(t1, t1, t2, r);
          mpfr_div(f, b, t1, r);
          mpfr_div(g, a, t1, r);
          mpfr_neg(g, g, r);
          break;
        case Opcode::Abs:
          if (mpfr_zero_p(a)) { smooth = false; continue; }
          mpfr_set_si(f, mpfr_sgn(a.v), r);
          break;
        case Opcode::Min:
        case Opcode::Max: {
          const int cmp = mpfr_cmp(a, b);
          if (cmp == 0) { smooth = false; continue; }
          const bool pick_a = c.op == Opcode::Min ? cmp < 0 : cmp > 0;
          mpfr_set_ui(pick_a ? f : g, 1, r);
          mpfr_set_zero(pick_a ? g : f, 1);
          break;
        }
      }
      const bool binary = arity(c.op) == 2;
      for (int j = 0; j < n_; ++j) {
        mpfr_mul(t1, f, d(c.a, j), r);
        if (binary) {
          mpfr_mul(t2, g, d(c.b, j), r);
          mpfr_add(t1, t1, t2, r);
        }
        mpfr_set(d(c.out, j), t1, r);
      }
    }
    return smooth ? kSmooth : kValueOnly;
  }
  mpfr_srcptr value(int k) const { return val_[t_.outputs[k]]; }
  mpfr_srcptr partial(int k, int j) const { return der_[size_t(t_.outputs[k]) * n_ + j]; }

 private:
  Mp& d(uint32_t s, int j) { return der_[size_t(s) * n_ + j]; }
  const Tape& t_;
  int n_;
  std::vector<Mp> val_, der_;
};

// ---- random boxes ----

class BoxGen {
 public:
  explicit BoxGen(uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  double sign() { return pick(2) ? 1.0 : -1.0; }

  // A box [c - w1, c + w2] around c with widths from tiny to wide; now and then a point.
  Interval around(double c, double scale) {
    if (pick(8) == 0) return {c, c};
    const double w1 = pick(6) == 0 ? 0.0 : scale * log_uniform(1e-14, 1.0);
    const double w2 = pick(6) == 0 ? 0.0 : scale * log_uniform(1e-14, 1.0);
    return {c - w1, c + w2};
  }

  // The mix every operation is tested on: moderate boxes, boxes straddling 0, edges of the
  // sqrt/log (0) and asin/acos (+-1) domains, poles of tan and extrema of sin/cos (k pi/2),
  // huge (1e300) and tiny (1e-300, subnormal) magnitudes, infinite bounds, points.
  Interval any() {
    switch (pick(12)) {
      case 0:
      case 1: return around(uniform(-10, 10), 10.0);
      case 2: return {-log_uniform(1e-12, 10), log_uniform(1e-12, 10)};
      case 3: return around(0.0, log_uniform(1e-300, 1.0));
      case 4: return around(sign(), log_uniform(1e-16, 1.0));
      case 5: return around((pick(41) - 20) * (std::numbers::pi / 2), log_uniform(1e-16, 2.0));
      case 6: return around(sign() * log_uniform(1e250, 1e308), 1e300);
      case 7: return around(sign() * log_uniform(1e-320, 1e-290), 1e-300);
      case 8: {
        const double c = uniform(-4, 4);
        return pick(2) ? Interval(-std::numeric_limits<double>::infinity(), c)
                       : Interval(c, std::numeric_limits<double>::infinity());
      }
      case 9: return around(uniform(-1e6, 1e6), 1e3);
      case 10: return around(std::round(uniform(-6, 6)), 0.5);  // integers: powers, pow
      default: return around(uniform(-3, 3), log_uniform(1e-6, 3.0));
    }
  }

  // Finite sample points of a: its finite endpoints and random interior points.
  std::vector<double> samples(Interval a, int interior) {
    std::vector<double> s;
    if (a.empty()) return s;
    if (std::isfinite(a.lo)) s.push_back(a.lo);
    if (std::isfinite(a.hi)) s.push_back(a.hi);
    const double lo = std::fmax(a.lo, -1e308), hi = std::fmin(a.hi, 1e308);
    for (int i = 0; i < interior && lo < hi; ++i) {
      double x = pick(2) ? lo + (hi - lo) * uniform(0, 1) : lo / 2 + hi / 2 + (hi / 2 - lo / 2) * uniform(-1, 1);
      if (std::isfinite(x) && x >= a.lo && x <= a.hi) s.push_back(x);
    }
    if (a.lo <= 0.0 && 0.0 <= a.hi) s.push_back(0.0);
    return s;
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace surf4::testing
