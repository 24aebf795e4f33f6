// `surf4 diff`: one scene rendered by the splatter and by GL, the amplified difference written
// with -o, and the comparison printed: mean/max error, PSNR, pixels off by > 1/255 and > 2/255.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "app/command.h"
#include "app/json_writer.h"
#include "app/output_paths.h"
#include "app/progress.h"
#include "app/scene_render.h"
#include "gl/image_diff.h"

namespace surf4::app {
namespace {

struct DiffArgs {
  RenderOptions options;
  std::string output, raster_output, gl_output;
  float gain = 32.0f;
  bool json = false, check = false;
};

// The renders are made on a background of alpha 0 (so alpha tells which pixels a point
// covered); before one is written, its uncovered pixels get the background's own alpha back.
void restore_background_alpha(Image& im, double alpha) {
  for (std::size_t p = 0; p < im.pixels(); ++p) {
    if (im.format == Image::Format::RGBA8) {
      if (im.rgba8[4 * p + 3] == 0) im.rgba8[4 * p + 3] = static_cast<uint8_t>(std::lround(alpha * 255.0));
    } else if (im.rgbaf[4 * p + 3] == 0.0f) {
      im.rgbaf[4 * p + 3] = static_cast<float>(alpha);
    }
  }
}

// An image that cannot be encoded is refused (ImageFileError, exit 2); a failure to write it
// (OutputFileError) is the machine's (exit 1).
void write_render(const Image& im, const std::string& path, const Scene& scene) {
  write_image(im, path, scene_metadata(scene, command_line()));
}

void run_diff(const DiffArgs& a, const CLI::App& cmd) {
  if (cmd.count("--backend")) throw UsageError("--backend: diff renders with both backends (raster and gl); leave it out");
  if (!(a.gain > 0.0f) || !std::isfinite(a.gain)) throw UsageError("--gain: must be a positive number");
  Scene scene = a.options.resolve();
  scene.backend = Backend::Raster;
  validate_scene(scene);
  const GlContextKind gl_context = a.options.gl_context_kind();
  // The renders take the difference image's pixel format: .png compares 8-bit images, .exr floats.
  const Image::Format format = prepare_image_output(a.output);
  if (!a.raster_output.empty()) prepare_image_output(a.raster_output);
  if (!a.gl_output.empty()) prepare_image_output(a.gl_output);
  check_paths({{"--points", scene.points}, {"--scene", a.options.scene_file}},
              {{"-o", a.output}, {"--raster-output", a.raster_output}, {"--gl-output", a.gl_output},
               {"--save-scene", a.options.save_scene}});

  SampleStats st;
  PointSet points;
  {
    ProgressBar bar("sampling");
    points = scene_points(scene, &st, [&bar](double f, const char* stage) { bar.update(f, stage); });
    bar.finish();
  }
  if (points.empty()) std::fprintf(stderr, "surf4: warning: no points to render (both images are background only)\n");

  Scene compared = scene;
  compared.background[3] = 0.0;
  RenderTimings raster_t, gl_t;
  Image raster = render_points(compared, points, format, &raster_t);
  compared.backend = Backend::Gl;
  Image gl = render_points(compared, points, format, &gl_t, gl_context);
  const ImageComparison c = compare_images(raster, gl);

  write_render(difference_image(raster, gl, a.gain), a.output, scene);
  if (!a.raster_output.empty()) {
    restore_background_alpha(raster, scene.background[3]);
    Scene s = scene;
    write_render(raster, a.raster_output, s);
  }
  if (!a.gl_output.empty()) {
    restore_background_alpha(gl, scene.background[3]);
    Scene s = scene;
    s.backend = Backend::Gl;
    write_render(gl, a.gl_output, s);
  }
  save_scene_if_asked(scene, a.options.save_scene);

  const bool pass = within(c);
  if (a.json) {
    JsonObject j;
    j.add("width", static_cast<double>(c.width));
    j.add("height", static_cast<double>(c.height));
    j.add("points", static_cast<double>(points.size()));
    j.add("mean_error", c.mean_error);
    j.add("max_error", c.max_error);
    j.add("psnr", c.psnr);
    j.add("share_over_1_255", c.share_over_1);
    j.add("share_over_2_255", c.share_over_2);
    j.add("coverage_mismatch", static_cast<double>(c.coverage_mismatch));
    j.add("lit_raster", static_cast<double>(c.lit_a));
    j.add("lit_gl", static_cast<double>(c.lit_b));
    j.add("ms_render_raster", raster_t.ms_render);
    j.add("ms_render_gl", gl_t.ms_render);
    j.add_raw("within_tolerance", pass ? "true" : "false");
    std::printf("%s\n", j.str().c_str());
  } else {
    std::printf("surf4 diff: %zu points, %dx%d, %s, point size %d\n", points.size(), c.width, c.height,
                std::string(composite_name(scene.composite)).c_str(), scene.point_size);
    std::printf("  render         raster %.1f ms, gl %.1f ms\n", raster_t.ms_render, gl_t.ms_render);
    std::printf("  mean error     %.4f/255\n", 255.0 * c.mean_error);
    std::printf("  max error      %.2f/255\n", 255.0 * c.max_error);
    if (std::isinf(c.psnr))
      std::printf("  PSNR           inf (identical colours)\n");
    else
      std::printf("  PSNR           %.2f dB\n", c.psnr);
    std::printf("  > 1/255        %.4f %% of pixels\n", 100.0 * c.share_over_1);
    std::printf("  > 2/255        %.4f %% of pixels\n", 100.0 * c.share_over_2);
    std::printf("  coverage       %zu pixels lit by one backend only (raster lit %zu, gl lit %zu)\n", c.coverage_mismatch,
                c.lit_a, c.lit_b);
    std::printf("  tolerance      %s (mean <= 0.5/255, <= 0.5 %% over 2/255, same coverage)\n", pass ? "within" : "EXCEEDED");
    std::printf("  -> %s (|raster - gl| x %g; magenta: lit by one backend only)\n", a.output.c_str(), a.gain);
  }
  if (a.check && !pass) throw std::runtime_error("diff: the backends differ by more than the tolerance");
}

const CommandRegistration kDiff{{
    "diff", "render with both backends (raster and gl) and compare the images", 25,
    [](CLI::App& cmd) {
      auto a = std::make_shared<DiffArgs>();
      cmd.description(
          "Render one scene with the CPU splatter and with OpenGL (OSMesa/llvmpipe; a GPU with --gl-context egl),\n"
          "write the amplified difference |raster - gl| x gain with -o, and print mean and max error, PSNR,\n"
          "the share of pixels differing by more than 1/255 and 2/255 (OpenImageIO's compare over r, g, b)\n"
          "and the pixels lit by one backend only. Takes render's options; .png compares 8-bit renders,\n"
          ".exr float ones.\n"
          "  surf4 diff --preset a -o diff.png\n"
          "  surf4 diff --preset c --composite add --point-size 3 --angles 30,20,40,10,25,15 -o diff.png --json");
      a->options.add_to(cmd);
      cmd.add_option("-o,--output", a->output, "the difference image: .png, .exr or .tif")->required();
      cmd.add_option("--gain", a->gain, "amplification of the difference image")->capture_default_str();
      cmd.add_option("--raster-output", a->raster_output, "also write the splatter's render here");
      cmd.add_option("--gl-output", a->gl_output, "also write GL's render here");
      cmd.add_flag("--json", a->json, "print the comparison as one JSON object on stdout");
      cmd.add_flag("--check", a->check, "exit with status 1 when the difference exceeds the GL tests' tolerance");
      CLI::App* self = &cmd;
      cmd.callback([a, self] { run_diff(*a, *self); });
    }}};

}  // namespace
}  // namespace surf4::app
