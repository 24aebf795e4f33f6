// Orthonormal tangent frames of F^-1(0) from the Jacobian: Householder QR of N = J^T
// (n x m); the last n - m columns of Q span the tangent space (docs/DESIGN.md §4).
#pragma once

#include <cmath>

#include "core/sample/detail/lane_vector.h"

namespace surf4 {

// jac: m rows of n (row-major, jac[k*n + j]). Writes n - m orthonormal vectors of length n
// into tangents (vector t at tangents[t*n]). Returns false when J is rank deficient (a
// Householder column vanished), leaving the frame meaningless. Branch-free, so a loop of
// calls over a batch of points vectorises.
template <int N, int M>
inline bool tangent_frame(const double* jac, double* tangents) {
  static_assert(M >= 1 && M < N);
  double a[M][N];  // A = J^T, column k = the gradient of F_k
  for (int k = 0; k < M; ++k)
    for (int j = 0; j < N; ++j) a[k][j] = jac[k * N + j];
  double v[M][N];  // Householder vectors: H_k = I - 2 v_k v_k^T maps column k onto e_k
  bool ok = true;
  for (int k = 0; k < M; ++k) {
    double norm2 = 0;
    for (int j = k; j < N; ++j) norm2 += a[k][j] * a[k][j];
    const double norm = std::sqrt(norm2);
    const double alpha = -std::copysign(norm, a[k][k]);
    for (int j = 0; j < N; ++j) v[k][j] = j < k ? 0.0 : a[k][j];
    v[k][k] -= alpha;
    double vnorm2 = 0;
    for (int j = k; j < N; ++j) vnorm2 += v[k][j] * v[k][j];
    ok = ok && norm > 0 && vnorm2 > 0 && std::isfinite(vnorm2);
    const double inv = vnorm2 > 0 ? 1.0 / std::sqrt(vnorm2) : 0.0;
    for (int j = k; j < N; ++j) v[k][j] *= inv;
    for (int c = k + 1; c < M; ++c) {
      double d = 0;
      for (int j = k; j < N; ++j) d += v[k][j] * a[c][j];
      for (int j = k; j < N; ++j) a[c][j] -= 2 * d * v[k][j];
    }
  }
  // Q = H_0 H_1 ... H_{M-1}; tangent t = Q e_{M+t}: apply the reflections in reverse order.
  for (int t = 0; t < N - M; ++t) {
    double q[N] = {};
    q[M + t] = 1.0;
    for (int k = M - 1; k >= 0; --k) {
      double d = 0;
      for (int j = k; j < N; ++j) d += v[k][j] * q[j];
      for (int j = k; j < N; ++j) q[j] -= 2 * d * v[k][j];
    }
    for (int j = 0; j < N; ++j) tangents[t * N + j] = q[j];
  }
  return ok;
}

}  // namespace surf4

namespace surf4 {

// The same frames for `count` points at once in structure-of-arrays layout:
// jac[k*N + j][i] -> tangents[t*N + j][i]; ok[i] = 1.0, or 0.0 where J is rank deficient.
// Written on GCC/Clang vector types, W points per operation, so the factorisation stays in
// registers; the arithmetic per point is exactly tangent_frame's (same operations, same
// order), the lanes only run side by side.
template <int N, int M, int B>
struct TangentFrameBatch {
  // Reads and writes whole vectors: lanes up to count rounded up to W must exist in jac,
  // tangents and ok (their values past count are don't-cares, never NaN traps).
  void run(int count, const double (*jac)[B], double* const* tangents, double* ok) {
    const int padded = (count + lanes::W - 1) / lanes::W * lanes::W;
    const double (*in)[B] = jac;
    double* okv = ok;
    using namespace lanes;
    for (int i0 = 0; i0 < padded; i0 += W) {
      V a[M][N], v[M][N];
      for (int k = 0; k < M; ++k)
        for (int j = 0; j < N; ++j) a[k][j] = load(&in[k * N + j][i0]);
      V good = splat(1.0);
      for (int k = 0; k < M; ++k) {
        // Sums of squares start at their first term: 0 + x*x is x*x, bit for bit (never -0).
        V norm2 = a[k][k] * a[k][k];
        for (int j = k + 1; j < N; ++j) norm2 += a[k][j] * a[k][j];
        const V norm = sqrt(norm2);
        good = select(norm > 0, good, splat(0.0));
        for (int j = 0; j < N; ++j) v[k][j] = j < k ? splat(0.0) : a[k][j];
        v[k][k] += copysign(norm, a[k][k]);  // v = a - alpha e_k, alpha = -sign(a_kk)|a|
        V vn2 = v[k][k] * v[k][k];
        for (int j = k + 1; j < N; ++j) vn2 += v[k][j] * v[k][j];
        good = select((vn2 > 0) & (vn2 <= 1e300), good, splat(0.0));
        const V inv = select(vn2 > 0, 1.0 / sqrt(vn2), splat(0.0));
        for (int j = k; j < N; ++j) v[k][j] *= inv;
        for (int c = k + 1; c < M; ++c) {
          V d = splat(0.0);
          for (int j = k; j < N; ++j) d += v[k][j] * a[c][j];
          for (int j = k; j < N; ++j) a[c][j] -= 2 * d * v[k][j];
        }
      }
      store(&okv[i0], good);
      // Q e_i, i = M + t, with the products by the zeros and the one of e_i left out where
      // that gives the same bits (v is finite wherever the frame is good): before reflection k,
      // q_j = +0 for j <= k, and each such term v_kj * q_j (= ±0) leaves the sum at +0; under
      // the last reflection q = e_i, so its sum is +0 + v_ki.
      for (int t = 0; t < N - M; ++t) {
        const int i = M + t;
        V q[N];
        {
          constexpr int k = M - 1;
          const V d = splat(0.0) + v[k][i];
          for (int j = 0; j < N; ++j) q[j] = splat(j == i ? 1.0 : 0.0);
          for (int j = k; j < N; ++j) q[j] -= 2 * d * v[k][j];
        }
        for (int k = M - 2; k >= 0; --k) {
          V d = splat(0.0);
          for (int j = k + 1; j < N; ++j) d += v[k][j] * q[j];
          for (int j = k; j < N; ++j) q[j] -= 2 * d * v[k][j];
        }
        for (int j = 0; j < N; ++j) store(&tangents[t * N + j][i0], q[j]);
      }
    }
  }
};

}  // namespace surf4
