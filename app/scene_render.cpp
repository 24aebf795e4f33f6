// Scene resolution (defaults < the preset's look < --scene file < command line) and the program's calls into the
// render pipeline (pipeline/scene_render.cpp).
#include "app/scene_render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "app/command.h"
#include "core/boundary/nearest_point_index.h"
#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/os/atomic_file.h"
#include "core/scene/preset_looks.h"
#include "core/io/point_io.h"
#include "core/shade/colormap.h"
#include "core/util/parse_size.h"
#include "core/util/printable.h"

namespace surf4::app {

void RenderOptions::add_to(CLI::App& cmd) {
  scene_options.add_to(cmd);
  scene_options.option(scene_field::f)->excludes(scene_options.option(scene_field::preset));
  auto* sc = cmd.add_option_group("Scene", "Scene files (TOML)");
  sc->add_option("--scene", scene_file, "read every parameter from this scene file; options given here override it");
  sc->add_option("--save-scene", save_scene, "write every parameter of this render to a scene file");
  scene_options.group("image")
      ->add_option("--gl-context", gl_context, "with --backend gl: osmesa (Mesa's llvmpipe, no GPU needed) or egl (a GPU through EGL)")
      ->capture_default_str();
}

GlContextKind RenderOptions::gl_context_kind() const {
  const std::optional<GlContextKind> k = parse_gl_context(gl_context);
  if (!k) throw UsageError("--gl-context '" + printable(gl_context, 60) + "': expected " + enum_choices<GlContextKind>());
  return *k;
}

Scene RenderOptions::resolve(bool* angles_given) const {
  // The surface decides the look: the command line's when it gives one, else the file's.
  Scene probe;
  scene_options.apply(probe);
  const bool surface_given = !probe.f.empty() || !probe.preset.empty() || !probe.points.empty();
  const std::string preset = surface_given || scene_file.empty() ? probe.preset : read_scene(scene_file).preset;
  Scene base;
  constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  if (const PresetLook* look = find_preset_look(preset)) {
    base.angles = look->angles;
    base.transfer = std::string(look->transfer);
    base.colormap = std::string(look->colormap);
  } else {
    base.angles.fill(kUnset);  // marks angles that nothing sets
  }
  Scene s = scene_file.empty() ? base : read_scene(scene_file, base);
  // A scene file's point file is named relative to the scene file's folder.
  if (!scene_file.empty() && !s.points.empty() && std::filesystem::path(s.points).is_relative())
    s.points = (std::filesystem::path(scene_file).parent_path() / s.points).lexically_normal().string();
  scene_options.apply(s);
  const bool any_set = std::any_of(s.angles.begin(), s.angles.end(), [](double a) { return !std::isnan(a); });
  for (double& a : s.angles)
    if (std::isnan(a)) a = 0;  // a short --angles list: the rest are 0
  if (angles_given) *angles_given = any_set;
  return s;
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
  const SamplingArgs a = SamplingArgs::of(s);
  SampleOptions opt = a.options();
  if (progress) opt.progress = progress;
  // The boundary distance will need Embree once the points exist: it loads while they are sampled.
  if (s.boundary_distance == BoundaryMode::Embree) preload_nearest_point_index();
  return sample(a.tape(), a.box(), opt, stats);
}

SceneSurface scene_surface(const Scene& s) {
  return SceneSurface{[s] { return SamplingArgs::of(s).tape(); }, [s] { return SamplingArgs::of(s).box(); }};
}

namespace {

void note_boundary_fallback(const Scene& s) {
  if (s.boundary_distance == BoundaryMode::Embree && !s.points.empty())
    std::fprintf(stderr, "surf4: note: --points has no map F to find the boundary with; using --boundary-distance box\n");
}

}  // namespace

PreparedScene prepare_points(const Scene& s, const PointSet& points, Image::Format format, RenderTimings* timings,
                             const View* lod_view) {
  note_boundary_fallback(s);
  return prepare_scene(s, points, scene_surface(s), format, timings, nullptr, lod_view);
}

Image render_points(const Scene& s, const PointSet& points, Image::Format format, RenderTimings* timings,
                    GlContextKind gl_context, const std::function<void(const PreparedScene&, const View&)>& inspect) {
  note_boundary_fallback(s);
  return render_scene(s, points, scene_surface(s), format, timings, gl_context, inspect);
}

Image render_points(const Scene& s, PointSet&& points, Image::Format format, RenderTimings* timings,
                    GlContextKind gl_context, const std::function<void(const PreparedScene&, const View&)>& inspect) {
  note_boundary_fallback(s);
  return render_scene(s, std::move(points), scene_surface(s), format, timings, gl_context, inspect);
}

Scene scene_stored_in(const Scene& scene, const std::string& file) {
  Scene s = scene;
  if (s.points.empty()) return s;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path folder = fs::absolute(fs::path(file), ec).parent_path();
  const fs::path points = fs::absolute(fs::path(s.points), ec);
  if (ec) return s;
  const fs::path rel = points.lexically_normal().lexically_relative(folder.lexically_normal());
  if (!rel.empty()) s.points = rel.string();
  return s;
}

ImageMetadata scene_metadata(const Scene& scene, const std::string& command_line, const std::string& image_path) {
  ImageMetadata m;
  m.command_line = command_line;
  m.parameters.emplace_back("scene", scene_to_toml(image_path.empty() ? scene : scene_stored_in(scene, image_path)));
  return m;
}

void write_outputs(const Image& image, const std::string& path, const Scene& scene, const std::string& save_scene,
                   const ImageMetadata& meta, const std::vector<std::pair<std::string, std::string>>& extra) {
  std::vector<std::unique_ptr<AtomicFile>> files;
  files.push_back(std::make_unique<AtomicFile>(path));
  write_image(image, *files.back(), meta);
  if (!save_scene.empty()) {
    files.push_back(std::make_unique<AtomicFile>(save_scene));
    files.back()->write(scene_to_toml(scene_stored_in(scene, save_scene)));
  }
  for (const auto& [extra_path, bytes] : extra) {
    files.push_back(std::make_unique<AtomicFile>(extra_path));
    files.back()->write(bytes);
  }
  if (files.size() == 1) {
    files.front()->commit();
    return;
  }
  std::vector<AtomicFile*> all;
  for (const auto& f : files) all.push_back(f.get());
  commit_all(all);
}

void save_scene_if_asked(const Scene& scene, const std::string& save_scene) {
  if (!save_scene.empty()) write_scene(scene_stored_in(scene, save_scene), save_scene);
}

}  // namespace surf4::app
