// The projectors, specialised on (n, m) so the small linear algebra unrolls and the lane
// loops vectorise. Converged lanes leave the batch; the rest are compacted and iterated.
#include "core/sample/detail/projector.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/eval/gradient_evaluator.h"
#include "core/eval/point_evaluator.h"
#include "core/sample/detail/lane_vector.h"
#include "core/sample/detail/tangent_frame.h"

namespace surf4 {
namespace {

template <int N, int M>
class ProjectorNM final : public Projector {
 public:
  // The hot evaluator uses glibc's vector math (<= 4 ulp, bench/RESULTS.md): exp/sin/cos
  // lane by lane through libm cost 4-11 ns a call, which dominated presets e, f and cos.
  // The paper projector's line search evaluates F with the same maths, so that f^2 at the
  // trial point and at the current point (from grad_) are comparable to the last bit.
  ProjectorNM(const Tape& F, const ProjectorConfig& cfg)
      : grad_(F, PointMath::Vector), point_(F, PointMath::Vector), cfg_(cfg), max_steps_(cfg.steps_for_kind()) {
    // Lanes past a batch's count are computed as whole vectors and ignored; give them
    // defined values once.
    for (auto& row : jac_)
      for (double& v : row) v = 1.0;
  }

  // Lanes iterate in lockstep with masks instead of branches: each step is one batched
  // F + J evaluation and a few loops over all lanes that the compiler vectorises. A lane is
  // frozen once it converges or fails; the loop ends when
  // every lane is frozen. Frames are computed once, for all lanes, at the end.
  void project(int count, double* const* x, double* const* tangents, uint8_t* ok,
               ProjectionStats& stats) override {
    if (count > kMaxBatch) throw std::invalid_argument("Projector::project: batch too large");
    const int n = count;
    // The points move in the caller's arrays; x0_ keeps where they started.
    for (int j = 0; j < N; ++j) xa_[j] = x[j];
    for (int j = 0; j < N; ++j)
      for (int a = 0; a < n; ++a) x0_[j][a] = x[j][a];
    for (int a = 0; a < n; ++a) done_[a] = conv_[a] = stalled_[a] = 0.0, steps_[a] = 0.0;
    stats.attempted += static_cast<uint64_t>(count);
    const double tol2 = cfg_.tolerance * cfg_.tolerance;
    const double maxd2 = cfg_.max_distance > 0 ? cfg_.max_distance * cfg_.max_distance : INFINITY;

    if (cfg_.kind == ProjectorKind::Newton) newton_iterations(n, tol2, maxd2);
    else paper_iterations(n, tol2, maxd2);
    // jac_ holds each converged lane's Jacobian at its final position: the frame's J (the
    // paper projector evaluates every lane at every step; newton keeps J as a lane converges).
    frames_.run(n, jac_, tangents, frame_ok_);
    // Local sums: ok is a byte pointer, which may alias stats, so accumulate in registers.
    double converged = 0, steps = 0;
    for (int a = 0; a < n; ++a) {
      const double good = conv_[a] != 0.0 && frame_ok_[a] != 0.0 ? 1.0 : 0.0;
      converged += good;
      steps += good * steps_[a];
      ok[a] = good != 0.0;
    }
    stats.converged += static_cast<uint64_t>(converged);
    stats.steps += static_cast<uint64_t>(steps);
  }

 private:
  static constexpr int B = kMaxBatch;

  // The masked iteration for `paper`: lane by lane (it is kept for comparison, not speed).
  void paper_iterations(int n, double tol2, double maxd2) {
    for (int step = 0; step <= max_steps_; ++step) {
      evaluate(n);
      residuals(n);
      const double stepd = step;
      for (int a = 0; a < n; ++a) {
        const double now = done_[a] == 0.0 && (f2_[a] < tol2 || stalled_[a] != 0.0) ? 1.0 : 0.0;
        conv_[a] = std::max(conv_[a], now);
        steps_[a] = now != 0.0 ? stepd : steps_[a];
        done_[a] = std::max(done_[a], now);
        if (done_[a] == 0.0 && (step == max_steps_ || !(f2_[a] <= 1e300))) done_[a] = 1.0;
      }
      int remaining = 0;
      for (int a = 0; a < n; ++a) remaining += done_[a] == 0.0;
      if (remaining == 0) break;
      paper_steps(n, tol2);
      for (int a = 0; a < n; ++a) {
        if (done_[a] == 0.0 && !(good_[a] != 0.0 && d2_[a] <= maxd2)) done_[a] = 1.0;
        double jac2 = 0;
        for (int e = 0; e < M * N; ++e) jac2 += jac_[e][a] * jac_[e][a];
        stalled_[a] = move2_[a] <= 1e-28 * (1.0 + scale2_[a]) && f2_[a] < stall_limit(tol2, scale2_[a], jac2) ? 1.0 : 0.0;
        if (done_[a] == 0.0)
          for (int j = 0; j < N; ++j) xa_[j][a] = xn_[j][a];
      }
    }
  }

  // The largest ||F||^2 a stalled point may keep: 1000 tolerances, or, far from the origin,
  // F's rounding level there: |F| <= 2^-44 |x| ||J|| (the terms of F at x are of the size
  // |x| ||J||, and evaluating them rounds at a few ulps of that). Near the origin the second
  // term is below 1e-24 and changes nothing; on a domain of side 1e10 it is what lets a
  // point converge at all (there F's terms are ~1e20, rounded at ~1e4).
  template <class T>
  static T stall_limit(T tol2, T scale2, T jac2) {
    constexpr double kRel2 = 0x1p-88;  // (2^-44)^2
    return 1e6 * tol2 + kRel2 * scale2 * jac2;
  }

  // Minimum-norm Gauss-Newton, x_new = x - J^T (J J^T)^-1 F, in one fused pass per step over
  // vectors of lanes: convergence and failure masks, the saved Jacobian, the normal
  // equations (Gaussian elimination without pivoting: J J^T is symmetric positive
  // semidefinite, a vanishing pivot fails the lane), the step and the distance checks.
  void newton_iterations(int n, double tol2, double maxd2) {
    using namespace lanes;
    // Whole vectors: pad with copies of the last lane, frozen from the start.
    const int padded = std::min(kMaxBatch, (n + W - 1) / W * W);
    for (int a = n; a < padded; ++a) {
      for (int j = 0; j < N; ++j) xa_[j][a] = x0_[j][a] = xa_[j][n - 1];
      done_[a] = 1.0, conv_[a] = stalled_[a] = steps_[a] = 0.0;
    }
    const V tol = splat(tol2), maxd = splat(maxd2), zero = splat(0.0), one = splat(1.0);
    // The batch is iterated one evaluator chunk at a time: F and J are read from the
    // evaluator's own registers while they are in L1, and a chunk whose lanes are all frozen
    // is neither evaluated nor visited again.
    constexpr int C = decltype(grad_)::kChunk;
    bool chunk_live[(B + C - 1) / C];
    for (int c0 = 0; c0 < padded; c0 += C) chunk_live[c0 / C] = c0 < n;
    for (int step = 0; step <= max_steps_; ++step) {
      const V stepd = splat(step), last = splat(step == max_steps_ ? 1.0 : 0.0);
      bool any_left = false;
      for (int c0 = 0; c0 < padded; c0 += C) {
        if (!chunk_live[c0 / C]) continue;
        const int cn = std::min(C, padded - c0);
        const double* xp[N];
        const double* fp[M];
        const double* jp[M * N];
        for (int j = 0; j < N; ++j) xp[j] = xa_[j] + c0;
        grad_.eval_chunk(cn, xp, fp, jp);
        Mask left = (zero != zero);  // NOLINT(misc-redundant-expression): an all-false lane mask
        for (int a0 = c0; a0 < c0 + cn; a0 += W) {
          const int i0 = a0 - c0;
          V done = load(&done_[a0]);
          // A vector whose lanes are all frozen has nothing to do (padding, or lanes that
          // converged together); its state stays as it is.
          if (!any(done == 0.0)) continue;
          V f[M], J[M * N], x[N];
          for (int k = 0; k < M; ++k) f[k] = load(fp[k] + i0);
          for (int e = 0; e < M * N; ++e) J[e] = load(jp[e] + i0);
          for (int j = 0; j < N; ++j) x[j] = load(&xa_[j][a0]);
          const V stalled = load(&stalled_[a0]);
          // Sums of squares start at their first term (0 + x*x is x*x, bit for bit).
          V f2 = f[0] * f[0];
          for (int k = 1; k < M; ++k) f2 += f[k] * f[k];
          // Converged now: freeze, and keep this J, the one at the final position, for the frame.
          const Mask now = (done == 0.0) & ((f2 < tol) | (stalled != 0.0));
          if (any(now)) {
            store(&conv_[a0], select(now, one, load(&conv_[a0])));
            store(&steps_[a0], select(now, stepd, load(&steps_[a0])));
            for (int e = 0; e < M * N; ++e) store(&jac_[e][a0], select(now, J[e], load(&jac_[e][a0])));
            done = select(now, one, done);
          }
          done = select((done == 0.0) & ((last != 0.0) | !(f2 <= 1e300)), one, done);
          const Mask live = done == 0.0;
          if (!any(live)) {
            store(&done_[a0], done);
            continue;
          }
          // The normal equations A y = F, A = J J^T (lower triangle).
          V A[M][M], y[M];
          for (int k = 0; k < M; ++k) {
            y[k] = f[k];
            for (int l = 0; l <= k; ++l) {
              V acc = zero;
              for (int j = 0; j < N; ++j) acc += J[k * N + j] * J[l * N + j];
              A[k][l] = acc;
            }
          }
          Mask good = (zero == zero);  // NOLINT(misc-redundant-expression): an all-true lane mask
          V inv[M];
          for (int k = 0; k < M; ++k) {
            good &= A[k][k] > 0;
            inv[k] = select(A[k][k] > 0, 1.0 / A[k][k], zero);
            for (int r = k + 1; r < M; ++r) {
              const V l = A[r][k] * inv[k];
              for (int c = r; c < M; ++c) A[c][r] -= l * A[c][k];
              y[r] -= l * y[k];
            }
          }
          for (int k = M - 1; k >= 0; --k) {
            for (int c = k + 1; c < M; ++c) y[k] -= A[c][k] * y[c];
            y[k] *= inv[k];
          }
          V d2 = zero, move2 = zero, scale2 = zero;
          for (int j = 0; j < N; ++j) {
            V dx = zero;
            for (int k = 0; k < M; ++k) dx += J[k * N + j] * y[k];
            const V xn = x[j] - dx;
            const V off = xn - load(&x0_[j][a0]);
            d2 = j ? d2 + off * off : off * off;
            move2 = j ? move2 + dx * dx : dx * dx;
            scale2 = j ? scale2 + xn * xn : xn * xn;
            x[j] = xn;
          }
          done = select(live & !(good & (d2 <= maxd)), one, done);
          // A step at the rounding level of x cannot make F smaller in double: accept the
          // point at the next evaluation if F is then small for its own scale. Such steps are
          // rare (never near the origin), so the test on F waits until some lane takes one.
          const Mask tiny = move2 <= 1e-28 * (1.0 + scale2);
          V stall = zero;
          if (any(tiny)) {
            V jac2 = J[0] * J[0];
            for (int e = 1; e < M * N; ++e) jac2 += J[e] * J[e];
            stall = to_double(tiny & (f2 < stall_limit(tol, scale2, jac2)));
          }
          store(&stalled_[a0], stall);
          for (int j = 0; j < N; ++j) store(&xa_[j][a0], select(done != 0.0, load(&xa_[j][a0]), x[j]));
          store(&done_[a0], done);
          left |= done == 0.0;
        }
        chunk_live[c0 / C] = any(left);
        any_left |= chunk_live[c0 / C];
      }
      if (!any_left) break;
    }
  }

  void evaluate(int active) {
    const double* xp[N];
    double* vp[M];
    double* jp[M * N];
    for (int j = 0; j < N; ++j) xp[j] = xa_[j];
    for (int k = 0; k < M; ++k) vp[k] = val_[k];
    for (int e = 0; e < M * N; ++e) jp[e] = jac_[e];
    grad_.eval(active, xp, vp, jp);
  }

  void residuals(int active) {
    for (int a = 0; a < active; ++a) f2_[a] = 0;
    for (int k = 0; k < M; ++k)
      for (int a = 0; a < active; ++a) f2_[a] += val_[k][a] * val_[k][a];
  }

  // The paper's eq. 1 with its step-size rule, lane by lane (kept for comparison, not speed):
  // f = ||F||, g = J^T F; x_new = x - δ^i f^2 g / ||g||^2 with i the least integer >= 0 such
  // that f^2(x_new) <= f^2(x) (1 - 2 σ δ^i).
  void paper_steps(int active, double tol2) {
    for (int a = 0; a < active; ++a) {
      good_[a] = 0.0;
      d2_[a] = move2_[a] = scale2_[a] = 0;
      for (int j = 0; j < N; ++j) xn_[j][a] = xa_[j][a];
      const double f2 = f2_[a];
      if (done_[a] != 0.0 || f2 < tol2 || !std::isfinite(f2)) continue;
      double g[N], g2 = 0;
      for (int j = 0; j < N; ++j) {
        double s = 0;
        for (int k = 0; k < M; ++k) s += jac_[k * N + j][a] * val_[k][a];
        g[j] = s;
        g2 += s * s;
      }
      if (!(g2 > 0)) continue;
      double t = f2 / g2, di = 1.0;
      for (int i = 0; i < 40; ++i, t *= cfg_.delta, di *= cfg_.delta) {
        double xn[N], fn[M];
        for (int j = 0; j < N; ++j) xn[j] = xa_[j][a] - t * g[j];
        point_.eval(xn, fn);
        double fn2 = 0;
        for (int k = 0; k < M; ++k) fn2 += fn[k] * fn[k];
        if (fn2 <= f2 * (1 - 2 * cfg_.sigma * di)) {
          good_[a] = 1.0;
          for (int j = 0; j < N; ++j) {
            const double off = xn[j] - x0_[j][a];
            xn_[j][a] = xn[j];
            d2_[a] += off * off;
            move2_[a] += (t * g[j]) * (t * g[j]);
            scale2_[a] += xn[j] * xn[j];
          }
          break;
        }
      }
    }
  }

  BatchGradientEvaluator<double> grad_;
  PointEvaluator<double> point_;
  ProjectorConfig cfg_;
  int max_steps_;
  // Per-lane state as doubles (0/1 flags) so masks and data share one vector width.
  double done_[B], conv_[B], stalled_[B], steps_[B], good_[B], frame_ok_[B];
  double f2_[B], d2_[B], move2_[B], scale2_[B];
  double* xa_[N];  // the caller's arrays, moved in place
  double x0_[N][B], xn_[N][B];
  double val_[M][B];
  double jac_[M * N][B];
  TangentFrameBatch<N, M, B> frames_;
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
