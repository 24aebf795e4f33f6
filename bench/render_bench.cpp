// Frame time of the splatter alone (points already in memory, view and uniforms resolved) for
// 0.25-3 M points at 1024x1024, per thread count, compositing mode and point size: min and
// median over repeated frames. Usage: render_bench [--frames N] [--quick]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "bench/bench_points.h"
#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/sample/sampler.h"
#include "core/shade/colormap.h"
#include "core/view/view.h"
#include "gl/renderer_factory.h"

namespace {

using namespace surf4;

using bench::clifford_torus;

struct Timing {
  double min_ms, median_ms, cpu_ms;  // wall min and median; process CPU time per frame (median)
};

double process_cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

Timing time_frames(Renderer& splatter, const SplatPoints& pts, const FrameUniforms& u, const SplatSettings& s,
                   int frames) {
  std::vector<double> ms, cpu;
  Image im;
  splatter.render_into(pts, u, s, im);  // warm-up: buffers sized, pages touched
  for (int f = 0; f < frames; ++f) {
    const double c0 = process_cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    splatter.render_into(pts, u, s, im);
    const auto t1 = std::chrono::steady_clock::now();
    cpu.push_back(process_cpu_ms() - c0);
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  std::sort(cpu.begin(), cpu.end());
  return {ms.front(), ms[ms.size() / 2], cpu[cpu.size() / 2]};
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 15;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) frames = std::atoi(argv[++i]);
    if (!std::strcmp(argv[i], "--quick")) quick = true;
  }
  const std::vector<double> millions = quick ? std::vector<double>{1.5, 3.0} : std::vector<double>{0.25, 1.0, 1.5, 3.0};
  const std::vector<int> thread_counts = {1, 2};
  const std::vector<Composite> modes =
      quick ? std::vector<Composite>{Composite::Over}
            : std::vector<Composite>{Composite::Over, Composite::Mean, Composite::Add, Composite::Max};
  const std::vector<int> sizes = quick ? std::vector<int>{1} : std::vector<int>{1, 3};

  ViewSpec spec;
  spec.angles_deg = {30, 20, 40, 10, 25, 15};
  // Preset a as the sampler produces it (depth 28, 2 refinements, KD-tree order): the paper's
  // 1.57 M-point workload, here 1.72 M points.
  {
    SampleOptions opt;
    const PointSet ps = sample(compile_map(find_preset("a")->map), Box::cube(4, -2, 2), opt);
    std::vector<float> t(ps.size()), d(ps.size());
    for (std::size_t i = 0; i < ps.size(); ++i) {
      t[i] = std::atan2(ps.point(i)[1], ps.point(i)[0]);
      float m = 0;
      for (int k = 0; k < 4; ++k) m = std::max(m, std::abs(ps.point(i)[k]));
      d[i] = 2.1f - m;
    }
    const SplatPoints pts = make_splat_points(ps, t, d);
    const View view = resolve_view(spec, &ps);
    const FrameUniforms u = frame_uniforms(view, shade::Illumination{}, *shade::find_colormap("twilight"), -3.1416, 3.1416);
    std::printf("Preset a, sampler order (%.2f M points), 1024x1024:\n\n", ps.size() / 1e6);
    std::printf("| points | threads | composite | size | min ms | median ms | CPU ms/frame |\n|---|---|---|---|---|---|---|\n");
    for (int threads : thread_counts) {
      const std::unique_ptr<Renderer> splatter = make_renderer(Backend::Raster, GlContextKind::OSMesa, threads);
      for (Composite mode : modes)
        for (int size : sizes) {
          SplatSettings s;
          s.composite = mode;
          s.point_size = size;
          const Timing tm = time_frames(*splatter, pts, u, s, frames);
          std::printf("| a %.2f M | %d | %s | %d | %.2f | %.2f | %.2f |\n", ps.size() / 1e6, threads,
                      std::string(composite_name(mode)).c_str(), size, tm.min_ms, tm.median_ms, tm.cpu_ms);
          std::fflush(stdout);
        }
    }
    std::printf("\nClifford torus at random parameters, random order (worst case for caches), 1024x1024:\n\n");
  }
  std::printf("| points | threads | composite | size | min ms | median ms | CPU ms/frame |\n|---|---|---|---|---|---|---|\n");
  for (double m : millions) {
    const std::size_t n = static_cast<std::size_t>(m * 1e6);
    const PointSet ps = clifford_torus(n, 7);
    std::vector<float> t(n), d(n);
    for (std::size_t i = 0; i < n; ++i) {
      t[i] = ps.point(i)[0] + ps.point(i)[3];
      d[i] = 0.05f + 0.5f * static_cast<float>(i % 97) / 97.0f;  // finite: exercises fb
    }
    const SplatPoints pts = make_splat_points(ps, t, d);
    const View view = resolve_view(spec, &ps);
    const FrameUniforms u = frame_uniforms(view, shade::Illumination{}, *shade::find_colormap("viridis"), -2.0, 2.0);
    for (int threads : thread_counts) {
      const std::unique_ptr<Renderer> splatter = make_renderer(Backend::Raster, GlContextKind::OSMesa, threads);
      for (Composite mode : modes)
        for (int size : sizes) {
          SplatSettings s;
          s.composite = mode;
          s.point_size = size;
          const Timing tm = time_frames(*splatter, pts, u, s, frames);
          std::printf("| %.2f M | %d | %s | %d | %.2f | %.2f | %.2f |\n", m, threads,
                      std::string(composite_name(mode)).c_str(), size, tm.min_ms, tm.median_ms, tm.cpu_ms);
          std::fflush(stdout);
        }
    }
  }
  return 0;
}
