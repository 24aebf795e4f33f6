// The projectors, specialised on (n, m) so the small linear algebra unrolls and the lane
// loops vectorise. Converged lanes leave the batch; the rest are compacted and iterated.
#include "core/sample/projector.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/eval/gradient_evaluator.h"
#include "core/eval/point_evaluator.h"
#include "core/sample/tangent_frame.h"

namespace surf4 {
namespace {

// Solves the m x m symmetric positive (semi)definite system A y = f in place (Gaussian
// elimination without pivoting is safe for SPD; a vanishing pivot returns false).
template <int M>
bool solve_spd(double (&a)[M][M], double (&f)[M]) {
  for (int k = 0; k < M; ++k) {
    if (!(std::fabs(a[k][k]) > 0)) return false;
    for (int r = k + 1; r < M; ++r) {
      double l = a[r][k] / a[k][k];
      for (int c = k; c < M; ++c) a[r][c] -= l * a[k][c];
      f[r] -= l * f[k];
    }
  }
  for (int k = M - 1; k >= 0; --k) {
    double s = f[k];
    for (int c = k + 1; c < M; ++c) s -= a[k][c] * f[c];
    f[k] = s / a[k][k];
  }
  return true;
}

template <int N, int M>
class ProjectorNM final : public Projector {
 public:
  ProjectorNM(const Tape& F, const ProjectorConfig& cfg) : grad_(F), point_(F), cfg_(cfg) {}

  void project(int count, double* const* x, double* const* tangents, uint8_t* ok,
               ProjectionStats& stats) override {
    if (count > kMaxBatch) throw std::invalid_argument("Projector::project: batch too large");
    // Active lanes are compacted to the front of xa; lane_[a] is the caller's index.
    int active = count;
    for (int i = 0; i < count; ++i) {
      lane_[i] = i;
      ok[i] = 0;
      for (int j = 0; j < N; ++j) xa_[j][i] = x0_[j][i] = x[j][i];
    }
    stats.attempted += static_cast<uint64_t>(count);
    const double tol2 = cfg_.tolerance * cfg_.tolerance;
    const double maxd2 = cfg_.max_distance > 0 ? cfg_.max_distance * cfg_.max_distance : INFINITY;

    for (int step = 0; step <= cfg_.max_steps && active > 0; ++step) {
      evaluate(active);
      int kept = 0;
      for (int a = 0; a < active; ++a) {
        double f2 = 0;
        for (int k = 0; k < M; ++k) f2 += val_[k][a] * val_[k][a];
        const int i = lane_[a];
        if (f2 < tol2 || (step > 0 && stalled_[a])) {
          if (finish(a, i, x, tangents)) {
            ok[i] = 1;
            stats.converged++;
            stats.steps += static_cast<uint64_t>(step);
          }
          continue;
        }
        if (step == cfg_.max_steps || !std::isfinite(f2)) continue;  // did not converge
        double dx[N];
        if (!step_direction(a, f2, dx)) continue;
        double d2 = 0, move2 = 0, scale2 = 0;
        double xn[N];
        for (int j = 0; j < N; ++j) {
          xn[j] = xa_[j][a] - dx[j];
          double off = xn[j] - x0_[j][a];
          d2 += off * off;
          move2 += dx[j] * dx[j];
          scale2 += xn[j] * xn[j];
        }
        if (!(d2 <= maxd2)) continue;  // wandered off (or NaN)
        // A step at the rounding level of x means F cannot get smaller in double: accept the
        // point at the next evaluation if F is then small relative to its own scale.
        const bool stalled = move2 <= 1e-28 * (1.0 + scale2);
        for (int j = 0; j < N; ++j) {
          xa_[j][kept] = xn[j];
          x0_[j][kept] = x0_[j][a];
        }
        stalled_[kept] = stalled && f2 < 1e6 * tol2;
        lane_[kept++] = i;
      }
      active = kept;
    }
  }

 private:
  static constexpr int B = kMaxBatch;

  void evaluate(int active) {
    const double* xp[N];
    double* vp[M];
    double* jp[M * N];
    for (int j = 0; j < N; ++j) xp[j] = xa_[j];
    for (int k = 0; k < M; ++k) vp[k] = val_[k];
    for (int e = 0; e < M * N; ++e) jp[e] = jac_[e];
    grad_.eval(active, xp, vp, jp);
  }

  // The step to subtract from x at lane a.
  bool step_direction(int a, double f2, double (&dx)[N]) {
    if (cfg_.kind == ProjectorKind::Newton) {
      // Minimum-norm Gauss-Newton: dx = J^T (J J^T)^-1 F.
      double A[M][M], y[M];
      for (int k = 0; k < M; ++k) {
        y[k] = val_[k][a];
        for (int l = 0; l <= k; ++l) {
          double s = 0;
          for (int j = 0; j < N; ++j) s += jac_[k * N + j][a] * jac_[l * N + j][a];
          A[k][l] = A[l][k] = s;
        }
      }
      if (!solve_spd<M>(A, y)) return false;
      for (int j = 0; j < N; ++j) {
        double s = 0;
        for (int k = 0; k < M; ++k) s += jac_[k * N + j][a] * y[k];
        dx[j] = s;
      }
      return true;
    }
    // Paper, eq. 1: f = ||F||, grad f = J^T F / f; x_new = x - δ^i f grad f / ||grad f||^2
    // = x - δ^i f^2 g / ||g||^2 with g = J^T F; i the least integer >= 0 such that
    // f^2(x_new) <= f^2(x) (1 - 2 σ δ^i).
    double g[N], g2 = 0;
    for (int j = 0; j < N; ++j) {
      double s = 0;
      for (int k = 0; k < M; ++k) s += jac_[k * N + j][a] * val_[k][a];
      g[j] = s;
      g2 += s * s;
    }
    if (!(g2 > 0)) return false;
    double t = f2 / g2;  // δ^0
    for (int i = 0; i < 40; ++i, t *= cfg_.delta) {
      double xn[N], fn[M];
      for (int j = 0; j < N; ++j) xn[j] = xa_[j][a] - t * g[j];
      point_.eval(xn, fn);
      double fn2 = 0;
      for (int k = 0; k < M; ++k) fn2 += fn[k] * fn[k];
      if (fn2 <= f2 * (1 - 2 * cfg_.sigma * std::pow(cfg_.delta, i))) {
        for (int j = 0; j < N; ++j) dx[j] = t * g[j];
        return true;
      }
    }
    return false;
  }

  // Converged lane a (caller index i): write x and the tangent frame from J at x.
  bool finish(int a, int i, double* const* x, double* const* tangents) {
    double J[M * N], T[(N - M) * N];
    for (int e = 0; e < M * N; ++e) J[e] = jac_[e][a];
    if (!tangent_frame<N, M>(J, T)) return false;
    for (int j = 0; j < N; ++j) x[j][i] = xa_[j][a];
    for (int e = 0; e < (N - M) * N; ++e) tangents[e][i] = T[e];
    return true;
  }

  BatchGradientEvaluator<double> grad_;
  PointEvaluator<double> point_;
  ProjectorConfig cfg_;
  int lane_[B];
  bool stalled_[B];
  double xa_[N][B], x0_[N][B];
  double val_[M][B];
  double jac_[M * N][B];
};

template <int N, int M>
std::unique_ptr<Projector> make(const Tape& F, const ProjectorConfig& cfg) {
  if constexpr (M >= 1 && M < N) return std::make_unique<ProjectorNM<N, M>>(F, cfg);
  return nullptr;
}

template <int N>
std::unique_ptr<Projector> make_n(const Tape& F, const ProjectorConfig& cfg, int m) {
  switch (m) {
    case 1: return make<N, 1>(F, cfg);
    case 2: return make<N, 2>(F, cfg);
    case 3: return make<N, 3>(F, cfg);
    case 4: return make<N, 4>(F, cfg);
    case 5: return make<N, 5>(F, cfg);
    default: return nullptr;
  }
}

}  // namespace

std::unique_ptr<Projector> Projector::create(const Tape& F, const ProjectorConfig& cfg) {
  const int n = F.num_vars, m = F.num_outputs();
  std::unique_ptr<Projector> p;
  switch (n) {
    case 2: p = make_n<2>(F, cfg, m); break;
    case 3: p = make_n<3>(F, cfg, m); break;
    case 4: p = make_n<4>(F, cfg, m); break;
    case 5: p = make_n<5>(F, cfg, m); break;
    case 6: p = make_n<6>(F, cfg, m); break;
    default: break;
  }
  if (!p) throw std::invalid_argument("Projector: need 1 <= m < n <= 6");
  return p;
}

}  // namespace surf4
