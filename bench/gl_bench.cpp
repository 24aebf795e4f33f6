// The same scenes timed on both backends at 1024x1024: the splatter (2 threads) and GL on
// OSMesa/llvmpipe, 1 and 1.5 M points, per compositing mode and point size; min and median over
// repeated frames, the ratio, and the diff of the two images. Usage: gl_bench [--frames N] [--quick]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_points.h"
#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/sample/sampler.h"
#include "core/shade/colormap.h"
#include "core/view/view.h"
#include "gl/image_diff.h"
#include "core/util/timing.h"
#include "gl/renderer_factory.h"

namespace {

using namespace surf4;
using Clock = std::chrono::steady_clock;


using bench::clifford_torus;

// CPU time of the whole process (all threads, llvmpipe's included): on a shared, loaded
// machine it moves far less than wall time, so both are reported.
double process_cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct Timing {
  double min_ms, median_ms, cpu_ms;  // wall min and median; CPU time per frame (median)
};

template <typename Frame>
Timing time_frames(int frames, Frame frame) {
  std::vector<double> ms, cpu;
  for (int f = 0; f < frames; ++f) {
    const double c0 = process_cpu_ms();
    const auto t0 = Clock::now();
    frame();
    ms.push_back(ms_since(t0));
    cpu.push_back(process_cpu_ms() - c0);
  }
  std::sort(ms.begin(), ms.end());
  std::sort(cpu.begin(), cpu.end());
  return {ms.front(), ms[ms.size() / 2], cpu[cpu.size() / 2]};
}

struct Workload {
  std::string name;
  PointSet points;
  std::vector<float> t, d;
  const char* colormap;
  double lo, hi;
};

void run(const Workload& w, const std::vector<Composite>& modes, const std::vector<int>& sizes, int frames,
         Renderer& splatter, Renderer& gl) {
  ViewSpec spec;
  spec.angles_deg = {30, 20, 40, 10, 25, 15};
  spec.width = spec.height = 1024;
  const View view = resolve_view(spec, &w.points);
  const SplatPoints pts = make_splat_points(w.points, w.t, w.d);
  const FrameUniforms u = frame_uniforms(view, shade::Illumination{}, *shade::find_colormap(w.colormap), w.lo, w.hi);
  auto t0 = Clock::now();
  gl.upload(pts);
  const double upload_ms = ms_since(t0);
  std::printf("\n%s: %.2f M points, 1024x1024; GL upload (interleave + copy into the vertex buffer) %.1f ms\n\n",
              w.name.c_str(), w.points.size() / 1e6, upload_ms);
  std::printf("| composite | size | raster min | raster median | raster CPU | GL first frame | GL min | GL median | GL CPU | GL/raster wall (median) | GL/raster CPU | diff mean | >2/255 | coverage |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (Composite mode : modes)
    for (int size : sizes) {
      SplatSettings s;
      s.composite = mode;
      s.point_size = size;
      s.background = {0.0f, 0.0f, 0.0f, 0.0f};
      Image a, b;
      splatter.render_into(pts, u, s, a);  // warm-up: buffers sized, pages touched
      t0 = Clock::now();
      gl.draw_into(u, s, b);  // the first draw in a new state compiles llvmpipe's shader variant
      const double first = ms_since(t0);
      const Timing tr = time_frames(frames, [&] { splatter.render_into(pts, u, s, a); });
      const Timing tg = time_frames(frames, [&] { gl.draw_into(u, s, b); });
      const ImageComparison c = compare_images(a, b);
      std::printf("| %s | %d | %.2f | %.2f | %.2f | %.0f | %.1f | %.1f | %.1f | %.1f | %.1f | %.4f/255 | %.4f %% | %zu |\n",
                  std::string(composite_name(mode)).c_str(), size, tr.min_ms, tr.median_ms, tr.cpu_ms, first, tg.min_ms,
                  tg.median_ms, tg.cpu_ms, tg.median_ms / tr.median_ms, tg.cpu_ms / tr.cpu_ms, 255 * c.mean_error,
                  100 * c.share_over_2, c.coverage_mismatch);
      std::fflush(stdout);
    }
}

}  // namespace

int main(int argc, char** argv) {
  setenv("MESA_SHADER_CACHE_DISABLE", "true", 1);
  int frames = 7;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) frames = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--quick")) quick = true;
    else {
      std::fprintf(stderr, "usage: gl_bench [--frames N] [--quick]\n");
      return 2;
    }
  }
  const std::vector<Composite> modes = quick ? std::vector<Composite>{Composite::Over}
                                             : std::vector<Composite>{Composite::Over, Composite::Add, Composite::Max};
  const std::vector<int> sizes = quick ? std::vector<int>{1} : std::vector<int>{1, 3};
  const std::unique_ptr<Renderer> splatter_renderer = make_renderer(Backend::Raster, GlContextKind::OSMesa, 2);
  const std::unique_ptr<Renderer> gl_renderer = make_renderer(Backend::Gl, GlContextKind::OSMesa);
  Renderer& splatter = *splatter_renderer;
  Renderer& gl = *gl_renderer;
  std::printf("GL: %s (LP_NUM_THREADS=%s); splatter: %d threads; %u hardware threads; %d frames per row\n",
              gl.description().c_str(), std::getenv("LP_NUM_THREADS") ? std::getenv("LP_NUM_THREADS") : "unset",
              splatter.threads(), std::thread::hardware_concurrency(), frames);

  for (double m : {1.0, 1.5}) {
    Workload w{"Clifford torus, random order", clifford_torus(static_cast<std::size_t>(m * 1e6), 7), {}, {}, "viridis", -2.0, 2.0};
    w.t.resize(w.points.size());
    w.d.resize(w.points.size());
    for (std::size_t i = 0; i < w.points.size(); ++i) {
      w.t[i] = w.points.point(i)[0] + w.points.point(i)[3];
      w.d[i] = 0.05f + 0.5f * static_cast<float>(i % 97) / 97.0f;  // finite: exercises fb
    }
    run(w, modes, sizes, frames, splatter, gl);
  }
  if (!quick) {
    // Preset a as sampled (depth 28, 2 refinements, KD-tree order), its first 1 and 1.5 M points.
    const PointSet full = sample(compile_map(find_preset("a")->map), Box::cube(4, -2, 2), SampleOptions{});
    for (double m : {1.0, 1.5}) {
      Workload w{"Preset a, sampler order", {}, {}, {}, "twilight", -3.1416, 3.1416};
      const std::size_t n = std::min(full.size(), static_cast<std::size_t>(m * 1e6));
      w.points = full;
      w.points.data.resize(n * 12);
      w.t.resize(n);
      w.d.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        const float* p = w.points.point(i);
        w.t[i] = std::atan2(p[1], p[0]);
        float a = 0;
        for (int k = 0; k < 4; ++k) a = std::max(a, std::abs(p[k]));
        w.d[i] = 2.1f - a;
      }
      run(w, modes, sizes, frames, splatter, gl);
    }
  }
  return 0;
}
