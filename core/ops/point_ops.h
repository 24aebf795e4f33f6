// The scalar semantics of every opcode over double or float, shared by the point and
// gradient evaluators (and usable by tests and callers that need one operation).
#pragma once

#include <cmath>
#include <cstdint>

#include "core/ops/opcode.h"

// glibc's libmvec (linked through libm's AS_NEEDED): AVX2 versions of every transcendental
// function surf4 uses, in glibc 2.35 and later.
#if defined(__x86_64__) && defined(__AVX2__) && defined(__GLIBC__) && defined(__GLIBC_PREREQ)
#if __GLIBC_PREREQ(2, 35)
#define SURF4_HAVE_LIBMVEC 1
#endif
#endif
#ifdef SURF4_HAVE_LIBMVEC
#include <immintrin.h>
extern "C" {
#define SURF4_DECLARE_MVEC(fn)    \
  __m256d _ZGVdN4v_##fn(__m256d); \
  __m256 _ZGVdN8v_##fn##f(__m256);
SURF4_DECLARE_MVEC(sin)
SURF4_DECLARE_MVEC(cos)
SURF4_DECLARE_MVEC(tan)
SURF4_DECLARE_MVEC(exp)
SURF4_DECLARE_MVEC(log)
SURF4_DECLARE_MVEC(sinh)
SURF4_DECLARE_MVEC(cosh)
SURF4_DECLARE_MVEC(tanh)
SURF4_DECLARE_MVEC(asin)
SURF4_DECLARE_MVEC(acos)
SURF4_DECLARE_MVEC(atan)
#undef SURF4_DECLARE_MVEC
__m256d _ZGVdN4vv_atan2(__m256d, __m256d);
__m256 _ZGVdN8vv_atan2f(__m256, __m256);
__m256d _ZGVdN4vv_pow(__m256d, __m256d);
__m256 _ZGVdN8vv_powf(__m256, __m256);
}
#endif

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
  return a < b || a != a;  // NOLINT(misc-redundant-expression): a != a is the NaN test
}
template <typename T>
inline bool max_selects_a(T a, T b) {
  return a > b || a != a;  // NOLINT(misc-redundant-expression): a != a is the NaN test
}
template <typename T>
inline T min(T a, T b) {
  return min_selects_a(a, b) ? a : b;
}
template <typename T>
inline T max(T a, T b) {
  return max_selects_a(a, b) ? a : b;
}

// atan2 with a zero of either sign read as +0 (-0 + 0 = +0): the angle of a point on the
// negative x-axis is pi, never -pi, whatever the sign of its zero, as in the interval
// evaluator (which cannot tell -0 from 0), and atan2(0, -0) = atan2(0, 0) = 0.
template <typename T>
inline T atan2(T y, T x) {
  return std::atan2(y + T(0), x + T(0));
}

// op(a, b) for every operation with operands (Const and Var, which are slots rather than
// clauses, pass a through). Plain IEEE semantics: sqrt(-1) = NaN, 1/0 = inf, log(0) = -inf,
// atan2(0, 0) = 0 as libm gives (and -0 reads as 0 in atan2). Float arguments call the
// float functions.
template <typename T>
inline T value(Opcode op, T a, T b, int32_t imm) {
  switch (op) {
    case Opcode::Const:
    case Opcode::Var:
      return a;
    case Opcode::Neg:
      return -a;
    case Opcode::Add:
      return a + b;
    case Opcode::Sub:
      return a - b;
    case Opcode::Mul:
      return a * b;
    case Opcode::Div:
      return a / b;
    case Opcode::Square:
      return a * a;
    case Opcode::PowInt:
      return powi(a, imm);
    case Opcode::Pow:
      return std::pow(a, b);
    case Opcode::Sqrt:
      return std::sqrt(a);
    case Opcode::Exp:
      return std::exp(a);
    case Opcode::Log:
      return std::log(a);
    case Opcode::Sin:
      return std::sin(a);
    case Opcode::Cos:
      return std::cos(a);
    case Opcode::Tan:
      return std::tan(a);
    case Opcode::Sinh:
      return std::sinh(a);
    case Opcode::Cosh:
      return std::cosh(a);
    case Opcode::Tanh:
      return std::tanh(a);
    case Opcode::Asin:
      return std::asin(a);
    case Opcode::Acos:
      return std::acos(a);
    case Opcode::Atan:
      return std::atan(a);
    case Opcode::Atan2:
      return atan2(a, b);
    case Opcode::Abs:
      return std::fabs(a);
    case Opcode::Min:
      return min(a, b);
    case Opcode::Max:
      return max(a, b);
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
SURF4_LANE_INLINE void map2(int m, const T* __restrict a, const T* __restrict b, T* __restrict c,
                            F f) {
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

// ---- Transcendental functions over lanes, in the two PointMath modes.

#ifdef SURF4_HAVE_LIBMVEC
inline constexpr bool kHaveLibmvec = true;
template <typename T>
struct Vec;
template <>
struct Vec<double> {
  using V = __m256d;
  static constexpr int W = 4;
  static V load(const double* p) { return _mm256_loadu_pd(p); }
  static void store(double* p, V v) { _mm256_storeu_pd(p, v); }
#define SURF4_VEC_FN(fn) \
  static V fn(V x) { return _ZGVdN4v_##fn(x); }
  SURF4_VEC_FN(sin);
  SURF4_VEC_FN(cos);
  SURF4_VEC_FN(tan);
  SURF4_VEC_FN(exp);
  SURF4_VEC_FN(log);
  SURF4_VEC_FN(sinh);
  SURF4_VEC_FN(cosh);
  SURF4_VEC_FN(tanh);
  SURF4_VEC_FN(asin);
  SURF4_VEC_FN(acos);
  SURF4_VEC_FN(atan);
#undef SURF4_VEC_FN
  static V atan2(V y, V x) {  // -0 reads as 0, as point_ops::atan2
    return _ZGVdN4vv_atan2(_mm256_add_pd(y, _mm256_setzero_pd()), _mm256_add_pd(x, _mm256_setzero_pd()));
  }
  static V pow(V x, V y) { return _ZGVdN4vv_pow(x, y); }
};
template <>
struct Vec<float> {
  using V = __m256;
  static constexpr int W = 8;
  static V load(const float* p) { return _mm256_loadu_ps(p); }
  static void store(float* p, V v) { _mm256_storeu_ps(p, v); }
#define SURF4_VEC_FN(fn) \
  static V fn(V x) { return _ZGVdN8v_##fn##f(x); }
  SURF4_VEC_FN(sin);
  SURF4_VEC_FN(cos);
  SURF4_VEC_FN(tan);
  SURF4_VEC_FN(exp);
  SURF4_VEC_FN(log);
  SURF4_VEC_FN(sinh);
  SURF4_VEC_FN(cosh);
  SURF4_VEC_FN(tanh);
  SURF4_VEC_FN(asin);
  SURF4_VEC_FN(acos);
  SURF4_VEC_FN(atan);
#undef SURF4_VEC_FN
  static V atan2(V y, V x) {  // -0 reads as 0, as point_ops::atan2
    return _ZGVdN8vv_atan2f(_mm256_add_ps(y, _mm256_setzero_ps()), _mm256_add_ps(x, _mm256_setzero_ps()));
  }
  static V pow(V x, V y) { return _ZGVdN8vv_powf(x, y); }
};

// c = f(a) (or f(a, b)) a vector at a time. A partial last vector is padded with lane i's
// operand, so that a batch of one point (the single-point evaluators) gives the same bits
// as that point in any batch: libmvec computes every lane independently.
template <typename T, typename F>
SURF4_LANE_INLINE void vmap1(int m, const T* __restrict a, T* __restrict c, F f) {
  using VT = Vec<T>;
  int i = 0;
  for (; i + VT::W <= m; i += VT::W) VT::store(c + i, f(VT::load(a + i)));
  if (i < m) {
    T in[VT::W], out[VT::W];
    for (int k = 0; k < VT::W; ++k) in[k] = a[i + (i + k < m ? k : 0)];
    VT::store(out, f(VT::load(in)));
    for (int k = 0; k < VT::W && i + k < m; ++k) c[i + k] = out[k];
  }
}
template <typename T, typename F>
SURF4_LANE_INLINE void vmap2(int m, const T* __restrict a, const T* __restrict b, T* __restrict c,
                             F f) {
  using VT = Vec<T>;
  int i = 0;
  for (; i + VT::W <= m; i += VT::W) VT::store(c + i, f(VT::load(a + i), VT::load(b + i)));
  if (i < m) {
    T ia[VT::W], ib[VT::W], out[VT::W];
    for (int k = 0; k < VT::W; ++k)
      ia[k] = a[i + (i + k < m ? k : 0)], ib[k] = b[i + (i + k < m ? k : 0)];
    VT::store(out, f(VT::load(ia), VT::load(ib)));
    for (int k = 0; k < VT::W && i + k < m; ++k) c[i + k] = out[k];
  }
}
#define SURF4_LANE_FN1(fn)                                                \
  static SURF4_LANE_INLINE void fn(int m, const T* a, T* c) {             \
    if constexpr (kVector)                                                \
      vmap1(m, a, c, [](typename Vec<T>::V x) { return Vec<T>::fn(x); }); \
    else                                                                  \
      map1(m, a, c, [](T x) { return std::fn(x); });                      \
  }
#define SURF4_LANE_FN2(fn, scalar)                                                        \
  static SURF4_LANE_INLINE void fn(int m, const T* a, const T* b, T* c) {                 \
    if constexpr (kVector)                                                                \
      vmap2(m, a, b, c,                                                                   \
            [](typename Vec<T>::V x, typename Vec<T>::V y) { return Vec<T>::fn(x, y); }); \
    else                                                                                  \
      map2(m, a, b, c, [](T x, T y) { return scalar(x, y); });                            \
  }
#else
inline constexpr bool kHaveLibmvec = false;
#define SURF4_LANE_FN1(fn)                                    \
  static SURF4_LANE_INLINE void fn(int m, const T* a, T* c) { \
    map1(m, a, c, [](T x) { return std::fn(x); });            \
  }
#define SURF4_LANE_FN2(fn, scalar)                                        \
  static SURF4_LANE_INLINE void fn(int m, const T* a, const T* b, T* c) { \
    map2(m, a, b, c, [](T x, T y) { return scalar(x, y); });              \
  }
#endif

// kVector false: std:: functions lane by lane (libm's scalar results, < 1 ulp in glibc).
// kVector true: libmvec, several lanes per call (at most 4 ulp, about ten times faster);
// without libmvec the same as false.
template <typename T, bool kVector>
struct LaneMath {
  SURF4_LANE_FN1(sin)
  SURF4_LANE_FN1(cos)
  SURF4_LANE_FN1(tan)
  SURF4_LANE_FN1(exp)
  SURF4_LANE_FN1(log)
  SURF4_LANE_FN1(sinh)
  SURF4_LANE_FN1(cosh)
  SURF4_LANE_FN1(tanh)
  SURF4_LANE_FN1(asin)
  SURF4_LANE_FN1(acos)
  SURF4_LANE_FN1(atan)
  SURF4_LANE_FN2(atan2, point_ops::atan2)
  SURF4_LANE_FN2(pow, std::pow)
  // s = sin a, c = cos a: one sincos call per lane with libm, two vector calls with libmvec.
  static SURF4_LANE_INLINE void sincos(int m, const T* a, T* s, T* c) {
    if constexpr (kVector && kHaveLibmvec) {
      sin(m, a, s);
      cos(m, a, c);
    } else {
      for (int i = 0; i < m; ++i) point_ops::sincos(a[i], &s[i], &c[i]);
    }
  }
};
#undef SURF4_LANE_FN1
#undef SURF4_LANE_FN2

// LaneMath with the mode chosen at run time, once per instruction: the kernels are then
// compiled once per lane count rather than once per mode as well.
template <typename T>
struct LaneMathSwitch {
  bool vector;
#define SURF4_SWITCH_FN1(fn)                                 \
  SURF4_LANE_INLINE void fn(int m, const T* a, T* c) const { \
    if (vector)                                              \
      LaneMath<T, true>::fn(m, a, c);                        \
    else                                                     \
      LaneMath<T, false>::fn(m, a, c);                       \
  }
#define SURF4_SWITCH_FN2(fn)                                             \
  SURF4_LANE_INLINE void fn(int m, const T* a, const T* b, T* c) const { \
    if (vector)                                                          \
      LaneMath<T, true>::fn(m, a, b, c);                                 \
    else                                                                 \
      LaneMath<T, false>::fn(m, a, b, c);                                \
  }
  SURF4_SWITCH_FN1(sin)
  SURF4_SWITCH_FN1(cos)
  SURF4_SWITCH_FN1(tan)
  SURF4_SWITCH_FN1(exp)
  SURF4_SWITCH_FN1(log)
  SURF4_SWITCH_FN1(sinh)
  SURF4_SWITCH_FN1(cosh)
  SURF4_SWITCH_FN1(tanh)
  SURF4_SWITCH_FN1(asin)
  SURF4_SWITCH_FN1(acos)
  SURF4_SWITCH_FN1(atan)
  SURF4_SWITCH_FN2(atan2)
  SURF4_SWITCH_FN2(pow)
#undef SURF4_SWITCH_FN1
#undef SURF4_SWITCH_FN2
  SURF4_LANE_INLINE void sincos(int m, const T* a, T* s, T* c) const {
    if (vector)
      LaneMath<T, true>::sincos(m, a, s, c);
    else
      LaneMath<T, false>::sincos(m, a, s, c);
  }
};

}  // namespace surf4::point_ops
