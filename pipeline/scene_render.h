// A Scene rendered as a library: the points' view-independent half (transfer values, boundary
// distances, splat planes, light, colormap, compositing) prepared once, then any number of
// views drawn by either backend. `surf4 render`, `animate`, `diff` and `demo`, the
// backend-independent tests and the benchmarks all draw through here. It sees every backend
// (through gl/renderer_factory.h) and the boundary-distance module, so it sits above both.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "core/expr/tape.h"
#include "core/geom/box.h"
#include "core/geom/point_set.h"
#include "core/io/image_io.h"
#include "core/scene/scene.h"
#include "core/render/frame.h"
#include "core/render/splat_points.h"
#include "core/shade/colormap.h"
#include "core/shade/shading.h"
#include "core/view/view.h"
#include "gl/renderer_factory.h"
#include "pipeline/overlay.h"

namespace surf4 {

// Where a scene's map F and domain Ω come from when the boundary distance needs them. They are
// asked for only then, so a scene that never needs them never parses them (the program's
// versions report errors as usage errors).
struct SceneSurface {
  std::function<Tape()> map;     // F: R4 -> R2 (the embree boundary distance)
  std::function<Box()> domain;   // Ω (the embree and box boundary distances)
};

struct RenderTimings {
  double ms_transfer = 0, ms_boundary = 0, ms_view = 0, ms_render = 0;
  double ms_surfel = 0;  // the surfel radii and weights, estimated inside the render (not in ms_render)
  double ms_lod = 0;     // thinning the surfels to the image's level of detail (prepare_scene's lod_view)
  std::size_t lod_points = 0;  // the points the surfels were thinned to (0: not thinned)
  std::size_t drawn = 0;
  int threads = 0;
  std::vector<OverlayBox> overlays;  // where --colorbar and --axes drew (pipeline/overlay.h)
};

// The half of a render that does not depend on the view. `render_scene` draws one view of it;
// an animation draws many (so its frames are a render's pixels).
struct PreparedScene {
  SplatPoints points;
  shade::Illumination light;
  const shade::Colormap* colormap = nullptr;
  double lo = 0, hi = 0;  // the transfer range mapped onto the colormap
  float domain_colouring = 0;  // Surf4Shading::domain_colouring: 0, or 1 + argument steps
  SplatSettings settings;

  FrameUniforms uniforms(const View& view) const;
};

// `scene` must be valid (names, ranges and the transfer expression checked). A scene whose
// points come from a file has no map: its embree boundary distance falls back to box.
// `timings` (if given) receives ms_transfer, ms_boundary and, in ms_view, the splat planes.
// `consume` (== &points, if given): the points are released as the planes take them and left
// empty (make_splat_points), for a caller that needs them no more.
// `lod_view` (if given): a scene that draws surfels with surfel_lod on is thinned to the level of
// detail of images of that view's pixel size (core/render/surfel_lod.h) as its planes are made:
// thin_surfels' points, planes and footprints, without the planes of the points it leaves out.
// The grid is axis-aligned in R4, so the thinned set serves every rotation at that scale and
// image size (an animation's frames). `timings` then also receives ms_lod and lod_points.
PreparedScene prepare_scene(const Scene& scene, const PointSet& points, const SceneSurface& surface, Image::Format format,
                            RenderTimings* timings = nullptr, PointSet* consume = nullptr,
                            const View* lod_view = nullptr);

// What the scene's colorbar and axes fields ask draw_overlays for.
OverlayRequest overlay_request(const Scene& scene, const PreparedScene& prepared);

// The scene's view of `points`: its angles and size, fitted to the points unless it gives a
// scale or a centre.
View scene_view(const Scene& scene, const PointSet& points);

// Renders `points` as `scene` says (with its colour bar and axes), in the image format `format`, with the scene's backend
// (`gl_context` for gl; GlUnavailable when that context cannot exist here). The backend's
// context and shaders are made outside ms_render.
// `inspect` (if given) is called with the prepared scene and the view once the image is drawn
// (the 3-D export of pipeline/view_export.h, the picture aids).
Image render_scene(const Scene& scene, const PointSet& points, const SceneSurface& surface, Image::Format format,
                   RenderTimings* timings = nullptr, GlContextKind gl_context = GlContextKind::OSMesa,
                   const std::function<void(const PreparedScene&, const View&)>& inspect = {});
// The same for a point set the caller gives up: it is released once the splat planes and the
// view are made, before the render, so that the points are in memory once, not twice (the
// planes and the point set are each about 50 bytes a point).
Image render_scene(const Scene& scene, PointSet&& points, const SceneSurface& surface, Image::Format format,
                   RenderTimings* timings = nullptr, GlContextKind gl_context = GlContextKind::OSMesa,
                   const std::function<void(const PreparedScene&, const View&)>& inspect = {});

}  // namespace surf4
