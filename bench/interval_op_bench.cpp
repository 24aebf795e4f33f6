// The batched interval kernels one operation at a time: ivl::run over 256 boxes of width 0.03
// in [-2, 2] (bases shifted into (0, 4] for sqrt, log and pow, arguments of asin scaled into
// [-0.9, 0.9]), ns per box, best of 7 runs of 4000 calls. A table-printing program (not
// Google Benchmark), so that the same source builds against another checkout's library for an
// A/B run (bench/RESULTS.md, "Interval tightness"):
//   g++ -O2 -std=c++20 -march=native -I<checkout> bench/interval_op_bench.cpp
//       <checkout>/build/release/core/libsurf4_core.a -o /tmp/interval_op_bench
// (one command line).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "core/ops/interval_ops_lanes.h"

using namespace surf4;

int main() {
  constexpr int kBoxes = 256, kCalls = 4000, kRuns = 7;
  struct Op {
    const char* name;
    Opcode op;
    int32_t imm;
  };
  const Op ops[] = {{"add", Opcode::Add, 0},   {"mul", Opcode::Mul, 0},     {"div", Opcode::Div, 0},
                    {"sqrt", Opcode::Sqrt, 0}, {"powi3", Opcode::PowInt, 3}, {"exp", Opcode::Exp, 0},
                    {"log", Opcode::Log, 0},   {"sin", Opcode::Sin, 0},     {"cos", Opcode::Cos, 0},
                    {"sinh", Opcode::Sinh, 0}, {"cosh", Opcode::Cosh, 0},   {"tan", Opcode::Tan, 0},
                    {"tanh", Opcode::Tanh, 0}, {"atan", Opcode::Atan, 0},   {"asin", Opcode::Asin, 0},
                    {"atan2", Opcode::Atan2, 0}, {"pow", Opcode::Pow, 0}};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> d(-2, 2 - 0.03);
  std::vector<double> alo(kBoxes), ahi(kBoxes), blo(kBoxes), bhi(kBoxes), olo(kBoxes), ohi(kBoxes);
  std::vector<uint8_t> clip(kBoxes);
  std::printf("op ns_per_box\n");
  for (const Op& o : ops) {
    const bool positive = o.op == Opcode::Sqrt || o.op == Opcode::Log || o.op == Opcode::Pow;
    for (int i = 0; i < kBoxes; ++i) {
      double a = d(rng);
      const double b = d(rng);
      if (positive) a += 2.01;
      if (o.op == Opcode::Asin) a *= 0.45;
      alo[i] = a, ahi[i] = a + 0.03, blo[i] = b, bhi[i] = b + 0.03;
    }
    const ivl::Rows rows{alo.data(), ahi.data(), blo.data(), bhi.data(), olo.data(), ohi.data()};
    double best = 1e300;
    for (int run = 0; run < kRuns; ++run) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int call = 0; call < kCalls; ++call) {
        ivl::run(o.op, o.imm, kBoxes, rows, clip.data());
        asm volatile("" : : "r"(olo.data()) : "memory");  // the results count as used
      }
      const auto t1 = std::chrono::steady_clock::now();
      best = std::min(best, std::chrono::duration<double, std::nano>(t1 - t0).count() / (double(kCalls) * kBoxes));
    }
    std::printf("%s %.2f\n", o.name, best);
  }
  return 0;
}
