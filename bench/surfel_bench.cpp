// Surfel splatting (docs/DESIGN.md §5, "Surfels"): image quality and frame time.
//   surfel_bench quality [--presets a,b,..] [--sizes 256,1024,2048] [--scale S] [--png DIR] [--cache DIR]
//     every preset at its `surf4 demo` view and default sampling (depth 28, 2 refinements),
//     point+over (the paper's splat) against surfel+mean: hole fraction and speckle
//     (tests/support/image_metrics.h) per image size, as a Markdown table; the last column counts
//     only the surfel+mean holes where a render at 4× the size covers the pixel (up to 512²).
//   surfel_bench speed [--frames N] [--cache DIR]
//     preset a (1.72 M points) at 1024² and 2048², 2 threads: min and median ms per warm frame of
//     point+over, surfel+mean, surfel+over, alternating A/B rounds.
//   surfel_bench estimate [--runs N] [--cache DIR] [--dump FILE]
//     the radius and weight estimate alone (surfel_inputs) on preset a: every run's wall and CPU
//     ms, then the median; --dump writes the radii then the weights as raw floats (to compare
//     two builds bit for bit).
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/io/point_io.h"
#include "core/sample/sampler.h"
#include "gl/renderer_factory.h"
#include "core/render/surfel.h"
#include "pipeline/scene_render.h"
#include "core/scene/preset_looks.h"
#include "tests/support/image_metrics.h"

namespace {

using namespace surf4;

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(item);
  return out;
}

PointSet preset_points(const std::string& name, const std::string& cache) {
  const std::string path = cache.empty() ? "" : cache + "/" + name + ".ply";
  if (!path.empty() && std::filesystem::exists(path)) return read_points(path);
  SampleOptions opt;
  PointSet ps = sample(compile_map(find_preset(name)->map), Box::cube(4, -2, 2), opt);
  if (!path.empty()) write_points(ps, path);
  return ps;
}

Scene look_scene(const PresetLook& look, int size) {
  Scene s = look_scene(look);
  s.width = s.height = size;
  return s;
}

SceneSurface surface_of(const std::string& preset) {
  SceneSurface surface;
  surface.map = [preset] { return compile_map(find_preset(preset)->map); };
  surface.domain = [] { return Box::cube(4, -2, 2); };
  return surface;
}

// CPU time of the whole process (every worker thread), in ms: on a shared, loaded machine it
// varies far less than wall time.
double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  std::string command = argc > 1 ? argv[1] : "quality";
  std::vector<std::string> presets;
  std::vector<int> sizes = {256, 1024, 2048};
  float scale = kDefaultSurfelScale;
  std::string png, cache;
  int frames = 15, runs = 7;
  std::string dump;
  for (int i = 2; i < argc; ++i) {
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (!std::strcmp(argv[i], "--presets")) presets = split(next());
    else if (!std::strcmp(argv[i], "--sizes")) {
      sizes.clear();
      for (const auto& s : split(next())) sizes.push_back(std::stoi(s));
    } else if (!std::strcmp(argv[i], "--scale")) scale = std::stof(next());
    else if (!std::strcmp(argv[i], "--png")) png = next();
    else if (!std::strcmp(argv[i], "--cache")) cache = next();
    else if (!std::strcmp(argv[i], "--frames")) frames = std::stoi(next());
    else if (!std::strcmp(argv[i], "--runs")) runs = std::max(1, std::stoi(next()));
    else if (!std::strcmp(argv[i], "--dump")) dump = next();
  }
  if (presets.empty())
    for (const PresetLook& l : preset_looks()) presets.emplace_back(l.preset);

  if (command == "quality") {
    std::printf("| preset | points | size | point+over holes %% | speckle | surfel+mean holes %% | speckle | ms/frame | surfel+over holes %% | speckle | surfel+mean holes %% under S |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const std::string& name : presets) {
      const PresetLook* look = find_preset_look(name);
      if (!look) continue;
      const PointSet ps = preset_points(name, cache);
      Scene s0 = look_scene(*look, 1024);
      PreparedScene prep = prepare_scene(s0, ps, surface_of(name), Image::Format::RGBA8);
      prep.settings.background = {0, 0, 0, 0};
      const auto renderer = make_renderer(Backend::Raster, GlContextKind::OSMesa, 0);
      for (int size : sizes) {
        const Scene s = look_scene(*look, size);
        const FrameUniforms u = prep.uniforms(scene_view(s, ps));
        // The scene's settings are the defaults (surfel + mean): each column sets its own.
        SplatSettings point = prep.settings;
        point.splat = SplatMode::Point;
        point.composite = Composite::Over;
        SplatSettings surfel = prep.settings;
        surfel.splat = SplatMode::Surfel;
        surfel.composite = Composite::Mean;
        surfel.surfel_scale = scale;
        const Image a = renderer->render(prep.points, u, point);
        Image b = renderer->render(prep.points, u, surfel);  // first: estimates the radii
        const auto t0 = std::chrono::steady_clock::now();
        renderer->render_into(prep.points, u, surfel, b);
        const double ms = ms_since(t0);
        SplatSettings surfel_over = surfel;
        surfel_over.composite = Composite::Over;
        const Image c = renderer->render(prep.points, u, surfel_over);
        const metrics::Quality qa = metrics::quality(a), qb = metrics::quality(b), qc = metrics::quality(c);
        // The surfel + mean holes where a render at 4× the size shows S (metrics::holes_under_surface:
        // the others are true gaps of the picture that the metric's closing fills); up to 512².
        char under[32] = "—";
        if (qb.holes && size <= 512) {
          const Scene s4 = look_scene(*look, 4 * size);
          const Image fine = renderer->render(prep.points, prep.uniforms(scene_view(s4, ps)), surfel);
          std::snprintf(under, sizeof under, "%.4f",
                        100.0 * double(metrics::holes_under_surface(b, fine, 4)) / double(qb.interior));
        } else if (!qb.holes) {
          std::snprintf(under, sizeof under, "0");
        }
        std::printf("| %s | %zu | %d | %.2f | %.2f | %.4f | %.3f | %.1f | %.4f | %.3f | %s |\n", name.c_str(), ps.size(), size,
                    100 * qa.hole_fraction, qa.speckle, 100 * qb.hole_fraction, qb.speckle, ms, 100 * qc.hole_fraction,
                    qc.speckle, under);
        std::fflush(stdout);
        if (!png.empty()) {
          std::filesystem::create_directories(png);
          // Opaque copies for viewing (the metrics read alpha).
          for (auto [im, tag] : {std::pair<const Image*, const char*>{&a, "point"}, {&b, "surfel"}, {&c, "surfel-over"}}) {
            Image v = *im;
            for (std::size_t p = 0; p < v.pixels(); ++p) v.rgba8[4 * p + 3] = 255;
            write_image(v, png + "/" + name + "-" + std::to_string(size) + "-" + tag + ".png");
            // A 4× zoom (nearest) of the 160×160 pixels at the centre, to see speckle and holes.
            const int c = std::min(160, size), x0 = (size - c) / 2, zoom = 4;
            Image z = Image::make(c * zoom, c * zoom, Image::Format::RGBA8);
            for (int y = 0; y < c * zoom; ++y)
              for (int x = 0; x < c * zoom; ++x)
                for (int k = 0; k < 4; ++k)
                  z.rgba8[4 * (std::size_t(y) * c * zoom + x) + k] =
                      v.rgba8[4 * (std::size_t(x0 + y / zoom) * size + x0 + x / zoom) + k];
            write_image(z, png + "/" + name + "-" + std::to_string(size) + "-" + tag + "-zoom.png");
          }
        }
      }
    }
    return 0;
  }

  if (command == "speed") {
    const PointSet ps = preset_points("a", cache);
    const PresetLook& look = *find_preset_look("a");
    PreparedScene prep = prepare_scene(look_scene(look, 1024), ps, surface_of("a"), Image::Format::RGBA8);
    const auto renderer = make_renderer(Backend::Raster, GlContextKind::OSMesa, 2);
    std::printf("Preset a (%.2f M points), %s, A/B rounds alternating, %d frames each:\n\n", ps.size() / 1e6,
                renderer->description().c_str(), frames);
    std::printf("| size | splat | composite | min ms | median ms | median CPU ms |\n|---|---|---|---|---|---|\n");
    struct Variant {
      SplatMode splat;
      Composite composite;
    };
    const Variant variants[] = {{SplatMode::Point, Composite::Over}, {SplatMode::Surfel, Composite::Mean},
                                {SplatMode::Surfel, Composite::Over}};
    for (int size : {1024, 2048}) {
      const FrameUniforms u = prep.uniforms(scene_view(look_scene(look, size), ps));
      std::vector<std::vector<double>> ms(3), cpu(3);
      Image im[3];
      for (int v = 0; v < 3; ++v) {
        SplatSettings st = prep.settings;
        st.splat = variants[v].splat;
        st.composite = variants[v].composite;
        st.surfel_scale = scale;
        renderer->render_into(prep.points, u, st, im[v]);  // warm-up (radii estimated once)
      }
      for (int f = 0; f < frames; ++f)
        for (int v = 0; v < 3; ++v) {
          SplatSettings st = prep.settings;
          st.splat = variants[v].splat;
          st.composite = variants[v].composite;
          st.surfel_scale = scale;
          const double c0 = cpu_ms();
          const auto t0 = std::chrono::steady_clock::now();
          renderer->render_into(prep.points, u, st, im[v]);
          ms[v].push_back(ms_since(t0));
          cpu[v].push_back(cpu_ms() - c0);
        }
      for (int v = 0; v < 3; ++v) {
        std::sort(ms[v].begin(), ms[v].end());
        std::sort(cpu[v].begin(), cpu[v].end());
        std::printf("| %d | %s | %s | %.2f | %.2f | %.2f |\n", size, std::string(splat_name(variants[v].splat)).c_str(),
                    std::string(composite_name(variants[v].composite)).c_str(), ms[v].front(), ms[v][ms[v].size() / 2],
                    cpu[v][cpu[v].size() / 2]);
      }
    }
    // The one-time radius estimate.
    SplatPoints fresh = make_splat_points(ps, {}, {});
    const auto t0 = std::chrono::steady_clock::now();
    const SurfelInputs in = surfel_inputs(fresh);
    std::printf("\nRadius and weight estimate (surfel_inputs, once per point set, %zu points): %.0f ms\n", in.radius.size(),
                ms_since(t0));
    return 0;
  }
  if (command == "estimate") {
    const PointSet ps = preset_points("a", cache);
    const SplatPoints points = make_splat_points(ps, {}, {});
    std::vector<double> wall, cpu;
    SurfelInputs in;
    for (int r = 0; r < runs; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = cpu_ms();
      in = surfel_inputs(points);
      wall.push_back(ms_since(t0));
      cpu.push_back(cpu_ms() - c0);
      std::printf("run %d: %.1f ms wall, %.1f ms CPU\n", r, wall.back(), cpu.back());
    }
    std::sort(wall.begin(), wall.end());
    std::sort(cpu.begin(), cpu.end());
    std::printf("estimate, preset a (%zu points): median %.1f ms wall, %.1f ms CPU over %d runs\n", in.radius.size(),
                wall[wall.size() / 2], cpu[cpu.size() / 2], runs);
    if (!dump.empty()) {
      std::FILE* f = std::fopen(dump.c_str(), "wb");
      if (!f) return 1;
      std::fwrite(in.radius.data(), sizeof(float), in.radius.size(), f);
      std::fwrite(in.weight.data(), sizeof(float), in.weight.size(), f);
      std::fclose(f);
    }
    return 0;
  }
  std::fprintf(stderr, "usage: surfel_bench quality|speed|estimate [options]\n");
  return 2;
}
