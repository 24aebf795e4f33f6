// Evaluator backends as the conformance suites of tests/core/eval see them: one small adapter
// per evaluator, all with the same "many points (or boxes) in, results out" call, so that a
// typed suite runs the same soundness and accuracy tests on each. A new backend (another
// batch width, a JIT, a GPU evaluator) is one adapter here and one entry in the suite's
// ::testing::Types list.
//
//   point:    eval(count, x[count*n], out[count*m])
//   gradient: eval(count, x[count*n], value[count*m], jac[count*m*n])  (jac row-major per point)
//   interval: eval(count, box[count*n], out[count*m], clipped[count])
//
// The batched adapters cut the points into batches of varying sizes (full, 1, 7, full − 1, 100,
// ...), so that partial batches and every lane position are exercised.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "core/eval/gradient_evaluator.h"
#include "core/eval/interval_evaluator.h"
#include "core/eval/point_evaluator.h"
#include "core/expr/tape.h"
#include "core/ops/interval.h"

namespace surf4::testing {

// Batch sizes in turn: full batches, single points, odd sizes.
inline int batch_size(int round, int max_batch) {
  const int sizes[] = {max_batch, 1, 7, max_batch - 1, 100};
  return sizes[round % 5];
}

template <typename T>
constexpr const char* scalar_name() {
  return sizeof(T) == sizeof(double) ? "Double" : "Float";
}

// ---- Point evaluators.

template <typename T>
struct SinglePointBackend {
  using Scalar = T;
  static std::string name() { return std::string("Single") + scalar_name<T>(); }
  SinglePointBackend(const Tape& tape, PointMath math) : ev(tape, math), n(tape.num_vars), m(tape.num_outputs()) {}
  void eval(int count, const T* x, T* out) {
    for (int i = 0; i < count; ++i) ev.eval(x + static_cast<std::size_t>(i) * n, out + static_cast<std::size_t>(i) * m);
  }
  PointEvaluator<T> ev;
  int n, m;
};

template <typename T>
struct BatchPointBackend {
  using Scalar = T;
  static std::string name() { return std::string("Batch") + scalar_name<T>(); }
  static constexpr int kMaxBatch = BatchPointEvaluator<T>::kMaxBatch;
  BatchPointBackend(const Tape& tape, PointMath math)
      : ev(tape, math), n(tape.num_vars), m(tape.num_outputs()), xs(n, std::vector<T>(kMaxBatch)),
        os(m, std::vector<T>(kMaxBatch)) {}
  void eval(int count, const T* x, T* out) {
    std::vector<const T*> xp;
    std::vector<T*> op;
    for (auto& v : xs) xp.push_back(v.data());
    for (auto& o : os) op.push_back(o.data());
    for (int start = 0, round = 0; start < count; ++round) {
      const int c = std::min(batch_size(round, kMaxBatch), count - start);
      for (int i = 0; i < c; ++i)
        for (int v = 0; v < n; ++v) xs[v][i] = x[static_cast<std::size_t>(start + i) * n + v];
      ev.eval(c, xp.data(), op.data());
      for (int i = 0; i < c; ++i)
        for (int k = 0; k < m; ++k) out[static_cast<std::size_t>(start + i) * m + k] = os[k][i];
      start += c;
    }
  }
  BatchPointEvaluator<T> ev;
  int n, m;
  std::vector<std::vector<T>> xs, os;
};

// ---- Gradient evaluators.

template <typename T>
struct SingleGradientBackend {
  using Scalar = T;
  static std::string name() { return std::string("Single") + scalar_name<T>(); }
  SingleGradientBackend(const Tape& tape, PointMath math) : ev(tape, math), n(tape.num_vars), m(tape.num_outputs()) {}
  void eval(int count, const T* x, T* value, T* jac) {
    for (int i = 0; i < count; ++i) {
      const std::size_t p = static_cast<std::size_t>(i);
      ev.eval(x + p * n, value + p * m, jac + p * m * n);
    }
  }
  GradientEvaluator<T> ev;
  int n, m;
};

template <typename T>
struct BatchGradientBackend {
  using Scalar = T;
  static std::string name() { return std::string("Batch") + scalar_name<T>(); }
  static constexpr int kMaxBatch = BatchGradientEvaluator<T>::kMaxBatch;
  BatchGradientBackend(const Tape& tape, PointMath math)
      : ev(tape, math), n(tape.num_vars), m(tape.num_outputs()), xs(n, std::vector<T>(kMaxBatch)),
        vs(m, std::vector<T>(kMaxBatch)), js(static_cast<std::size_t>(m) * n, std::vector<T>(kMaxBatch)) {}
  void eval(int count, const T* x, T* value, T* jac) {
    std::vector<const T*> xp;
    std::vector<T*> vp, jp;
    for (auto& v : xs) xp.push_back(v.data());
    for (auto& v : vs) vp.push_back(v.data());
    for (auto& j : js) jp.push_back(j.data());
    for (int start = 0, round = 0; start < count; ++round) {
      const int c = std::min(batch_size(round, kMaxBatch), count - start);
      for (int i = 0; i < c; ++i)
        for (int v = 0; v < n; ++v) xs[v][i] = x[static_cast<std::size_t>(start + i) * n + v];
      ev.eval(c, xp.data(), vp.data(), jp.data());
      for (int i = 0; i < c; ++i) {
        const std::size_t p = static_cast<std::size_t>(start + i);
        for (int k = 0; k < m; ++k) value[p * m + k] = vs[k][i];
        for (std::size_t e = 0; e < js.size(); ++e) jac[p * js.size() + e] = js[e][i];
      }
      start += c;
    }
  }
  BatchGradientEvaluator<T> ev;
  int n, m;
  std::vector<std::vector<T>> xs, vs, js;
};

// ---- Interval evaluators.

struct SingleIntervalBackend {
  static std::string name() { return "Single"; }
  explicit SingleIntervalBackend(const Tape& tape) : ev(tape), n(tape.num_vars), m(tape.num_outputs()) {}
  void eval(int count, const Interval* box, Interval* out, bool* clipped) {
    for (int i = 0; i < count; ++i) {
      const std::size_t p = static_cast<std::size_t>(i);
      clipped[i] = ev.eval(box + p * n, out + p * m);
    }
  }
  IntervalEvaluator ev;
  int n, m;
};

struct BatchIntervalBackend {
  static std::string name() { return "Batch"; }
  static constexpr int kMaxBatch = BatchIntervalEvaluator::kMaxBatch;
  explicit BatchIntervalBackend(const Tape& tape)
      : ev(tape), n(tape.num_vars), m(tape.num_outputs()), lo(n, std::vector<double>(kMaxBatch)),
        hi(n, std::vector<double>(kMaxBatch)), olo(m, std::vector<double>(kMaxBatch)),
        ohi(m, std::vector<double>(kMaxBatch)) {}
  void eval(int count, const Interval* box, Interval* out, bool* clipped) {
    std::vector<const double*> L, H;
    std::vector<double*> OL, OH;
    for (int v = 0; v < n; ++v) L.push_back(lo[v].data()), H.push_back(hi[v].data());
    for (int k = 0; k < m; ++k) OL.push_back(olo[k].data()), OH.push_back(ohi[k].data());
    for (int start = 0, round = 0; start < count; ++round) {
      const int c = std::min(batch_size(round, kMaxBatch), count - start);
      for (int i = 0; i < c; ++i)
        for (int v = 0; v < n; ++v) {
          const Interval b = box[static_cast<std::size_t>(start + i) * n + v];
          lo[v][i] = b.lo, hi[v][i] = b.hi;
        }
      ev.eval(c, L.data(), H.data(), OL.data(), OH.data());
      for (int i = 0; i < c; ++i) {
        clipped[start + i] = ev.clipped(i);
        for (int k = 0; k < m; ++k) out[static_cast<std::size_t>(start + i) * m + k] = Interval{olo[k][i], ohi[k][i]};
      }
      start += c;
    }
  }
  BatchIntervalEvaluator ev;
  int n, m;
  std::vector<std::vector<double>> lo, hi, olo, ohi;
};

// The name of each type in a typed suite's test names (IntervalSoundness/Batch.PresetsAreSound).
struct EvalBackendName {
  template <typename Backend>
  static std::string GetName(int) {
    return Backend::name();
  }
};

}  // namespace surf4::testing
