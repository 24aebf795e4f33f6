// Scene -> image: points -> transfer values and boundary distances (prepare_scene) -> view ->
// renderer -> image.
#include "pipeline/scene_render.h"

#include <chrono>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/boundary/boundary_distance.h"
#include "core/expr/compile.h"
#include "core/expr/complex.h"
#include "core/geom/bulk_allocator.h"
#include "core/render/surfel_lod.h"
#include "core/shade/domain_colouring.h"
#include "core/shade/point_attributes.h"

namespace surf4 {
namespace {

double elapsed_ms(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

PreparedScene prepare_scene(const Scene& s, const PointSet& points, const SceneSurface& surface, Image::Format format,
                            RenderTimings* timings, PointSet* consume, const View* lod_view) {
  PreparedScene p;
  auto t0 = std::chrono::steady_clock::now();
  BulkVector<float> tv;
  if (!s.domain_colouring.empty()) {
    tv = shade::evaluate_domain_values(compile_complex_value(s.domain_colouring), points);
    p.domain_colouring = 1.0f + static_cast<float>(s.domain_steps);
  } else {
    tv = shade::evaluate_transfer(compile_real_expression(s.transfer), points);
  }
  if (p.domain_colouring > 0.0f) {
    p.lo = 0.0, p.hi = 1.0;  // unused: the packed values carry their own colour
  } else if (s.range) {
    p.lo = (*s.range)[0], p.hi = (*s.range)[1];
  } else {
    std::tie(p.lo, p.hi) = shade::finite_range(tv);
  }
  if (timings) timings->ms_transfer = elapsed_ms(t0);

  // Boundary distances: of every point, or with the level of detail of the kept points only
  // (below, once they are chosen).
  BulkVector<float> d;
  BoundaryMode mode = s.boundary_distance;
  // A point file carries no map, and Embree's boundary needs F on the facets of Ω.
  if (mode == BoundaryMode::Embree && !s.points.empty()) mode = BoundaryMode::Box;
  // The boundary's index is built here; its distances are computed below, once it is known
  // which points need them.
  std::optional<BoundaryDistance> bd;
  double ms_build = 0;
  if (mode == BoundaryMode::Embree) {
    const auto tb = std::chrono::steady_clock::now();
    BoundaryOptions opt;
    opt.threads = s.threads;
    opt.seed = s.seed;
    bd.emplace(BoundaryDistance::build(surface.map(), surface.domain(), opt));
    ms_build = elapsed_ms(tb);
  }
  auto boundary = [&](std::span<const uint32_t> only, bool all) {
    const auto tb = std::chrono::steady_clock::now();
    if (mode == BoundaryMode::Box) {
      d = shade::box_boundary_distance(points, surface.domain());
    } else if (bd) {
      d.resize(points.size());
      // Beyond 1/kb, fb = 1 whatever D is: the search stops there (a hair beyond, so that
      // kb·D rounds to >= 1 rather than just under it).
      const double radius = s.boundary > 0 ? 1.0001 / s.boundary : std::numeric_limits<double>::infinity();
      if (all) bd->distances(points, radius, d.data());
      else bd->distances(points, only, radius, d.data());
    }
    if (timings) timings->ms_boundary = ms_build + elapsed_ms(tb);
  };

  t0 = std::chrono::steady_clock::now();
  // Surfels show the sampled piece S ∩ Ω: the points refinement moved beyond the domain are left
  // out (core/render/splat_points.h). A point file's domain is unknown, so its points all stay;
  // point splats keep the paper's rendering of every point.
  const bool clip = s.splat == SplatMode::Surfel && s.points.empty() && surface.domain;
  const Box domain = clip ? surface.domain() : Box{};
  if (lod_view && s.splat == SplatMode::Surfel && s.surfel_lod) {
    // The level of detail chooses its points by their positions: the boundary distances and the
    // other planes are made for the kept points only (the same points, planes and footprints as
    // thin_surfels').
    // The position planes (and the clipped points' record indices) live only until the
    // selection is made: their memory then holds the boundary distances and the kept set's
    // planes, which is where a render's memory peaks.
    double ms_planes = 0;
    LodSelection sel;
    {
      BulkVector<uint32_t> source;
      const SplatPoints positions = make_position_planes(points, clip ? &domain : nullptr, clip ? &source : nullptr);
      ms_planes = elapsed_ms(t0);
      const auto t1 = std::chrono::steady_clock::now();
      sel = lod_selection(positions, lod_cell_side(positions, world_per_pixel(*lod_view)));
      if (timings) timings->ms_lod = elapsed_ms(t1), timings->lod_points = sel.kept.size();
      // The kept points' indices among the clipped ones, as indices of the records.
      if (clip)
        for (uint32_t& i : sel.kept) i = source[i];
    }
    boundary(sel.kept, false);
    const auto t2 = std::chrono::steady_clock::now();
    const bool own_radii = !points.radius.empty();  // (before `consume` empties the points)
    p.points = make_splat_points(points, tv, d, sel.kept, consume);
    set_lod_footprints(p.points, sel, own_radii);
    ms_planes += elapsed_ms(t2);
    if (timings) timings->ms_view = ms_planes;
  } else {
    boundary({}, true);
    t0 = std::chrono::steady_clock::now();
    p.points = make_splat_points(points, tv, d, clip ? &domain : nullptr, consume);
    if (timings) timings->ms_view = elapsed_ms(t0);  // render_scene adds the view's own time
  }

  p.light = shade::Illumination{s.ambient, s.specular, s.silhouette, s.boundary};
  p.colormap = shade::find_colormap(s.colormap);
  if (!p.colormap) throw SceneError("unknown colormap '" + s.colormap + "'");
  p.settings.composite = s.composite;
  p.settings.splat = s.splat;
  p.settings.surfel_scale = static_cast<float>(s.surfel_scale);
  p.settings.point_size = s.point_size;
  for (int c = 0; c < 4; ++c) p.settings.background[c] = static_cast<float>(s.background[c]);
  p.settings.format = format;
  p.settings.exposure = static_cast<float>(s.exposure);
  return p;
}

FrameUniforms PreparedScene::uniforms(const View& view) const {
  FrameUniforms u = frame_uniforms(view, light, *colormap, lo, hi);
  u.shading.domain_colouring = domain_colouring;
  return u;
}

OverlayRequest overlay_request(const Scene& s, const PreparedScene& prepared) {
  OverlayRequest r;
  r.colorbar = s.colorbar;
  r.axes = s.axes;
  r.colormap = prepared.colormap;
  r.lo = prepared.lo, r.hi = prepared.hi;
  r.transfer = s.transfer;
  return r;
}

View scene_view(const Scene& s, const PointSet& points) {
  ViewSpec spec;
  spec.angles_deg = s.angles;
  spec.width = s.width;
  spec.height = s.height;
  spec.fit = !s.scale && !s.center;
  spec.scale = s.scale.value_or(1.0);
  spec.center = s.center.value_or(Vec4d{});
  return resolve_view(spec, &points);
}

namespace {

// render_scene with the points released (when `owned`) as soon as the planes and the view exist.
Image render_prepared(const Scene& s, const PointSet& points, PointSet* owned, const SceneSurface& surface,
                      Image::Format format, RenderTimings* timings, GlContextKind gl_context,
                      const std::function<void(const PreparedScene&, const View&)>& inspect) {
  RenderTimings t;
  // The view first: an owned point set is consumed by the splat planes (prepare_scene).
  auto t0 = std::chrono::steady_clock::now();
  const View view = scene_view(s, points);
  const double ms_view = elapsed_ms(t0);
  // With surfels, thinned to the view's level of detail as the planes are made.
  PreparedScene prepared = prepare_scene(s, points, surface, format, &t, owned, &view);
  t0 = std::chrono::steady_clock::now();
  const FrameUniforms u = prepared.uniforms(view);
  t.ms_view += ms_view + elapsed_ms(t0);
  if (owned) {
    *owned = PointSet{};
    // With a level of detail the records' pages are still faulted in (make_splat_points of a
    // subset keeps them): the store keeps them for the frame's arrays, which then fault 84 MB
    // fewer fresh pages for preset a. Without one the records were released as the planes read
    // them, and the freed blocks go back to the system: the frame's arrays are fresh, and the
    // peak is 13 MB lower than with the store's fragments reused (bench/RESULTS.md).
    if (t.lod_points == 0) bulk_block_release_cache();
  }

  const std::unique_ptr<Renderer> renderer = make_renderer(s.backend, gl_context, s.threads);
  SplatStats st;
  t0 = std::chrono::steady_clock::now();
  Image image = renderer->render(prepared.points, u, prepared.settings, &st);
  t.ms_surfel = st.ms_surfel_inputs;
  t.ms_render = elapsed_ms(t0) - t.ms_surfel;
  t.threads = renderer->threads();
  t.drawn = st.drawn;
  t.overlays = draw_overlays(image, overlay_request(s, prepared), view);
  if (timings) *timings = t;
  if (inspect) inspect(prepared, view);
  return image;
}

}  // namespace

Image render_scene(const Scene& s, const PointSet& points, const SceneSurface& surface, Image::Format format,
                   RenderTimings* timings, GlContextKind gl_context,
                   const std::function<void(const PreparedScene&, const View&)>& inspect) {
  return render_prepared(s, points, nullptr, surface, format, timings, gl_context, inspect);
}

Image render_scene(const Scene& s, PointSet&& points, const SceneSurface& surface, Image::Format format,
                   RenderTimings* timings, GlContextKind gl_context,
                   const std::function<void(const PreparedScene&, const View&)>& inspect) {
  return render_prepared(s, points, &points, surface, format, timings, gl_context, inspect);
}

}  // namespace surf4
