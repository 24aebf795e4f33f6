// The scalar semantics of every opcode over double or float, shared by the point and
// gradient evaluators (and usable by tests and callers that need one operation).
#pragma once

#include <cmath>
#include <cstdint>

#include "core/expr/opcode.h"

namespace surf4::point_ops {

// x^n by binary exponentiation, 1/x^|n| for negative n, 1 for n == 0 (even for NaN x, as
// pow does). Products, not std::pow: exact for small n, vectorisable, and the same sequence
// of roundings in every evaluator. Batch code replays this exact sequence over lanes.
template <typename T>
inline T powi(T x, int64_t n) {
  uint64_t k = n < 0 ? uint64_t(0) - uint64_t(n) : uint64_t(n);
  if (k == 0) return T(1);
  T r = T(0), b = x;
  bool have = false;
  for (; k; k >>= 1) {
    if (k & 1) {
      r = have ? r * b : b;
      have = true;
    }
    if (k > 1) b = b * b;
  }
  return n < 0 ? T(1) / r : r;
}

// The derivative rule of abs: sign(x), with sign(0) = 0 and sign(NaN) = 0.
template <typename T>
inline T sign(T x) {
  return x > T(0) ? T(1) : (x < T(0) ? T(-1) : T(0));
}

// min/max propagate NaN from either operand: a point outside the domain of one branch is
// outside the domain of the expression (a NaN b is selected by falling through). On ties
// both select b, which has the same value; its partials are the ones the gradient takes.
template <typename T>
inline bool min_selects_a(T a, T b) {
  return a < b || a != a;
}
template <typename T>
inline bool max_selects_a(T a, T b) {
  return a > b || a != a;
}
template <typename T>
inline T min(T a, T b) {
  return min_selects_a(a, b) ? a : b;
}
template <typename T>
inline T max(T a, T b) {
  return max_selects_a(a, b) ? a : b;
}

// op(a, b) for every operation with operands (Const and Var, which are slots rather than
// clauses, pass a through). Plain IEEE semantics: sqrt(-1) = NaN, 1/0 = inf, log(0) = -inf,
// atan2(0, 0) = 0 as libm gives. Float arguments call the float functions.
template <typename T>
inline T value(Opcode op, T a, T b, int32_t imm) {
  switch (op) {
    case Opcode::Const:
    case Opcode::Var: return a;
    case Opcode::Neg: return -a;
    case Opcode::Add: return a + b;
    case Opcode::Sub: return a - b;
    case Opcode::Mul: return a * b;
    case Opcode::Div: return a / b;
    case Opcode::Square: return a * a;
    case Opcode::PowInt: return powi(a, imm);
    case Opcode::Pow: return std::pow(a, b);
    case Opcode::Sqrt: return std::sqrt(a);
    case Opcode::Exp: return std::exp(a);
    case Opcode::Log: return std::log(a);
    case Opcode::Sin: return std::sin(a);
    case Opcode::Cos: return std::cos(a);
    case Opcode::Tan: return std::tan(a);
    case Opcode::Sinh: return std::sinh(a);
    case Opcode::Cosh: return std::cosh(a);
    case Opcode::Tanh: return std::tanh(a);
    case Opcode::Asin: return std::asin(a);
    case Opcode::Acos: return std::acos(a);
    case Opcode::Atan: return std::atan(a);
    case Opcode::Atan2: return std::atan2(a, b);
    case Opcode::Abs: return std::fabs(a);
    case Opcode::Min: return min(a, b);
    case Opcode::Max: return max(a, b);
  }
  return a;
}

// sin and cos of one argument in one libm call (glibc's sincos gives the same bits as sin
// and cos; the tests check it). Gradients need both, and tapes often hold both.
inline void sincos(double x, double* s, double* c) { ::sincos(x, s, c); }
inline void sincos(float x, float* s, float* c) { ::sincosf(x, s, c); }

// Loops over the lanes of a batch (or over one lane: the single-point evaluators run the
// same code with m = 1 known at compile time, so batched and single results agree bit for
// bit). __restrict: an instruction's result never shares a register with its operands.
#define SURF4_LANE_INLINE inline __attribute__((always_inline))

template <typename T, typename F>
SURF4_LANE_INLINE void map1(int m, const T* __restrict a, T* __restrict c, F f) {
  for (int i = 0; i < m; ++i) c[i] = f(a[i]);
}
template <typename T, typename F>
SURF4_LANE_INLINE void map2(int m, const T* __restrict a, const T* __restrict b, T* __restrict c, F f) {
  for (int i = 0; i < m; ++i) c[i] = f(a[i], b[i]);
}
template <typename T>
SURF4_LANE_INLINE void fill(int m, T v, T* __restrict c) {
  for (int i = 0; i < m; ++i) c[i] = v;
}

// r = a^n on every lane: powi's sequence of products, one pass over the lanes per step.
// tmp: m lanes of scratch.
template <typename T>
SURF4_LANE_INLINE void powi_lanes(int m, const T* __restrict a, int64_t n, T* __restrict r,
                                  T* __restrict tmp) {
  uint64_t k = n < 0 ? uint64_t(0) - uint64_t(n) : uint64_t(n);
  if (k == 0) return fill(m, T(1), r);
  bool have = false, squared = false;  // squared: tmp (not a) holds the current a^(2^i)
  for (; k; k >>= 1) {
    if (k & 1) {
      if (have && squared)
        for (int i = 0; i < m; ++i) r[i] = r[i] * tmp[i];
      else if (have)
        for (int i = 0; i < m; ++i) r[i] = r[i] * a[i];
      else if (squared)
        for (int i = 0; i < m; ++i) r[i] = tmp[i];
      else
        for (int i = 0; i < m; ++i) r[i] = a[i];
      have = true;
    }
    if (k > 1) {
      if (squared)
        for (int i = 0; i < m; ++i) tmp[i] = tmp[i] * tmp[i];
      else
        for (int i = 0; i < m; ++i) tmp[i] = a[i] * a[i];
      squared = true;
    }
  }
  if (n < 0)
    for (int i = 0; i < m; ++i) r[i] = T(1) / r[i];
}

}  // namespace surf4::point_ops
