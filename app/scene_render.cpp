// Scene resolution (defaults < --scene file < command line), validation, and the program's
// calls into the render pipeline (pipeline/scene_render.cpp), with its errors as UsageErrors.
#include "app/scene_render.h"

#include <cstdio>
#include <limits>

#include "app/command.h"
#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/os/atomic_file.h"
#include "core/io/point_io.h"
#include "core/shade/colormap.h"
#include "core/util/parse_size.h"
#include "core/util/printable.h"

namespace surf4::app {
namespace {

template <std::size_t N>
std::array<double, N> fixed_numbers(const std::string& text, const std::string& option, std::size_t min_count = N) {
  const std::vector<double> v = parse_numbers(text, option);
  if (v.size() < min_count || v.size() > N)
    throw UsageError(option + ": expected " + (min_count == N ? std::to_string(N) : std::to_string(min_count) + " or " + std::to_string(N)) +
                     " comma-separated numbers, got '" + text + "'");
  std::array<double, N> out{};
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i];
  if (v.size() < N) out[N - 1] = 1.0;  // background without alpha: opaque
  return out;
}

SamplingArgs sampling_of(const Scene& s) {
  SamplingArgs a;
  a.f = s.f;
  a.preset = s.preset;
  a.domain = s.domain;
  a.depth = s.depth;
  a.refine = s.refine;
  a.refine_keep = s.refine_keep;
  a.projector = s.projector;
  a.seed = s.seed;
  a.threads = s.threads;
  return a;
}

}  // namespace

void RenderOptions::add_to(CLI::App& cmd) {
  sampling.add_to(cmd, false);
  auto* src = cmd.add_option_group("Points", "Render a point file instead of sampling");
  src->add_option("--points", points, "a PLY or CSV point file with tangent frames (from `surf4 sample`)");
  auto* sc = cmd.add_option_group("Scene", "Scene files (TOML)");
  sc->add_option("--scene", scene_file, "read every parameter from this scene file; options given here override it");
  sc->add_option("--save-scene", save_scene, "write every parameter of this render to a scene file");
  auto* v = cmd.add_option_group("View", "The 4-D view (docs/DESIGN.md §5)");
  v->add_option("--angles", angles, "Euler angles th1..th6 in degrees, R = Rxy(th6)Ryz(th5)Rxy(th4)Rzw(th3)Ryz(th2)Rxy(th1) (default 0,0,0,0,0,0)");
  v->add_option("--size", size, "image size WxH (default 1024x1024)");
  v->add_option("--scale", scale, "zoom gamma (1: the screen square [-2.2,2.2]^2 fills the image); default: fit to the points");
  v->add_option("--center", center, "view centre c = x,y,z,w; default: fit to the points");
  auto* l = cmd.add_option_group("Light", "Illumination I = Ia + Is*fs*fb (docs/DESIGN.md §6)");
  l->add_option("--ambient", ambient, "Ia, the ambient term")->capture_default_str();
  l->add_option("--specular", specular, "ks, the exponent of Is = (1 - cos^2 a1 cos^2 a2)^ks (>= 0)")->capture_default_str();
  l->add_option("--silhouette", silhouette, "ki of fs = min(1, ki |det[v1 v2 r1 r2]|) (>= 0)")->capture_default_str();
  l->add_option("--boundary", boundary, "kb of fb = min(1, kb D(p)) (>= 0)")->capture_default_str();
  l->add_option("--boundary-distance", boundary_distance, "D(p): embree (distance to S on the facets of the domain), box (the paper's 2.1 - max|p_i|), or off")->capture_default_str();
  auto* c = cmd.add_option_group("Colour", "Transfer function T = g(t) (docs/DESIGN.md §7)");
  c->add_option("--transfer", transfer, "t, any expression in x y z w, e.g. atan2(y,x) or sqrt(x^2+y^2)")->capture_default_str();
  c->add_option("--colormap", colormap, "g: " + shade::colormap_names())->capture_default_str();
  c->add_option("--range", range, "lo,hi of t mapped onto the colormap (default: min,max over the points)");
  auto* im = cmd.add_option_group("Image", "Compositing and output");
  im->add_option("--point-size", point_size, "point size in pixels, 1..16")->capture_default_str();
  im->add_option("--composite", composite, "over (last point wins), add (summed, tone-mapped), max")->capture_default_str();
  im->add_option("--background", background, "background r,g,b[,a] in [0,1] (default 0,0,0,1)");
  im->add_option("--exposure", exposure, "add's tone map 1 - exp(-k sum): k (0 = automatic)")->capture_default_str();
  im->add_option("--backend", backend, "raster (the CPU splatter) or gl")->capture_default_str();
  im->add_option("--gl-context", gl_context, "with --backend gl: osmesa (Mesa's llvmpipe, no GPU needed) or egl (a GPU through EGL)")
      ->capture_default_str();
}

GlContextKind RenderOptions::gl_context_kind() const {
  const std::optional<GlContextKind> k = parse_gl_context(gl_context);
  if (!k) throw UsageError("--gl-context '" + gl_context + "': expected osmesa or egl");
  return *k;
}

Scene RenderOptions::resolve(const CLI::App& cmd) const {
  Scene s;
  if (!scene_file.empty()) {
    s = read_scene(scene_file);
  }
  auto given = [&](const char* name) { return cmd.count(name) > 0; };
  if (given("--f") || given("--preset") || given("--points")) s.f = sampling.f, s.preset = sampling.preset, s.points = points;
  if (given("--vars") && sampling.vars != 4)
    throw UsageError("--vars " + std::to_string(sampling.vars) + ": the renderer draws surfaces in R4 (--vars 4)");
  if (given("--domain")) s.domain = sampling.domain;
  if (given("--depth")) s.depth = sampling.depth;
  if (given("--refine")) s.refine = sampling.refine;
  if (given("--refine-keep")) s.refine_keep = sampling.refine_keep;
  if (given("--projector")) s.projector = sampling.projector;
  if (given("--seed")) s.seed = sampling.seed;
  if (given("--threads")) s.threads = sampling.threads;
  if (given("--angles")) s.angles = fixed_numbers<6>(angles, "--angles");
  if (given("--size")) {
    const SizeWxH wh = parse_size(size, "--size", 1, 16384);
    s.width = wh.width, s.height = wh.height;
  }
  if (given("--scale")) s.scale = fixed_numbers<1>(scale, "--scale")[0];
  if (given("--center")) s.center = fixed_numbers<4>(center, "--center");
  if (given("--ambient")) s.ambient = ambient;
  if (given("--specular")) s.specular = specular;
  if (given("--silhouette")) s.silhouette = silhouette;
  if (given("--boundary")) s.boundary = boundary;
  if (given("--boundary-distance")) s.boundary_distance = boundary_distance;
  if (given("--transfer")) s.transfer = transfer;
  if (given("--colormap")) s.colormap = colormap;
  if (given("--range")) s.range = fixed_numbers<2>(range, "--range");
  if (given("--point-size")) s.point_size = point_size;
  if (given("--composite")) s.composite = composite;
  if (given("--background")) s.background = fixed_numbers<4>(background, "--background", 3);
  if (given("--exposure")) s.exposure = exposure;
  if (given("--backend")) s.backend = backend;
  return s;
}

void validate_scene(const Scene& s) {
  const int sources = !s.f.empty() + !s.preset.empty() + !s.points.empty();
  if (sources != 1) throw UsageError("give the surface exactly one way: --f, --preset or --points");
  if (!s.preset.empty() && !find_preset(s.preset))
    throw UsageError("unknown preset '" + printable(s.preset, 60) + "' (see `surf4 presets`)");
  if (s.width < 1 || s.height < 1 || s.width > 16384 || s.height > 16384)
    throw UsageError("--size " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                     ": each side must be 1..16384 pixels");
  if (s.point_size < 1 || s.point_size > kMaxPointSize)
    throw UsageError("--point-size " + std::to_string(s.point_size) + ": must be 1..16");
  if (!parse_composite(s.composite))
    throw UsageError("--composite '" + printable(s.composite, 60) + "': expected over, add or max");
  if (!shade::find_colormap(s.colormap))
    throw UsageError("--colormap '" + printable(s.colormap, 60) + "': unknown colormap (available: " + shade::colormap_names() + ")");
  if (s.boundary_distance != "embree" && s.boundary_distance != "box" && s.boundary_distance != "off")
    throw UsageError("--boundary-distance '" + printable(s.boundary_distance, 60) + "': expected embree, box or off");
  if (!parse_backend(s.backend)) throw UsageError("--backend '" + printable(s.backend, 60) + "': expected raster or gl");
  auto check = [](double v, const char* name, bool nonnegative) {
    if (!std::isfinite(v) || (nonnegative && v < 0))
      throw UsageError(std::string(name) + ": must be a " + (nonnegative ? "non-negative " : "") + "finite number");
  };
  check(s.ambient, "--ambient", false);
  check(s.specular, "--specular", true);
  check(s.silhouette, "--silhouette", true);
  check(s.boundary, "--boundary", true);
  check(s.exposure, "--exposure", true);
  if (s.scale && !(*s.scale > 0)) throw UsageError("--scale: must be positive");
  if (s.range && !((*s.range)[0] < (*s.range)[1])) throw UsageError("--range lo,hi: needs lo < hi");
  for (double b : s.background)
    if (!(b >= 0 && b <= 1)) throw UsageError("--background: channels must lie in [0, 1]");
  compile_scalar(s.transfer, 4);  // throws ExprError (exit 2) naming the column
  if (!s.f.empty()) check_surface_map(compile_map(s.f, 4), "--f");
}

void check_surface_map(const Tape& F, const std::string& option) {
  if (F.num_vars != 4 || F.num_outputs() != 2)
    throw UsageError(option + ": the renderer draws surfaces in R4, so F needs 2 components in x y z w (\"F1, F2\"); this one has " +
                     std::to_string(F.num_outputs()) + (F.num_outputs() == 1 ? " (its zero set is a 3-manifold)" : "") +
                     " - `surf4 sample` takes other shapes");
}

PointSet scene_points(const Scene& s, SampleStats* stats, const std::function<void(double, const char*)>& progress) {
  if (!s.points.empty()) {
    PointSet ps;
    try {
      ps = read_points(s.points);
    } catch (const PointFileError& e) {
      throw UsageError(e.what());
    }
    if (ps.dim != 4 || ps.tangent_dim != 2)
      throw UsageError("--points '" + s.points + "': the renderer needs points in R4 with two tangent vectors (x y z w t1x..t2w); this file has " +
                       std::to_string(ps.dim) + " coordinates and " + std::to_string(ps.tangent_dim) + " tangent vectors");
    return ps;
  }
  const SamplingArgs a = sampling_of(s);
  SampleOptions opt = a.options();
  if (progress) opt.progress = progress;
  return sample(a.tape(), a.box(), opt, stats);
}

SceneSurface scene_surface(const Scene& s) {
  return SceneSurface{[s] { return sampling_of(s).tape(); }, [s] { return sampling_of(s).box(); }};
}

namespace {

void note_boundary_fallback(const Scene& s) {
  if (s.boundary_distance == "embree" && !s.points.empty())
    std::fprintf(stderr, "surf4: note: --points has no map F to find the boundary with; using --boundary-distance box\n");
}

}  // namespace

PreparedScene prepare_points(const Scene& s, const PointSet& points, Image::Format format, RenderTimings* timings) {
  note_boundary_fallback(s);
  return prepare_scene(s, points, scene_surface(s), format, timings);
}

Image render_points(const Scene& s, const PointSet& points, Image::Format format, RenderTimings* timings,
                    GlContextKind gl_context) {
  note_boundary_fallback(s);
  return render_scene(s, points, scene_surface(s), format, timings, gl_context);
}

ImageMetadata scene_metadata(const Scene& scene, const std::string& command_line) {
  ImageMetadata m;
  m.command_line = command_line;
  m.parameters.emplace_back("scene", scene_to_toml(scene));
  return m;
}

void write_outputs(const Image& image, const std::string& path, const Scene& scene, const std::string& save_scene,
                   const ImageMetadata& meta) {
  AtomicFile out(path);
  write_image(image, out, meta);
  if (save_scene.empty()) {
    out.commit();
    return;
  }
  AtomicFile scene_file(save_scene);
  scene_file.write(scene_to_toml(scene));
  commit_all({&out, &scene_file});
}

void save_scene_if_asked(const Scene& scene, const std::string& save_scene) {
  if (!save_scene.empty()) write_scene(scene, save_scene);
}

}  // namespace surf4::app
