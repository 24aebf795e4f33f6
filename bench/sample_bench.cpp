// The paper's Tables 2-4 on this machine: per preset, the time of each sampling stage at
// depth 28 with 2 refinements, side by side with the paper's figures, and a depth sweep.
// Usage: sample_bench [--repeat N] [--threads T] [--presets a,b,...] [--sweep] [--depth D]
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <thread>
#include <vector>

#include "core/expr/compile.h"
#include "core/expr/complex.h"
#include "core/expr/presets.h"
#include "core/sample/sampler.h"

using namespace surf4;

namespace {

struct PaperRow {
  const char* name;
  double subdivision, seeds, refine1, refine2, total;  // Table 3 (ms)
  double points;                                       // Table 4
};
// The paper's Table 3 and 4 (Core i7 2.6 GHz, 2013). Its row for i repeats c's figures.
constexpr PaperRow kPaper[] = {
    {"a", 2657, 293, 368, 1417, 4735, 1574720},   {"b", 2799, 395, 821, 2897, 6912, 1902208},
    {"c", 5147, 560, 727, 2911, 9345, 3283136},   {"d", 1436, 208, 665, 2796, 5105, 1016064},
    {"e", 25733, 5418, 2614, 4109, 37874, 791488}, {"f", 35023, 6360, 2514, 9129, 53026, 2996480},
    {"g", 4462, 612, 1351, 4095, 10520, 2851584}, {"h", 3773, 492, 693, 2713, 7671, 3034976},
    {"i", 4944, 541, 688, 2760, 8933, 3283136},   {"j", 2419, 329, 833, 3433, 7014, 1502208},
    {"k", 2288, 321, 732, 2859, 6200, 1521024},
};

double cpu_ms() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

// Best wall-clock run of `repeat`; cpu = the least process CPU time of a run (all threads),
// which other processes on a shared machine disturb much less than the wall clock.
SampleStats best_of(const Tape& F, const SampleOptions& o, int repeat, double* cpu = nullptr) {
  SampleStats best;
  best.ms_sample = 1e300;
  double best_cpu = 1e300;
  for (int r = 0; r < repeat; ++r) {
    SampleStats st;
    const double c0 = cpu_ms();
    sample(F, Box::cube(4, -2, 2), o, &st);
    best_cpu = std::min(best_cpu, cpu_ms() - c0);
    if (st.ms_sample < best.ms_sample) best = st;
  }
  if (cpu) *cpu = best_cpu;
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 5, threads = 0, depth = 28;
  bool sweep = false, complex_forms = false;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--depth") && i + 1 < argc) depth = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--presets") && i + 1 < argc) only = argv[++i];
    else if (!std::strcmp(argv[i], "--sweep")) sweep = true;
    else if (!std::strcmp(argv[i], "--complex")) complex_forms = true;
    else {
      std::fprintf(stderr, "usage: %s [--repeat N] [--threads T] [--depth D] [--presets a,b] [--sweep] [--complex]\n", argv[0]);
      return 2;
    }
  }
  SampleOptions o;
  o.depth = depth;
  o.refine = 2;
  o.threads = threads;
  std::printf("depth %d, 2 refinements, threads %d, best of %d (ms; paper's Table 3 in parentheses)\n\n", depth,
              threads ? threads : static_cast<int>(std::thread::hardware_concurrency()), repeat);
  std::printf("| preset | explore | seeds | refine 1 | refine 2 | ms_sample | cpu ms | leaves | points | paper points | ratio | ns/point |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  double sum = 0, sum_cpu = 0;
  for (const PaperRow& p : kPaper) {
    if (!only.empty() && std::string(",").append(only).append(",").find(std::string(",").append(p.name).append(",")) == std::string::npos)
      continue;
    Tape F = compile_map(find_preset(p.name)->map);
    double cpu = 0;
    SampleStats st = best_of(F, o, repeat, &cpu);
    sum += st.ms_sample;
    sum_cpu += cpu;
    std::printf("| %s | %.1f (%.0f) | %.1f (%.0f) | %.1f (%.0f) | %.1f (%.0f) | **%.1f** (%.0f) | %.1f | %llu | %llu | %.0f | %.3f | %.1f |\n",
                p.name, st.ms_explore, p.subdivision, st.ms_seed, p.seeds, st.ms_refine[0], p.refine1,
                st.ms_refine[1], p.refine2, st.ms_sample, p.total, cpu, static_cast<unsigned long long>(st.leaves),
                static_cast<unsigned long long>(st.points), p.points, st.points / p.points,
                1e6 * st.ms_sample / std::max<double>(1, st.points));
    std::fflush(stdout);
  }
  std::printf("\nsum over the presets run: ms_sample %.1f ms, cpu %.1f ms\n", sum, sum_cpu);
  if (complex_forms) {
    // The hand-expanded real form against the complex form through --g, run alternately
    // (best of `repeat` each) so that both see the same machine.
    std::printf("\n| preset | G | clauses real | clauses complex | ms_sample real | ms_sample complex | complex / real |\n"
                "|---|---|---|---|---|---|---|\n");
    for (const Preset& p : presets()) {
      if (p.complex_form.empty()) continue;
      const Tape real = compile_map(p.map), cx = compile_complex_equation(p.complex_form);
      double best_real = 1e300, best_cx = 1e300;
      for (int r = 0; r < repeat; ++r) {
        best_real = std::min(best_real, best_of(real, o, 1).ms_sample);
        best_cx = std::min(best_cx, best_of(cx, o, 1).ms_sample);
      }
      std::printf("| %.*s | `%.*s` | %zu | %zu | %.1f | %.1f | %.3f |\n", static_cast<int>(p.name.size()), p.name.data(),
                  static_cast<int>(p.complex_form.size()), p.complex_form.data(), real.clauses.size(), cx.clauses.size(),
                  best_real, best_cx, best_cx / best_real);
      std::fflush(stdout);
    }
  }
  if (sweep) {
    std::printf("\n| preset | depth | explore | seeds | refine 1 | refine 2 | ms_sample | points |\n|---|---|---|---|---|---|---|---|\n");
    for (const char* name : {"a", "b"}) {
      Tape F = compile_map(find_preset(name)->map);
      for (int d = 18; d <= 28; d += 2) {
        SampleOptions od = o;
        od.depth = d;
        SampleStats st = best_of(F, od, repeat);
        std::printf("| %s | %d | %.1f | %.1f | %.1f | %.1f | %.1f | %llu |\n", name, d, st.ms_explore, st.ms_seed,
                    st.ms_refine[0], st.ms_refine[1], st.ms_sample, static_cast<unsigned long long>(st.points));
      }
    }
  }
  return 0;
}
