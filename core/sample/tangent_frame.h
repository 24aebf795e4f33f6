// Orthonormal tangent frames of F^-1(0) from the Jacobian: Householder QR of N = J^T
// (n x m); the last n - m columns of Q span the tangent space (SPEC §4).
#pragma once

#include <cmath>

namespace surf4 {

// jac: m rows of n (row-major, jac[k*n + j]). Writes n - m orthonormal vectors of length n
// into tangents (vector t at tangents[t*n]). Returns false when J is rank deficient (a
// Householder column vanished), leaving the frame undefined.
template <int N, int M>
inline bool tangent_frame(const double* jac, double* tangents) {
  static_assert(M >= 1 && M < N);
  // A = J^T, column k = gradient of F_k. Householder vectors v_k reflect column k onto e_k.
  double a[M][N];
  for (int k = 0; k < M; ++k)
    for (int j = 0; j < N; ++j) a[k][j] = jac[k * N + j];
  double v[M][N];
  for (int k = 0; k < M; ++k) {
    double norm2 = 0;
    for (int j = k; j < N; ++j) norm2 += a[k][j] * a[k][j];
    double norm = std::sqrt(norm2);
    if (!(norm > 0) || !std::isfinite(norm)) return false;
    double alpha = a[k][k] >= 0 ? -norm : norm;
    for (int j = 0; j < N; ++j) v[k][j] = j < k ? 0.0 : a[k][j];
    v[k][k] -= alpha;
    double vnorm2 = 0;
    for (int j = k; j < N; ++j) vnorm2 += v[k][j] * v[k][j];
    if (!(vnorm2 > 0)) return false;
    double inv = 1.0 / std::sqrt(vnorm2);
    for (int j = k; j < N; ++j) v[k][j] *= inv;
    // Apply H_k = I - 2 v v^T to the remaining columns.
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
  return true;
}

}  // namespace surf4
