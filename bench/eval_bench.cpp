// Evaluation cost over the 13 presets of docs/DESIGN.md §8: ns per point for F and for F + Jacobian,
// ns per box for the interval F and F + interval Jacobian, single and batched, and the same
// per clause. Results and targets: bench/RESULTS.md (evaluation section).
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "core/eval/gradient_evaluator.h"
#include "core/eval/interval_evaluator.h"
#include "core/eval/interval_jacobian_evaluator.h"
#include "core/eval/point_evaluator.h"
#include "core/expr/compile.h"
#include "core/expr/presets.h"

namespace surf4 {
namespace {

constexpr int kPoints = 1024;  // inputs cycled through, so that no call sees a cached answer

// kPoints random points of [-2, 2]^4, structure of arrays.
template <typename T>
std::vector<std::vector<T>> inputs() {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> d(-2, 2);
  std::vector<std::vector<T>> x(4, std::vector<T>(kPoints));
  for (auto& v : x)
    for (T& e : v) e = T(d(rng));
  return x;
}

// kPoints boxes with the sides of a depth-28 leaf of [-2, 2]^4 (4 / 2^7), at random places:
// lo[v][i], hi[v][i].
struct Boxes {
  std::vector<std::vector<double>> lo, hi;
};
Boxes boxes() {
  std::mt19937_64 rng(43);
  const double side = 4.0 / 128;
  std::uniform_real_distribution<double> d(-2, 2 - side);
  Boxes b{std::vector<std::vector<double>>(4, std::vector<double>(kPoints)),
          std::vector<std::vector<double>>(4, std::vector<double>(kPoints))};
  for (int v = 0; v < 4; ++v)
    for (int i = 0; i < kPoints; ++i) {
      b.lo[v][i] = d(rng);
      b.hi[v][i] = b.lo[v][i] + side;
    }
  return b;
}

// ns per point (or box), ns per clause per point, and the tape length.
void set_counters(benchmark::State& state, const Tape& tape, int64_t points) {
  using C = benchmark::Counter;
  const double clauses = double(tape.clauses.size());
  state.counters["clauses"] = clauses;
  state.counters["ns_per_point"] = C(double(points), C::kIsRate | C::kInvert);
  state.counters["ns_per_clause"] = C(double(points) * clauses, C::kIsRate | C::kInvert);
  state.SetItemsProcessed(points);
}

template <typename T, PointMath kMath>
void point_single(benchmark::State& state, const Tape& tape) {
  PointEvaluator<T> ev(tape, kMath);
  auto x = inputs<T>();
  T in[4], out[8];
  int i = 0;
  for (auto _ : state) {
    for (int v = 0; v < 4; ++v) in[v] = x[v][i];
    ev.eval(in, out);
    benchmark::DoNotOptimize(out);
    i = (i + 1) % kPoints;
  }
  set_counters(state, tape, state.iterations());
}

template <typename T, PointMath kMath>
void point_batch(benchmark::State& state, const Tape& tape) {
  using E = BatchPointEvaluator<T>;
  E ev(tape, kMath);
  auto x = inputs<T>();
  std::vector<std::vector<T>> out(tape.num_outputs(), std::vector<T>(E::kMaxBatch));
  std::vector<T*> op;
  for (auto& o : out) op.push_back(o.data());
  int start = 0;
  for (auto _ : state) {
    const T* xp[4] = {x[0].data() + start, x[1].data() + start, x[2].data() + start,
                      x[3].data() + start};
    ev.eval(E::kMaxBatch, xp, op.data());
    benchmark::DoNotOptimize(op[0][0]);
    benchmark::ClobberMemory();
    start = (start + E::kMaxBatch) % kPoints;
  }
  set_counters(state, tape, state.iterations() * E::kMaxBatch);
}

template <typename T, PointMath kMath>
void gradient_single(benchmark::State& state, const Tape& tape) {
  GradientEvaluator<T> ev(tape, kMath);
  auto x = inputs<T>();
  T in[4], value[8], jac[32];
  int i = 0;
  for (auto _ : state) {
    for (int v = 0; v < 4; ++v) in[v] = x[v][i];
    ev.eval(in, value, jac);
    benchmark::DoNotOptimize(value);
    benchmark::DoNotOptimize(jac);
    i = (i + 1) % kPoints;
  }
  set_counters(state, tape, state.iterations());
}

template <typename T, PointMath kMath>
void gradient_batch(benchmark::State& state, const Tape& tape) {
  using E = BatchGradientEvaluator<T>;
  E ev(tape, kMath);
  auto x = inputs<T>();
  const int m = tape.num_outputs();
  std::vector<std::vector<T>> value(m, std::vector<T>(E::kMaxBatch)),
      jac(4 * m, std::vector<T>(E::kMaxBatch));
  std::vector<T*> vp, jp;
  for (auto& o : value) vp.push_back(o.data());
  for (auto& o : jac) jp.push_back(o.data());
  int start = 0;
  for (auto _ : state) {
    const T* xp[4] = {x[0].data() + start, x[1].data() + start, x[2].data() + start,
                      x[3].data() + start};
    ev.eval(E::kMaxBatch, xp, vp.data(), jp.data());
    benchmark::DoNotOptimize(vp[0][0]);
    benchmark::DoNotOptimize(jp[0][0]);
    benchmark::ClobberMemory();
    start = (start + E::kMaxBatch) % kPoints;
  }
  set_counters(state, tape, state.iterations() * E::kMaxBatch);
}

void interval_single(benchmark::State& state, const Tape& tape) {
  IntervalEvaluator ev(tape);
  const Boxes b = boxes();
  Interval box[4], out[8];
  int i = 0;
  for (auto _ : state) {
    for (int v = 0; v < 4; ++v) box[v] = Interval(b.lo[v][i], b.hi[v][i]);
    benchmark::DoNotOptimize(ev.eval(box, out));
    benchmark::DoNotOptimize(out);
    i = (i + 1) % kPoints;
  }
  set_counters(state, tape, state.iterations());
}

void interval_batch(benchmark::State& state, const Tape& tape) {
  using E = BatchIntervalEvaluator;
  E ev(tape);
  const Boxes b = boxes();
  const int m = tape.num_outputs();
  std::vector<std::vector<double>> lo(m, std::vector<double>(E::kMaxBatch)), hi = lo;
  std::vector<double*> lp, hp;
  for (int k = 0; k < m; ++k) lp.push_back(lo[k].data()), hp.push_back(hi[k].data());
  int start = 0;
  for (auto _ : state) {
    const double* xl[4] = {b.lo[0].data() + start, b.lo[1].data() + start, b.lo[2].data() + start,
                           b.lo[3].data() + start};
    const double* xh[4] = {b.hi[0].data() + start, b.hi[1].data() + start, b.hi[2].data() + start,
                           b.hi[3].data() + start};
    ev.eval(E::kMaxBatch, xl, xh, lp.data(), hp.data());
    benchmark::DoNotOptimize(lp[0][0]);
    benchmark::ClobberMemory();
    start = (start + E::kMaxBatch) % kPoints;
  }
  set_counters(state, tape, state.iterations() * E::kMaxBatch);
}

void interval_jacobian_single(benchmark::State& state, const Tape& tape) {
  IntervalJacobianEvaluator ev(tape);
  const Boxes b = boxes();
  Interval box[4], value[8], jac[32];
  int i = 0;
  for (auto _ : state) {
    for (int v = 0; v < 4; ++v) box[v] = Interval(b.lo[v][i], b.hi[v][i]);
    ev.eval(box, value, jac);
    benchmark::DoNotOptimize(value);
    benchmark::DoNotOptimize(jac);
    i = (i + 1) % kPoints;
  }
  set_counters(state, tape, state.iterations());
}

void interval_jacobian_batch(benchmark::State& state, const Tape& tape) {
  using E = BatchIntervalJacobianEvaluator;
  E ev(tape);
  const Boxes b = boxes();
  const int m = tape.num_outputs();
  std::vector<std::vector<double>> vl(m, std::vector<double>(E::kMaxBatch)),
      vh = vl, jl(4 * m, std::vector<double>(E::kMaxBatch)), jh = jl;
  std::vector<double*> vlp, vhp, jlp, jhp;
  for (int k = 0; k < m; ++k) vlp.push_back(vl[k].data()), vhp.push_back(vh[k].data());
  for (int k = 0; k < 4 * m; ++k) jlp.push_back(jl[k].data()), jhp.push_back(jh[k].data());
  int start = 0;
  for (auto _ : state) {
    const double* xl[4] = {b.lo[0].data() + start, b.lo[1].data() + start, b.lo[2].data() + start,
                           b.lo[3].data() + start};
    const double* xh[4] = {b.hi[0].data() + start, b.hi[1].data() + start, b.hi[2].data() + start,
                           b.hi[3].data() + start};
    ev.eval(E::kMaxBatch, xl, xh, vlp.data(), vhp.data(), jlp.data(), jhp.data());
    benchmark::DoNotOptimize(jlp[0][0]);
    benchmark::ClobberMemory();
    start = (start + E::kMaxBatch) % kPoints;
  }
  set_counters(state, tape, state.iterations() * E::kMaxBatch);
}

// Tapes live as long as the benchmarks that reference them.
std::vector<Tape>& tapes() {
  static std::vector<Tape> t;
  return t;
}

void register_all() {
  tapes().reserve(presets().size());
  for (const Preset& p : presets()) tapes().push_back(compile_map(p.map, 4));
  struct Mode {
    const char* name;
    void (*fn)(benchmark::State&, const Tape&);
  };
  // Libm: std:: functions lane by lane (the default); vec: PointMath::Vector (libmvec).
  constexpr PointMath L = PointMath::Libm, V = PointMath::Vector;
  const Mode modes[] = {
      {"point_single_double", point_single<double, L>},
      {"point_batch_double", point_batch<double, L>},
      {"point_batch_float", point_batch<float, L>},
      {"gradient_single_double", gradient_single<double, L>},
      {"gradient_batch_double", gradient_batch<double, L>},
      {"point_batch_double_vec", point_batch<double, V>},
      {"point_batch_float_vec", point_batch<float, V>},
      {"gradient_single_double_vec", gradient_single<double, V>},
      {"gradient_batch_double_vec", gradient_batch<double, V>},
      {"interval_single", interval_single},
      {"interval_batch", interval_batch},
      {"interval_jacobian_single", interval_jacobian_single},
      {"interval_jacobian_batch", interval_jacobian_batch},
  };
  for (const Mode& mode : modes)
    for (size_t k = 0; k < presets().size(); ++k) {
      const Tape* t = &tapes()[k];
      const std::string name = std::string(mode.name) + "/" + std::string(presets()[k].name);
      benchmark::RegisterBenchmark(name.c_str(),
                                   [fn = mode.fn, t](benchmark::State& s) { fn(s, *t); });
    }
}

}  // namespace
}  // namespace surf4

int main(int argc, char** argv) {
  surf4::register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
