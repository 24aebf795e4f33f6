// What `render` and `demo` share (and `animate`/`diff` will): the render options bound to a
// Scene (a --scene file first, then the command line on top), and Scene -> Image.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>

#include "app/sampling_args.h"
#include "core/io/image_io.h"
#include "core/io/scene.h"
#include "core/shade/colormap.h"
#include "core/shade/shading.h"
#include "core/geom/point_set.h"
#include "core/sample/sampler.h"
#include "gl/gl_renderer.h"
#include "raster/splatter.h"

namespace surf4::app {

// The command-line side of a Scene: raw option values and the options themselves, so that
// only options actually given override a --scene file.
struct RenderOptions {
  SamplingArgs sampling;
  std::string points, scene_file, save_scene;
  std::string angles, size, scale, center, range, background;
  int point_size = 1;
  std::string composite = "over";
  double ambient = 0.15, specular = 2.0, silhouette = 2.0, boundary = 2.0, exposure = 0.0;
  std::string boundary_distance = "embree", transfer = "atan2(y, x)", colormap = "twilight", backend = "raster";
  std::string gl_context = "osmesa";  // which GL context --backend gl draws with (not part of a Scene)

  void add_to(CLI::App& cmd);
  // Defaults, then --scene, then every option given on `cmd`. Throws UsageError.
  Scene resolve(const CLI::App& cmd) const;
  // --gl-context as a kind. Throws UsageError for an unknown name.
  GlContextKind gl_context_kind() const;
};

// Throws UsageError for anything a user can fix: names (colormap, composite, boundary mode,
// backend), ranges (size 1..16384, point size 1..16, ks/ki/kb >= 0), the transfer expression
// (ExprError propagates), a surface given zero or several ways.
void validate_scene(const Scene& scene);
// UsageError unless F is a map R4 -> R2 (what the renderer and the boundary need).
void check_surface_map(const Tape& F, const std::string& option);

// Points of a scene: read from scene.points, or sampled (sampling statistics into `stats`).
PointSet scene_points(const Scene& scene, SampleStats* stats, const std::function<void(double, const char*)>& progress);

struct RenderTimings {
  double ms_transfer = 0, ms_boundary = 0, ms_view = 0, ms_render = 0;
  std::size_t drawn = 0;
  int threads = 0;
};

// The half of a render that does not depend on the view: transfer values and their range,
// boundary distances, the splat planes, the light, the colormap and the compositing settings.
// `render` draws one view of it; `animate` draws many (so its frames are render's pixels).
struct PreparedScene {
  SplatPoints points;
  shade::Illumination light;
  const shade::Colormap* colormap = nullptr;
  double lo = 0, hi = 0;  // the transfer range mapped onto the colormap
  SplatSettings settings;

  FrameUniforms uniforms(const View& view) const;
};

// `timings` (if given) receives ms_transfer, ms_boundary and, in ms_view, the splat planes.
PreparedScene prepare_scene(const Scene& scene, const PointSet& points, Image::Format format, RenderTimings* timings = nullptr);

// Renders `points` as `scene` says, in the image format `format`; `gl_context` with backend gl
// (GlUnavailable, e.g. EGL without a GPU, becomes a UsageError).
Image render_points(const Scene& scene, const PointSet& points, Image::Format format, RenderTimings* timings,
                    GlContextKind gl_context = GlContextKind::OSMesa);

// The image metadata of a render: the command line and the scene as TOML.
ImageMetadata scene_metadata(const Scene& scene, const std::string& command_line);

// Writes `image` to `path` and, when `save_scene` is not empty, the scene to it, committed
// together (commit_all) once both are complete. Throws OutputFileError (exit status 1).
void write_outputs(const Image& image, const std::string& path, const Scene& scene, const std::string& save_scene,
                   const ImageMetadata& meta);
// The scene alone (for a command whose output is not one image), when `save_scene` is given.
void save_scene_if_asked(const Scene& scene, const std::string& save_scene);

}  // namespace surf4::app
