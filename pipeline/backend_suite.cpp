#include "pipeline/backend_suite.h"

#include <memory>

#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/geom/box.h"
#include "core/sample/sampler.h"
#include "gl/renderer_factory.h"
#include "pipeline/scene_render.h"

namespace surf4 {
namespace {

shade::Illumination light(double ia, double ks, double ki, double kb) { return shade::Illumination{ia, ks, ki, kb}; }

Box suite_domain() { return Box::cube(4, -2, 2); }

}  // namespace

std::vector<BackendScene> backend_suite() {
  std::vector<BackendScene> s;
  auto add = [&](BackendScene scene) { s.push_back(std::move(scene)); };
  add({.name = "a_over_size1"});
  add({.name = "a_over_size3", .point_size = 3});
  add({.name = "a_add_size1", .composite = Composite::Add});
  add({.name = "a_max_size3", .composite = Composite::Max, .point_size = 3});
  add({.name = "a_over_size2", .point_size = 2});
  // Without boundary (D = none, fb = 1), presets with other shapes.
  add({.name = "d_over_noboundary", .preset = "d", .depth = 20, .box_boundary = false});
  add({.name = "c_add_size3_noboundary", .preset = "c", .composite = Composite::Add, .point_size = 3, .box_boundary = false});
  add({.name = "b_max_size1", .preset = "b", .depth = 20, .composite = Composite::Max});
  // Non-trivial angles in every plane.
  add({.name = "f_over_wild_angles", .preset = "f", .angles = {73, -41, 12.5, 160, -95, 33.3}, .transfer = "sqrt(x^2 + y^2)", .colormap = "viridis"});
  // Each illumination term alone: I = Ia; I = Is (fs = fb = 1); I = fs (Is = 1); I = fb.
  add({.name = "term_ambient_only", .preset = "b", .light = light(0.8, 2, 0, 2)});
  add({.name = "term_specular_only", .preset = "k", .light = light(0, 3, 1e6, 0), .box_boundary = false});
  add({.name = "term_silhouette_only", .preset = "k", .light = light(0, 0, 2, 0), .box_boundary = false});
  add({.name = "term_boundary_only", .preset = "a", .light = light(0, 0, 1e6, 1.5)});
  // A cyclic colormap over a phase.
  add({.name = "e_hsv_phase", .preset = "e", .angles = {10, 50, -20, 35, 5, -60}, .transfer = "atan2(z, w)", .colormap = "hsv"});
  // Domain colouring: the enhanced phase portrait of a complex value, with and without steps.
  add({.name = "e_domain_colouring", .preset = "e", .angles = {10, 50, -20, 35, 5, -60}, .domain_colouring = "u"});
  add({.name = "c_domain_colouring_steps", .preset = "c", .composite = Composite::Add, .point_size = 2,
       .colormap = "hsv", .domain_colouring = "u*v - 0.3", .domain_steps = 8});
  // Float output (EXR): over and add without the 8-bit quantisation.
  add({.name = "fig1_over_float", .preset = "fig1", .format = Image::Format::RGBAF32});
  add({.name = "a_add_float_size3", .composite = Composite::Add, .point_size = 3, .format = Image::Format::RGBAF32});
  return s;
}

PointSet sample_suite_scene(const BackendScene& scene) {
  SampleOptions opt;
  opt.depth = scene.depth;
  return sample(compile_map(find_preset(scene.preset)->map), suite_domain(), opt);
}

const PointSet& SuiteSamples::get(const BackendScene& scene) {
  auto it = cache_.find({scene.preset, scene.depth});
  if (it == cache_.end()) it = cache_.emplace(std::make_pair(scene.preset, scene.depth), sample_suite_scene(scene)).first;
  return it->second;
}

SuiteFrame prepare_suite_frame(const BackendScene& s, const PointSet& ps) {
  Scene scene;
  scene.preset = s.preset;
  scene.depth = s.depth;
  scene.angles = s.angles;
  scene.width = scene.height = s.size;
  scene.ambient = s.light.ambient, scene.specular = s.light.specular;
  scene.silhouette = s.light.silhouette, scene.boundary = s.light.boundary;
  scene.boundary_distance = s.box_boundary ? BoundaryMode::Box : BoundaryMode::Off;
  scene.transfer = s.transfer;
  scene.colormap = s.colormap;
  scene.point_size = s.point_size;
  scene.composite = s.composite;
  scene.splat = s.splat;
  scene.background = s.background;
  scene.domain_colouring = s.domain_colouring;
  scene.domain_steps = s.domain_steps;
  const SceneSurface surface{nullptr, [] { return suite_domain(); }};
  PreparedScene prepared = prepare_scene(scene, ps, surface, s.format);
  SuiteFrame f;
  f.uniforms = prepared.uniforms(scene_view(scene, ps));
  f.points = std::move(prepared.points);
  f.settings = prepared.settings;
  return f;
}

std::vector<SuiteSceneResult> run_backend_suite(Renderer& gl, double gl_angle_offset,
                                                const std::function<void(const SuiteSceneResult&)>& progress) {
  const std::unique_ptr<Renderer> raster = make_renderer(Backend::Raster);
  SuiteSamples samples;
  std::vector<SuiteSceneResult> out;
  for (const BackendScene& scene : backend_suite()) {
    const PointSet& ps = samples.get(scene);
    SuiteSceneResult r;
    r.name = scene.name;
    const SuiteFrame f = prepare_suite_frame(scene, ps);
    r.points = f.points.count;
    r.raster = raster->render(f.points, f.uniforms, f.settings);
    if (gl_angle_offset != 0.0) {
      BackendScene turned = scene;
      turned.angles[0] += gl_angle_offset;
      const SuiteFrame g = prepare_suite_frame(turned, ps);
      r.gl = gl.render(g.points, g.uniforms, g.settings);
    } else {
      r.gl = gl.render(f.points, f.uniforms, f.settings);
    }
    r.comparison = compare_images(r.raster, r.gl);
    r.pass = within(r.comparison);
    if (progress) progress(r);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace surf4
