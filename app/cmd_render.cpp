// `surf4 render`: sample (or read) S, shade and splat it, write PNG/EXR/TIFF (docs/DESIGN.md §9).
#include <algorithm>
#include <chrono>
#include <cctype>
#include <cstdio>
#include <optional>
#include <utility>

#include "app/command.h"
#include "app/json_writer.h"
#include "app/output_paths.h"
#include "app/process_clock.h"
#include "app/progress.h"
#include "app/scene_render.h"
#include "core/io/oiio_module.h"
#include "core/util/timing.h"
#include "core/util/printable.h"
#include "pipeline/auto_view.h"
#include "pipeline/view_export.h"

namespace surf4::app {
namespace {

struct RenderArgs {
  RenderOptions options;
  std::string output;
  std::string export_3d, export_3d_depth = "z";
  bool stats = false;
};

bool ends_with_ply(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".ply";
}

void run_render(const RenderArgs& a) {
  bool angles_given = true;
  Scene scene = a.options.resolve(&angles_given);
  validate_scene(scene);
  const GlContextKind gl_context = a.options.gl_context_kind();
  // Refuse colliding names and an unknown format before any work is done.
  const std::optional<ExportDepth> export_depth = parse_export_depth(a.export_3d_depth);
  if (!export_depth) throw UsageError("--export-3d-depth '" + printable(a.export_3d_depth, 20) + "': expected z or w");
  if (!a.export_3d.empty() && !ends_with_ply(a.export_3d))
    throw UsageError("--export-3d '" + printable(a.export_3d, 200) + "': the 3-D view is written as PLY; name a .ply file");
  check_paths({{"--points", scene.points}, {"--scene", a.options.scene_file}},
              {{"-o", a.output}, {"--save-scene", a.options.save_scene}, {"--export-3d", a.export_3d}});
  if (scene.colorbar || scene.axes) (void)overlay_font_path();  // a missing font: refused now
  const Image::Format format = prepare_image_output(a.output);  // OpenImageIO loads while S is sampled

  SampleStats st;
  PointSet points;
  const double ms_setup = ms_since(process_start());
  const auto t_points = std::chrono::steady_clock::now();
  {
    ProgressBar bar("sampling");
    points = scene_points(scene, &st, [&bar](double f, const char* stage) { bar.update(f, stage); });
    bar.finish();
  }
  const bool points_sampled = scene.points.empty();
  if (points.empty()) std::fprintf(stderr, "surf4: warning: no points to render (the image is background only)\n");
  // Sampling, or reading --points (whose time is then ms_sample's: the points' own stage).
  const double ms_points = ms_since(t_points);
  // A surface with no look and no --angles: the view under which it covers the most of the
  // image, which the scene (metadata, --save-scene) and --stats then carry.
  std::optional<AutoView> auto_view;
  const auto t_auto_view = std::chrono::steady_clock::now();
  if (!angles_given && !points.empty()) {
    auto_view = choose_auto_view(points);
    scene.angles = auto_view->angles;
    if (!a.stats)
      std::fprintf(stderr, "surf4: automatic view --angles %s (covers %.0f%% of its square against %.0f%% at angles 0)\n",
                   field_text(scene, scene_field::angles).c_str(), 100 * auto_view->area, 100 * auto_view->area_at_zero);
  }
  const double ms_auto_view = ms_since(t_auto_view);
  RenderTimings rt;
  std::vector<std::pair<std::string, std::string>> extra;
  std::size_t exported = 0;
  auto inspect = [&](const PreparedScene& prepared, const View& view) {
    if (!a.export_3d.empty()) extra.emplace_back(a.export_3d, view_cloud_ply(prepared, view, *export_depth, &exported));
  };
  const auto t_render = std::chrono::steady_clock::now();
  // The points are given up to the render, which frees them once its planes are made.
  const std::size_t point_count = points.size();
  const Image image = render_points(scene, std::move(points), format, &rt, gl_context, inspect);
  const double ms_pipeline = ms_since(t_render);
  // The image and the scene file land together, and only now that the render succeeded (a
  // failure writes neither). No encoder (OpenImageIO's module missing, say) is an
  // ImageFileError (exit 2); a failure to write is an OutputFileError (exit 1).
  const auto t_write = std::chrono::steady_clock::now();
  write_outputs(image, a.output, scene, a.options.save_scene, scene_metadata(scene, command_line(), a.output), extra);
  // OpenImageIO's load, where the write had to wait for it (0 for PNG, which needs none).
  const double ms_load = oiio_load_times().ms_waited;
  const double ms_write = ms_since(t_write) - ms_load;
  const double ms_total = ms_since(process_start());
  if (a.stats) {
    JsonObject j;
    j.add("leaves", static_cast<double>(st.leaves));
    j.add("seeds", static_cast<double>(st.seeds));
    j.add("points", static_cast<double>(point_count));
    j.add("drawn", static_cast<double>(rt.drawn));
    if (rt.lod_points) j.add("lod_points", static_cast<double>(rt.lod_points));
    j.add("ms_explore", st.ms_explore);
    j.add("ms_seed", st.ms_seed);
    j.add("ms_refine", st.ms_refine);
    j.add("ms_sample", points_sampled ? st.ms_sample : ms_points);
    j.add("ms_transfer", rt.ms_transfer);
    j.add("ms_boundary", rt.ms_boundary);
    j.add("ms_view", rt.ms_view);
    j.add("ms_lod", rt.ms_lod);
    j.add("ms_surfel", rt.ms_surfel);
    j.add("ms_render", rt.ms_render);
    j.add("ms_setup", ms_setup);
    j.add("ms_auto_view", ms_auto_view);
    // What the render pipeline spent outside its timed stages (the image's allocation, the
    // resolve to 8 bits), and the sampler outside its own clock.
    j.add("ms_other", std::max(0.0, ms_pipeline - (rt.ms_transfer + rt.ms_boundary + rt.ms_view + rt.ms_lod + rt.ms_surfel +
                                                   rt.ms_render)) +
                          std::max(0.0, ms_points - (points_sampled ? st.ms_sample : ms_points)));
    j.add("ms_load", ms_load);
    j.add("ms_write", ms_write);
    j.add("ms_total", ms_total);
    j.add("threads", static_cast<double>(rt.threads));
    j.add("angles", std::vector<double>(scene.angles.begin(), scene.angles.end()));
    j.add_raw("auto_view", auto_view ? "true" : "false");
    if (!a.export_3d.empty()) j.add("exported", static_cast<double>(exported));
    // Each picture aid's rectangle: x, y (from the top left), width, height in pixels.
    std::string boxes = "[";
    for (const OverlayBox& b : rt.overlays)
      boxes += (boxes.size() > 1 ? ", [" : "[") + std::to_string(b.x) + ", " + std::to_string(b.y) + ", " +
               std::to_string(b.width) + ", " + std::to_string(b.height) + "]";
    j.add_raw("overlays", boxes + "]");
    std::printf("%s\n", j.str().c_str());
  } else {
    if (rt.ms_surfel > 0)
      std::fprintf(stderr, "surf4: %zu points, %zu drawn, surfel radii in %.0f ms, rendered in %.1f ms -> %s\n", point_count,
                   rt.drawn, rt.ms_surfel, rt.ms_render, a.output.c_str());
    else
      std::fprintf(stderr, "surf4: %zu points, %zu drawn, rendered in %.1f ms -> %s\n", point_count, rt.drawn, rt.ms_render,
                   a.output.c_str());
  }
}

const CommandRegistration kRender{{
    "render", "sample (or read) S and render it to PNG, EXR or TIFF", 20,
    [](CLI::App& cmd) {
      auto a = std::make_shared<RenderArgs>();
      cmd.description(
          "Render S = F^-1(0,0) with the CPU point splatter: rotate by six Euler angles, project to the\n"
          "screen plane, light with I = Ia + Is*fs*fb and colour with a transfer function.\n"
          "  surf4 render --preset a -o a.png\n"
          "  surf4 render --preset cos --transfer \"atan2(y,x)\" --colormap twilight --angles 0,30,0,20,0,0 -o cos.png\n"
          "  surf4 render --points a.ply --composite add --size 2048x2048 -o a.exr --stats");
      a->options.add_to(cmd);
      cmd.add_option("-o,--output", a->output, "output image: .png (8-bit RGBA), .exr (float RGBA) or .tif")->required();
      cmd.add_flag("--stats", a->stats, "print one JSON object of counts and timings on stdout");
      auto* hand_off = cmd.add_option_group("3-D export", "The view as a coloured point cloud for MeshLab, ParaView, Blender, CloudCompare");
      hand_off->add_option("--export-3d", a->export_3d,
                           "also write the drawn points after the view's rotation to this .ply: x, y on the screen, one hidden "
                           "axis as z, the other and the transfer value as properties 'hidden' and 't', colours as rendered");
      hand_off->add_option("--export-3d-depth", a->export_3d_depth, "the hidden axis that becomes z: z (r2) or w (r1)")
          ->capture_default_str();
      cmd.callback([a] { run_render(*a); });
    }}};

}  // namespace
}  // namespace surf4::app
