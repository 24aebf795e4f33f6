// The command-line side of a render, shared by `render`, `animate`, `diff` and `demo`: the
// render options bound to a Scene (a --scene file first, then the command line on top), their
// validation, and the calls into the library's pipeline (pipeline/scene_render.h).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "app/sampling_args.h"
#include "app/scene_options.h"
#include "core/io/image_io.h"
#include "core/scene/scene.h"
#include "core/shade/colormap.h"
#include "core/shade/shading.h"
#include "core/geom/point_set.h"
#include "core/sample/sampler.h"
#include "gl/gl_renderer.h"
#include "gl/renderer_factory.h"
#include "pipeline/scene_render.h"

namespace surf4::app {

// The command-line side of a Scene: the schema's options (app/scene_options.h), the scene
// files, and the GL context, which is a choice of machine rather than part of the picture.
struct RenderOptions {
  SceneOptions scene_options;
  std::string scene_file, save_scene;
  std::string gl_context = "osmesa";

  void add_to(CLI::App& cmd);
  // Defaults, then the look of the scene's preset (its angles, transfer and colormap,
  // core/scene/preset_looks.h), then the keys of --scene, then every option given on the
  // command line. `angles_given` (if given) says whether any of these set the angles: when
  // none did (a map or point file without a look), the angles are 0 and the caller may choose
  // an automatic view (pipeline/auto_view.h). Throws UsageError.
  Scene resolve(bool* angles_given = nullptr) const;
  // --gl-context as a kind. Throws UsageError for an unknown name.
  GlContextKind gl_context_kind() const;
};

// Points of a scene: read from scene.points, or sampled (sampling statistics into `stats`).
PointSet scene_points(const Scene& scene, SampleStats* stats, const std::function<void(double, const char*)>& progress);

// The library's map and domain of a scene (pipeline/scene_render.h), through the sampling
// options, so that a bad --domain or map is a UsageError when the boundary distance needs it.
SceneSurface scene_surface(const Scene& scene);

// The program's side of pipeline/scene_render.h's prepare_scene: the note when a point file's
// embree boundary distance falls back to box. `lod_view` as prepare_scene's.
PreparedScene prepare_points(const Scene& scene, const PointSet& points, Image::Format format,
                             RenderTimings* timings = nullptr, const View* lod_view = nullptr);

// Renders `points` as `scene` says (pipeline/scene_render.h's render_scene), in the image
// format `format`; `gl_context` with backend gl (GlUnavailable, e.g. EGL without a GPU,
// becomes a UsageError).
Image render_points(const Scene& scene, const PointSet& points, Image::Format format, RenderTimings* timings,
                    GlContextKind gl_context = GlContextKind::OSMesa,
                    const std::function<void(const PreparedScene&, const View&)>& inspect = {});
// The same for points the caller gives up (released before the render; render_scene's overload).
Image render_points(const Scene& scene, PointSet&& points, Image::Format format, RenderTimings* timings,
                    GlContextKind gl_context = GlContextKind::OSMesa,
                    const std::function<void(const PreparedScene&, const View&)>& inspect = {});

// `scene` as stored in `file` (a scene file, or an image that holds it): its point file named
// relative to the folder of `file`, which is how RenderOptions::resolve reads it back.
Scene scene_stored_in(const Scene& scene, const std::string& file);

// The image metadata of a render: the command line and the scene as TOML (its point file
// relative to `image_path`'s folder when that is given).
ImageMetadata scene_metadata(const Scene& scene, const std::string& command_line, const std::string& image_path = "");

// Writes `image` to `path` and, when `save_scene` is not empty, the scene to it (its point
// file relative to it), committed
// together (commit_all) once both are complete. Throws OutputFileError (exit status 1).
// `extra` files (path, bytes: a --export-3d cloud) land with them.
void write_outputs(const Image& image, const std::string& path, const Scene& scene, const std::string& save_scene,
                   const ImageMetadata& meta, const std::vector<std::pair<std::string, std::string>>& extra = {});
// The scene alone (for a command whose output is not one image), when `save_scene` is given.
void save_scene_if_asked(const Scene& scene, const std::string& save_scene);

}  // namespace surf4::app
