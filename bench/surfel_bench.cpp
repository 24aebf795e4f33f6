// Surfel splatting (docs/DESIGN.md §5, "Surfels"): image quality and frame time.
//   surfel_bench quality [--presets a,b,..] [--sizes 256,1024,2048] [--scale S] [--png DIR] [--cache DIR]
//                        [--cell PX] [--footprint F]
//     every preset at its `surf4 demo` view and default sampling (depth 28, 2 refinements),
//     point+over (the paper's splat) against surfel+mean with every point ("full") and with the
//     level of detail (the render default, core/render/surfel_lod.h; --cell and --footprint
//     override its constants): hole fraction and speckle (tests/support/image_metrics.h) per
//     image size, the points the level of detail keeps, how far its image is from the full one
//     (mean |Δ| in grey levels over the interior) and its sharpness relative to the full one
//     (mean gradient magnitude over the interior, ratio: below 1 is blurrier), as a Markdown
//     table; the last column counts only the level of detail's holes where a render at 4× the
//     size covers the pixel (up to 512²).
//   surfel_bench speed [--frames N] [--cache DIR] [--cell PX] [--footprint F] [--sizes 1024,2048]
//                      [--variants point,full,lod]
//     preset a (1.72 M points) at 1024² and 2048², 2 threads: min and median ms per warm frame of
//     point+over, surfel+mean of every point ("full"), and surfel+mean of the level of detail's
//     points ("lod", as `surf4 render` draws it: thinned once per image size, outside the timed
//     frames; thinning's own cost and the kept set's radius estimate are printed once),
//     alternating A/B rounds. --sizes and --variants pick a subset (to profile one of them).
//   surfel_bench lod [--runs N] [--cache DIR]
//     the level of detail's stages alone on preset a at 1024²: the cell side, the selection, the
//     whole thinning (medians).
//   surfel_bench estimate [--runs N] [--cache DIR] [--set lod|full] [--dump FILE]
//     the radius and weight estimate alone (surfel_inputs) on preset a, on the points a render
//     estimates (the level of detail's kept set at 1024², as `surf4 render` thins it) and on
//     every point (the full set), alternating run by run (--set: one of them): every run's wall
//     and CPU ms, then the first run's (fresh pages, as in a one-shot render) and the median of
//     the N runs after it; --dump writes each set's radii then its weights as raw floats (to
//     compare two builds bit for bit).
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
#include "core/render/surfel_lod.h"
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

// Grey level (0.299 R + 0.587 G + 0.114 B) of an RGBA8 pixel.
double grey(const Image& im, std::size_t p) {
  return 0.299 * im.rgba8[4 * p] + 0.587 * im.rgba8[4 * p + 1] + 0.114 * im.rgba8[4 * p + 2];
}

// Mean |a − b| in grey levels and the ratio of their mean gradient magnitudes (central
// differences), over the interior of b (metrics' mask).
std::pair<double, double> compare_to(const Image& a, const Image& b) {
  const int w = b.width, h = b.height;
  const std::vector<uint8_t> in = metrics::interior_mask(metrics::covered_mask(b), w, h);
  double diff = 0, ga = 0, gb = 0;
  std::size_t count = 0;
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const std::size_t p = std::size_t(y) * w + x;
      if (!in[p]) continue;
      ++count;
      diff += std::abs(grey(a, p) - grey(b, p));
      auto grad = [&](const Image& im) {
        const double gx = grey(im, p + 1) - grey(im, p - 1), gy = grey(im, p + w) - grey(im, p - w);
        return std::sqrt(gx * gx + gy * gy);
      };
      ga += grad(a), gb += grad(b);
    }
  return {count ? diff / double(count) : 0.0, gb > 0 ? ga / gb : 1.0};
}

}  // namespace

int main(int argc, char** argv) {
  std::string command = argc > 1 ? argv[1] : "quality";
  std::vector<std::string> presets;
  std::vector<int> sizes = {256, 1024, 2048};
  bool sizes_given = false;
  std::vector<std::string> variant_names = {"point", "full", "lod"};
  float scale = kDefaultSurfelScale;
  std::string png, cache;
  int frames = 15, runs = 7;
  double cell = 0, footprint = kLodFootprint, per_cell = kLodPointsPerCell;
  std::string dump, only;
  for (int i = 2; i < argc; ++i) {
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (!std::strcmp(argv[i], "--presets")) presets = split(next());
    else if (!std::strcmp(argv[i], "--sizes")) {
      sizes.clear();
      sizes_given = true;
      for (const auto& s : split(next())) sizes.push_back(std::stoi(s));
    } else if (!std::strcmp(argv[i], "--scale")) scale = std::stof(next());
    else if (!std::strcmp(argv[i], "--png")) png = next();
    else if (!std::strcmp(argv[i], "--cache")) cache = next();
    else if (!std::strcmp(argv[i], "--frames")) frames = std::stoi(next());
    else if (!std::strcmp(argv[i], "--runs")) runs = std::max(1, std::stoi(next()));
    else if (!std::strcmp(argv[i], "--dump")) dump = next();
    else if (!std::strcmp(argv[i], "--set")) only = next();
    else if (!std::strcmp(argv[i], "--cell")) cell = std::stod(next());
    else if (!std::strcmp(argv[i], "--footprint")) footprint = std::stod(next());
    else if (!std::strcmp(argv[i], "--per-cell")) per_cell = std::stod(next());
    else if (!std::strcmp(argv[i], "--variants")) variant_names = split(next());
  }
  if (presets.empty())
    for (const PresetLook& l : preset_looks()) presets.emplace_back(l.preset);

  // The level of detail's cell side: --cell pixels, or lod_cell_side's (with --per-cell).
  auto cell_side = [&](const SplatPoints& points, const View& view) {
    return cell > 0 ? cell * world_per_pixel(view) : lod_cell_side(points, world_per_pixel(view), per_cell);
  };
  auto lod_text = [&] {
    char t[96];
    if (cell > 0) std::snprintf(t, sizeof t, "cells of %.3g px, footprint %.3g", cell, footprint);
    else std::snprintf(t, sizeof t, "cells of %.3g points on average, footprint %.3g", per_cell, footprint);
    return std::string(t);
  };
  if (command == "quality") {
    std::printf("level of detail: %s\n\n", lod_text().c_str());
    std::printf("| preset | points | size | point+over holes %% | speckle | full surfel+mean holes %% | speckle | ms/frame | LOD cell px | LOD points | LOD holes %% | speckle | ms/frame | mean abs diff | sharpness | LOD holes %% under S |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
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
        const View view = scene_view(s, ps);
        const FrameUniforms u = prep.uniforms(view);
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
        auto t0 = std::chrono::steady_clock::now();
        renderer->render_into(prep.points, u, surfel, b);
        const double ms = ms_since(t0);
        const double side = cell_side(prep.points, view);
        const SplatPoints lod = thin_surfels(prep.points, side, footprint);
        Image c = renderer->render(lod, u, surfel);
        t0 = std::chrono::steady_clock::now();
        renderer->render_into(lod, u, surfel, c);
        const double ms_lod = ms_since(t0);
        const metrics::Quality qa = metrics::quality(a), qb = metrics::quality(b), qc = metrics::quality(c);
        const auto [diff, sharp] = compare_to(c, b);
        // The level of detail's holes where a render at 4× the size shows S
        // (metrics::holes_under_surface: the others are true gaps of the picture that the
        // metric's closing fills); up to 512².
        char under[32] = "—";
        if (qc.holes && size <= 512) {
          const Scene s4 = look_scene(*look, 4 * size);
          const View v4 = scene_view(s4, ps);
          const SplatPoints lod4 = thin_surfels(prep.points, cell_side(prep.points, v4), footprint);
          const Image fine = renderer->render(lod4, prep.uniforms(v4), surfel);
          std::snprintf(under, sizeof under, "%.4f",
                        100.0 * double(metrics::holes_under_surface(c, fine, 4)) / double(qc.interior));
        } else if (!qc.holes) {
          std::snprintf(under, sizeof under, "0");
        }
        std::printf("| %s | %zu | %d | %.2f | %.2f | %.4f | %.3f | %.1f | %.2f | %zu | %.4f | %.3f | %.1f | %.3f | %.3f | %s |\n",
                    name.c_str(), ps.size(), size, 100 * qa.hole_fraction, qa.speckle, 100 * qb.hole_fraction, qb.speckle,
                    ms, side / world_per_pixel(view), lod.count, 100 * qc.hole_fraction, qc.speckle, ms_lod, diff, sharp, under);
        std::fflush(stdout);
        if (!png.empty()) {
          std::filesystem::create_directories(png);
          // Opaque copies for viewing (the metrics read alpha).
          for (auto [im, tag] : {std::pair<const Image*, const char*>{&a, "point"}, {&b, "surfel"}, {&c, "lod"}}) {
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
    // One renderer per variant: a renderer keeps the radii and weights of one point set only.
    std::unique_ptr<Renderer> renderers[3];
    for (auto& r : renderers) r = make_renderer(Backend::Raster, GlContextKind::OSMesa, 2);
    std::printf("Preset a (%.2f M points), %s, A/B rounds alternating, %d frames each; level of detail: %s:\n\n",
                ps.size() / 1e6, renderers[0]->description().c_str(), frames, lod_text().c_str());
    std::printf("| size | points drawn | splat | composite | min ms | median ms | median CPU ms |\n|---|---|---|---|---|---|---|\n");
    struct Variant {
      SplatMode splat;
      Composite composite;
      bool lod;
    };
    const Variant variants[] = {{SplatMode::Point, Composite::Over, false},
                                {SplatMode::Surfel, Composite::Mean, false},
                                {SplatMode::Surfel, Composite::Mean, true}};
    bool on[3] = {false, false, false};
    for (const std::string& name : variant_names) {
      const int v = name == "point" ? 0 : name == "full" ? 1 : name == "lod" ? 2 : -1;
      if (v < 0) {
        std::fprintf(stderr, "surfel_bench speed: unknown variant '%s' (point, full, lod)\n", name.c_str());
        return 2;
      }
      on[v] = true;
    }
    if (!sizes_given) sizes = {1024, 2048};
    for (int size : sizes) {
      const View view = scene_view(look_scene(look, size), ps);
      const FrameUniforms u = prep.uniforms(view);
      // What `surf4 render` draws at this size: the thinned set, made once per image size.
      auto t0 = std::chrono::steady_clock::now();
      const double side = cell_side(prep.points, view);
      const SplatPoints lod = thin_surfels(prep.points, side, footprint);
      const double ms_thin = ms_since(t0);
      std::vector<std::vector<double>> ms(3), cpu(3);
      Image im[3];
      double ms_inputs = 0;
      auto settings = [&](int v) {
        SplatSettings st = prep.settings;
        st.splat = variants[v].splat;
        st.composite = variants[v].composite;
        st.surfel_scale = scale;
        return st;
      };
      for (int v = 0; v < 3; ++v) {
        if (!on[v]) continue;
        SplatStats stats;
        renderers[v]->render_into(variants[v].lod ? lod : prep.points, u, settings(v), im[v], &stats);  // warm-up
        if (variants[v].lod) ms_inputs = stats.ms_surfel_inputs;
      }
      for (int f = 0; f < frames; ++f)
        for (int v = 0; v < 3; ++v) {
          if (!on[v]) continue;
          const double c0 = cpu_ms();
          t0 = std::chrono::steady_clock::now();
          renderers[v]->render_into(variants[v].lod ? lod : prep.points, u, settings(v), im[v]);
          ms[v].push_back(ms_since(t0));
          cpu[v].push_back(cpu_ms() - c0);
        }
      for (int v = 0; v < 3; ++v) {
        if (!on[v]) continue;
        std::sort(ms[v].begin(), ms[v].end());
        std::sort(cpu[v].begin(), cpu[v].end());
        std::printf("| %d | %zu | %s | %s%s | %.2f | %.2f | %.2f |\n", size, variants[v].lod ? lod.count : prep.points.count,
                    std::string(splat_name(variants[v].splat)).c_str(),
                    std::string(composite_name(variants[v].composite)).c_str(), variants[v].lod ? " (LOD)" : "",
                    ms[v].front(), ms[v][ms[v].size() / 2], cpu[v][cpu[v].size() / 2]);
      }
      std::printf("\n%d²: cells of %.2f px; thinning %.1f ms (cell side and selection), the kept set's radii and weights "
                  "%.1f ms (once per image size)\n\n",
                  size, side / world_per_pixel(view), ms_thin, ms_inputs);
    }
    if (!on[1]) return 0;
    // The one-time radius estimate of every point.
    SplatPoints fresh = make_splat_points(ps, {}, {});
    const auto t0 = std::chrono::steady_clock::now();
    const SurfelInputs in = surfel_inputs(fresh);
    std::printf("Radius and weight estimate of every point (surfel_inputs, %zu points): %.0f ms\n", in.radius.size(),
                ms_since(t0));
    return 0;
  }
  if (command == "lod") {
    // The level of detail's stages alone on preset a at 1024²: the cell side, the selection and
    // the whole thinning (side given), median of --runs.
    const PointSet ps = preset_points("a", cache);
    const PresetLook& look = *find_preset_look("a");
    PreparedScene prep = prepare_scene(look_scene(look, 1024), ps, surface_of("a"), Image::Format::RGBA8);
    const double pixel = world_per_pixel(scene_view(look_scene(look, 1024), ps));
    std::vector<double> t_side, t_select, t_thin;
    double side = 0;
    std::size_t kept = 0;
    for (int r = 0; r < runs; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      side = lod_cell_side(prep.points, pixel, per_cell);
      t_side.push_back(ms_since(t0));
      t0 = std::chrono::steady_clock::now();
      kept = lod_select(prep.points, side).size();
      t_select.push_back(ms_since(t0));
      t0 = std::chrono::steady_clock::now();
      const SplatPoints thin = thin_surfels(prep.points, side, footprint);
      t_thin.push_back(ms_since(t0));
    }
    for (auto* v : {&t_side, &t_select, &t_thin}) std::sort(v->begin(), v->end());
    std::printf("preset a, 1024², %zu points -> %zu (cells of %.2f px): cell side %.1f ms, selection %.1f ms, "
                "thinning %.1f ms (medians of %d)\n",
                prep.points.count, kept, side / pixel, t_side[t_side.size() / 2], t_select[t_select.size() / 2],
                t_thin[t_thin.size() / 2], runs);
    return 0;
  }
  if (command == "estimate") {
    // What a render estimates: the level of detail's kept set of preset a at 1024² (as
    // `surf4 render --preset a` thins it), and every point of the sample (the full set).
    const PointSet ps = preset_points("a", cache);
    const PresetLook& look = *find_preset_look("a");
    PreparedScene prep = prepare_scene(look_scene(look, 1024), ps, surface_of("a"), Image::Format::RGBA8);
    const View view = scene_view(look_scene(look, 1024), ps);
    const double side = cell_side(prep.points, view);
    const SplatPoints kept = thin_surfels(prep.points, side, footprint);
    const SplatPoints full = make_splat_points(ps, {}, {});
    struct Set {
      const char* name;
      const SplatPoints* points;
      std::vector<double> wall, cpu;
      SurfelInputs in;
    };
    std::vector<Set> sets;
    if (only != "full") sets.push_back({"kept set (LOD, 1024²)", &kept, {}, {}, {}});
    if (only != "lod") sets.push_back({"full set", &full, {}, {}, {}});
    // The sets alternate run by run; the first run of each is the one a one-shot render pays
    // (its arrays' pages are fresh), the median is over the runs after it.
    for (int r = 0; r <= runs; ++r)
      for (Set& set : sets) {
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = cpu_ms();
        set.in = surfel_inputs(*set.points);
        set.wall.push_back(ms_since(t0));
        set.cpu.push_back(cpu_ms() - c0);
        std::printf("run %d, %s: %.1f ms wall, %.1f ms CPU\n", r, set.name, set.wall.back(), set.cpu.back());
      }
    for (Set& set : sets) {
      std::vector<double> wall(set.wall.begin() + 1, set.wall.end()), cpu(set.cpu.begin() + 1, set.cpu.end());
      std::sort(wall.begin(), wall.end());
      std::sort(cpu.begin(), cpu.end());
      std::printf("estimate, preset a, %s (%zu points): first run %.1f ms wall; then median %.1f ms wall, %.1f ms CPU "
                  "over %d runs\n",
                  set.name, set.in.radius.size(), set.wall.front(), wall[wall.size() / 2], cpu[cpu.size() / 2], runs);
    }
    if (!dump.empty()) {
      std::FILE* f = std::fopen(dump.c_str(), "wb");
      if (!f) return 1;
      for (const Set& set : sets) {
        std::fwrite(set.in.radius.data(), sizeof(float), set.in.radius.size(), f);
        std::fwrite(set.in.weight.data(), sizeof(float), set.in.weight.size(), f);
      }
      std::fclose(f);
    }
    return 0;
  }
  std::fprintf(stderr, "usage: surfel_bench quality|speed|lod|estimate [options]\n");
  return 2;
}
