// A few lanes of doubles as one value (GCC/Clang vector extensions), so per-point code
// written once runs W points side by side in registers: AVX-512 gives 8, AVX2 4.
#pragma once

#include <cmath>

#if defined(__AVX__)
#include <immintrin.h>
#endif

namespace surf4::lanes {

#if defined(__AVX512F__)
inline constexpr int W = 8;
#else
inline constexpr int W = 4;
#endif
typedef double V __attribute__((vector_size(W * sizeof(double))));
typedef long long Mask __attribute__((vector_size(W * sizeof(double))));  // comparisons: 0 or -1

// Unaligned access through an 8-byte-aligned alias of V (plain vector moves).
typedef double VUnaligned __attribute__((vector_size(W * sizeof(double)), aligned(sizeof(double)), may_alias));
inline V load(const double* p) { return *reinterpret_cast<const VUnaligned*>(p); }
inline void store(double* p, V v) { *reinterpret_cast<VUnaligned*>(p) = v; }
// Every lane x, bit for bit: a broadcast, not V{} + x, which turns -0.0 into +0.0.
inline V splat(double x) {
  V v;
  for (int e = 0; e < W; ++e) v[e] = x;
  return v;
}
inline V sqrt(V x) {
  for (int e = 0; e < W; ++e) x[e] = std::sqrt(x[e]);
  return x;
}
inline V select(Mask m, V yes, V no) { return m ? yes : no; }
// m with the sign of s, for m >= 0 (std::copysign lane by lane).
inline V copysign(V m, V s) {
  // A cast between vector types of one size reinterprets the bits (GCC vector extensions).
  // The sign bit as an integer constant: a mask built from the double -0.0 would depend on how
  // that constant reaches the lanes (V{} + -0.0 is +0.0, no sign bit at all).
  constexpr long long kSign = static_cast<long long>(0x8000000000000000ull);
  const Mask bits = ((Mask)s & (Mask{} + kSign)) | (Mask)m;
  return (V)bits;
}
inline V to_double(Mask m) { return select(m, splat(1.0), splat(0.0)); }
// Whether any lane of m is set (lets a loop skip the work no lane needs).
// One test instruction where the target has it (a lane-by-lane OR extracts every lane).
inline bool any(Mask m) {
#if defined(__AVX512F__)
  return _mm512_test_epi64_mask((__m512i)m, (__m512i)m) != 0;
#elif defined(__AVX__)
  return _mm256_movemask_pd((__m256d)m) != 0;
#else
  long long r = 0;
  for (int e = 0; e < W; ++e) r |= m[e];
  return r != 0;
#endif
}

}  // namespace surf4::lanes
