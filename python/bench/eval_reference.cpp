// The batched gradient evaluator as bench/eval_bench.cpp's gradient_batch_double runs it (one
// thread, blocks of 256 points in structure-of-arrays columns, the results rewritten in L1), but
// on K distinct points cycled instead of its 1024: the C++ cost that Map.eval on K points compares
// with (python/bench/eval_bench.py --reference). Prints the median CPU ns per point of --rounds.
//
//   eval_reference PRESET K [ROUNDS]
#include <algorithm>
#include <cstdlib>
#include <cstdio>
#include <ctime>
#include <random>
#include <vector>

#include "core/eval/gradient_evaluator.h"
#include "core/expr/compile.h"
#include "core/expr/presets.h"

namespace {

double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace surf4;
  using E = BatchGradientEvaluator<double>;
  if (argc < 3) {
    std::fprintf(stderr, "usage: eval_reference PRESET K [ROUNDS]\n");
    return 2;
  }
  const Preset* preset = find_preset(argv[1]);
  const long k = std::atol(argv[2]);
  const int rounds = argc > 3 ? std::atoi(argv[3]) : 7;
  if (!preset || k < E::kMaxBatch || rounds < 1) {
    std::fprintf(stderr, "eval_reference: a preset, K >= %d, ROUNDS >= 1\n", E::kMaxBatch);
    return 2;
  }
  const Tape tape = compile_map(preset->map, 4);
  const int m = tape.num_outputs();
  // The inputs as the C++ bench makes them: uniform in [-2, 2]^4, columns.
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> d(-2, 2);
  std::vector<std::vector<double>> x(4, std::vector<double>(static_cast<size_t>(k)));
  for (auto& column : x)
    for (double& e : column) e = d(rng);
  E ev(tape);
  std::vector<std::vector<double>> value(m, std::vector<double>(E::kMaxBatch)), jac(4 * m, std::vector<double>(E::kMaxBatch));
  std::vector<double*> vp, jp;
  for (auto& o : value) vp.push_back(o.data());
  for (auto& o : jac) jp.push_back(o.data());
  // Each round evaluates max(K, 2^20) points, so that short cycles are timed as long as long ones.
  const long points = std::max(k, 1L << 20);
  std::vector<double> ns;
  for (int r = 0; r < rounds; ++r) {
    const double t0 = cpu_seconds();
    long start = 0, done = 0;
    while (done < points) {
      const int count = static_cast<int>(std::min<long>(E::kMaxBatch, k - start));
      const double* xp[4] = {x[0].data() + start, x[1].data() + start, x[2].data() + start, x[3].data() + start};
      ev.eval(count, xp, vp.data(), jp.data());
      asm volatile("" : : "m"(vp[0][0]), "m"(jp[0][0]) : "memory");  // the results are used
      done += count;
      start = (start + count) % k;
    }
    ns.push_back((cpu_seconds() - t0) / static_cast<double>(done) * 1e9);
  }
  std::sort(ns.begin(), ns.end());
  std::printf("%.3f\n", ns[ns.size() / 2]);
  return 0;
}
