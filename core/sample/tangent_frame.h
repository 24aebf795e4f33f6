// Orthonormal tangent frames of F^-1(0) from the Jacobian: Householder QR of N = J^T
// (n x m); the last n - m columns of Q span the tangent space (SPEC §4).
#pragma once

#include <cmath>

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

// The same frames for `count` points at once in structure-of-arrays layout, every
// statement a loop over the points so the compiler vectorises across them:
// jac[k*N + j][i] -> tangents[t*N + j][i]; ok[i] = 1.0, or 0.0 where J is rank deficient.
template <int N, int M, int B>
struct TangentFrameBatch {
  double a[M][N][B];
  double v[M][N][B];
  double s0[B], s1[B];

  void run(int count, const double (*jac)[B], double (*tangents)[B], double* ok) {
    for (int i = 0; i < count; ++i) ok[i] = 1.0;
    for (int k = 0; k < M; ++k)
      for (int j = 0; j < N; ++j)
        for (int i = 0; i < count; ++i) a[k][j][i] = jac[k * N + j][i];
    for (int k = 0; k < M; ++k) {
      for (int i = 0; i < count; ++i) s0[i] = 0;
      for (int j = k; j < N; ++j)
        for (int i = 0; i < count; ++i) s0[i] += a[k][j][i] * a[k][j][i];
      for (int j = 0; j < N; ++j)
        for (int i = 0; i < count; ++i) v[k][j][i] = j < k ? 0.0 : a[k][j][i];
      for (int i = 0; i < count; ++i) {
        const double norm = std::sqrt(s0[i]);
        ok[i] = norm > 0 ? ok[i] : 0.0;
        v[k][k][i] += std::copysign(norm, a[k][k][i]);  // v = a - alpha e_k, alpha = -sign(a_kk)|a|
      }
      for (int i = 0; i < count; ++i) s1[i] = 0;
      for (int j = k; j < N; ++j)
        for (int i = 0; i < count; ++i) s1[i] += v[k][j][i] * v[k][j][i];
      for (int i = 0; i < count; ++i) {
        ok[i] = s1[i] > 0 && s1[i] <= 1e300 ? ok[i] : 0.0;
        s1[i] = s1[i] > 0 ? 1.0 / std::sqrt(s1[i]) : 0.0;
      }
      for (int j = k; j < N; ++j)
        for (int i = 0; i < count; ++i) v[k][j][i] *= s1[i];
      for (int c = k + 1; c < M; ++c) {
        for (int i = 0; i < count; ++i) s0[i] = 0;
        for (int j = k; j < N; ++j)
          for (int i = 0; i < count; ++i) s0[i] += v[k][j][i] * a[c][j][i];
        for (int j = k; j < N; ++j)
          for (int i = 0; i < count; ++i) a[c][j][i] -= 2 * s0[i] * v[k][j][i];
      }
    }
    for (int t = 0; t < N - M; ++t) {
      double (*q)[B] = tangents + t * N;
      for (int j = 0; j < N; ++j)
        for (int i = 0; i < count; ++i) q[j][i] = j == M + t ? 1.0 : 0.0;
      for (int k = M - 1; k >= 0; --k) {
        for (int i = 0; i < count; ++i) s0[i] = 0;
        for (int j = k; j < N; ++j)
          for (int i = 0; i < count; ++i) s0[i] += v[k][j][i] * q[j][i];
        for (int j = k; j < N; ++j)
          for (int i = 0; i < count; ++i) q[j][i] -= 2 * s0[i] * v[k][j][i];
      }
    }
  }
};

}  // namespace surf4
