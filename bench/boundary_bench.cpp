// The boundary-distance stage (facet sampling + Embree index + D for every point) for preset
// a's points at depth 28 / 2 refinements (~1.7 M), kb = 1 and 4; wall and CPU milliseconds.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "core/boundary/boundary_distance.h"
#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/sample/sampler.h"
#include "core/util/timing.h"
#include "tests/core/boundary/boundary_test_support.h"

namespace {

using namespace surf4;
using Clock = std::chrono::steady_clock;

double cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 + (u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e3;
}

struct Sample {
  double wall, cpu, build, query;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void usage() {
  std::fprintf(stderr,
               "usage: boundary_bench [--preset NAME] [--depth 28] [--refine 2] [--repeat 7] [--threads T]\n"
               "                      [--spacing H] [--synthetic] [--shuffle]\n"
               "Times the whole boundary-distance stage: BoundaryDistance::build (facet sampling +\n"
               "Embree index) + distances() for every point, at kb = 1 (radius 1) and kb = 4 (0.25).\n"
               "--synthetic: preset a's closed-form boundary and 1.57 M points on its graph instead of\n"
               "the sampler (the stage is then index + queries only).\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::string preset = "a";
  int depth = 28, refine = 2, repeat = 7, threads = 0;
  double spacing = 0.0;
  bool synthetic = false, shuffle = false;
  for (int i = 1; i < argc; ++i) {
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) usage(), std::exit(2);
      return argv[++i];
    };
    if (!std::strcmp(argv[i], "--preset")) preset = next();
    else if (!std::strcmp(argv[i], "--depth")) depth = std::atoi(next());
    else if (!std::strcmp(argv[i], "--refine")) refine = std::atoi(next());
    else if (!std::strcmp(argv[i], "--repeat")) repeat = std::max(1, std::atoi(next()));
    else if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(next());
    else if (!std::strcmp(argv[i], "--spacing")) spacing = std::atof(next());
    else if (!std::strcmp(argv[i], "--synthetic")) synthetic = true;
    else if (!std::strcmp(argv[i], "--shuffle")) shuffle = true;
    else return usage(), 2;
  }
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);

  const Box domain = Box::cube(4, -2, 2);
  const Preset* p = find_preset(preset);
  if (!p) return std::fprintf(stderr, "unknown preset %s\n", preset.c_str()), 2;
  const Tape F = compile_map(p->map);
  PointSet points;
  const auto t0 = Clock::now();
  if (synthetic) {
    points = surf4::testing::graph_a_points(1574720, 1);
  } else {
    SampleOptions so;
    so.depth = depth;
    so.refine = refine;
    so.threads = threads;
    points = sample(F, domain, so);
  }
  if (shuffle) {
    // A worst case for the shared searches: no spatial coherence at all.
    decltype(points.data) tmp(points.data.size());
    std::vector<std::size_t> perm(points.size());
    for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
    uint64_t s = 88172645463325252ull;
    for (std::size_t i = perm.size(); i > 1; --i) {
      s ^= s << 13, s ^= s >> 7, s ^= s << 17;
      std::swap(perm[i - 1], perm[s % i]);
    }
    for (std::size_t i = 0; i < perm.size(); ++i)
      std::copy(points.point(perm[i]), points.point(perm[i]) + points.stride(), tmp.data() + i * points.stride());
    points.data.swap(tmp);
  }
  // The load average says how much of the machine other processes had while this ran.
  char load[64] = "?";
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (!std::fgets(load, sizeof load, f)) std::strcpy(load, "?");
    std::fclose(f);
    load[std::strcspn(load, "\n")] = 0;
  }
  std::printf("# load average before: %s\n", load);
  std::printf("# boundary_bench: preset %s, %s, %zu points (prepared in %.0f ms), threads %d (nproc %ld)\n",
              preset.c_str(), synthetic ? "synthetic (closed-form boundary)" : ("depth " + std::to_string(depth) + ", refine " + std::to_string(refine)).c_str(),
              points.size(), ms_since(t0), threads, sysconf(_SC_NPROCESSORS_ONLN));

  std::vector<float> out(points.size());
  std::fill(out.begin(), out.end(), 0.0f);  // touch the pages once, outside the timing
  BoundaryOptions bo;
  bo.spacing = spacing;
  bo.threads = threads;
  const auto facets = surf4::testing::graph_a_boundary(spacing > 0 ? spacing : domain.diagonal() / 128.0);
  // One warm-up run (first Embree device, TBB workers), then the measured repeats.
  Sample first{};
  for (double kb : {1.0, 4.0}) {
    std::vector<Sample> runs;
    BoundaryStats st;
    std::size_t below = 0, samples = 0;
    for (int r = 0; r <= repeat; ++r) {
      const double c0 = cpu_ms();
      const auto w0 = Clock::now();
      BoundaryDistance bd = synthetic ? BoundaryDistance::from_samples(domain, facets, threads)
                                      : BoundaryDistance::build(F, domain, bo, &st);
      const double build = ms_since(w0);
      const auto w1 = Clock::now();
      bd.distances(points, 1.0 / kb, out.data());
      const double query = ms_since(w1);
      const double wall = ms_since(w0), cpu = cpu_ms() - c0;
      if (r > 0) runs.push_back({wall, cpu, build, query});
      else if (kb == 1.0) first = {wall, cpu, build, query};
      below = static_cast<std::size_t>(std::count_if(out.begin(), out.end(), [&](float d) { return d < 1.0 / kb; }));
      samples = bd.sample_count();
    }
    std::vector<double> wall, cpu, build, query;
    for (const Sample& s : runs) wall.push_back(s.wall), cpu.push_back(s.cpu), build.push_back(s.build), query.push_back(s.query);
    std::printf("kb=%g (radius %g): %zu boundary segments (of %llu facet samples; facet depth %d, h %.4f, %d facets), "
                "%zu points with D < radius\n",
                kb, 1.0 / kb, samples, static_cast<unsigned long long>(st.raw_samples), st.facet_depth, st.spacing,
                st.facets_with_boundary, below);
    std::printf("  stage wall ms: min %.1f  median %.1f  max %.1f   | CPU ms: min %.1f median %.1f\n",
                *std::min_element(wall.begin(), wall.end()), median(wall), *std::max_element(wall.begin(), wall.end()),
                *std::min_element(cpu.begin(), cpu.end()), median(cpu));
    std::printf("  of which build (sampling + index) median %.1f ms, queries median %.1f ms\n", median(build),
                median(query));
    if (kb == 1.0)
      std::printf("  first run in this process (Embree and TBB start-up, not in the figures above): wall %.1f ms "
                  "(build %.1f), CPU %.1f ms\n", first.wall, first.build, first.cpu);
  }
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fgets(load, sizeof load, f)) std::printf("# load average after: %s", load);
    std::fclose(f);
  }
  return 0;
}
