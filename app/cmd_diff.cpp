// `surf4 diff`: one scene rendered by the splatter and by GL, the amplified difference written
// with -o, and the comparison printed: mean/max error, PSNR, pixels off by > 1/255 and > 2/255.
// `surf4 diff --suite`: every scene of the two-backend suite (pipeline/backend_suite.h) on both
// backends, one line per scene, a contact sheet (-o) and a Markdown table (--report).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/command.h"
#include "app/json_writer.h"
#include "app/output_paths.h"
#include "app/progress.h"
#include "app/scene_render.h"
#include "core/os/atomic_file.h"
#include "gl/image_diff.h"
#include "gl/renderer_factory.h"
#include "pipeline/backend_suite.h"

namespace surf4::app {
namespace {

struct DiffArgs {
  RenderOptions options;
  std::string output, raster_output, gl_output;
  float gain = 32.0f;
  bool json = false, check = false;
  bool suite = false;
  std::string report;
  double gl_angle_offset = 0.0;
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
  write_image(im, path, scene_metadata(scene, command_line(), path));
}

// A render as the contact sheet shows it: every pixel opaque, the uncovered ones black.
Image opaque(Image im) {
  for (std::size_t p = 0; p < im.pixels(); ++p) {
    if (im.format == Image::Format::RGBA8)
      im.rgba8[4 * p + 3] = 255;
    else
      im.rgbaf[4 * p + 3] = 1.0f;
  }
  return im;
}

std::string suite_line(const SuiteSceneResult& r) {
  const ImageComparison& c = r.comparison;
  char b[256];
  std::snprintf(b, sizeof b, "%-26s mean %7.4f/255  >2/255 %7.3f %%  coverage %-5s  %s", r.name.c_str(), 255.0 * c.mean_error,
                100.0 * c.share_over_2, c.coverage_mismatch == 0 ? "equal" : "DIFF", r.pass ? "PASS" : "FAIL");
  return b;
}

std::string suite_report(const std::vector<SuiteSceneResult>& results, const std::string& renderer, std::size_t passed,
                         double gl_angle_offset) {
  std::string md = "# surf4 diff --suite\n\n";
  md += "GL_RENDERER: " + renderer + "\n\n";
  if (gl_angle_offset != 0.0) md += "GL drawn with its first angle turned by " + std::to_string(gl_angle_offset) + " degrees.\n\n";
  md += "Tolerance: mean absolute difference <= 0.5/255, <= 0.5 % of pixels off by > 2/255, the same pixels lit.\n\n";
  md += "| # | scene | points | mean diff (/255) | max diff (/255) | > 2/255 (%) | coverage mismatch (pixels) | result |\n";
  md += "|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < results.size(); ++i) {
    const SuiteSceneResult& r = results[i];
    const ImageComparison& c = r.comparison;
    char b[512];
    std::snprintf(b, sizeof b, "| %zu | %s | %zu | %.4f | %.2f | %.3f | %zu | %s |\n", i + 1, r.name.c_str(), r.points,
                  255.0 * c.mean_error, 255.0 * c.max_error, 100.0 * c.share_over_2, c.coverage_mismatch,
                  r.pass ? "PASS" : "FAIL");
    md += b;
  }
  md += "\n" + std::to_string(passed) + " of " + std::to_string(results.size()) + " scenes pass.\n";
  return md;
}

void run_suite(const DiffArgs& a, const CLI::App& cmd) {
  const std::set<std::string> allowed{"--suite", "--gl-context", "--output", "--report", "--gain", "--gl-angle-offset", "--help"};
  // The command's own options and those of its option groups (the scene's sections).
  std::vector<const CLI::Option*> options = cmd.get_options();
  for (const CLI::App* g : cmd.get_subcommands([](const CLI::App* sub) { return sub->get_name().empty(); }))
    for (const CLI::Option* o : g->get_options()) options.push_back(o);
  for (const CLI::Option* o : options) {
    if (o->count() == 0) continue;
    const std::string name = o->get_lnames().empty() ? "-" + o->get_snames().front() : "--" + o->get_lnames().front();
    if (allowed.count(name)) continue;
    throw UsageError(name + ": --suite renders the suite's own scenes; it takes only --gl-context, -o, --report, "
                     "--gain and --gl-angle-offset");
  }
  if (!(a.gain > 0.0f) || !std::isfinite(a.gain)) throw UsageError("--gain: must be a positive number");
  if (!std::isfinite(a.gl_angle_offset)) throw UsageError("--gl-angle-offset: must be a finite number of degrees");
  const GlContextKind gl_context = a.options.gl_context_kind();
  if (!a.output.empty()) prepare_image_output(a.output);
  check_paths({}, {{"-o", a.output}, {"--report", a.report}});

  const std::unique_ptr<Renderer> gl = make_renderer(Backend::Gl, gl_context);  // GlUnavailable: exit 2
  const std::string renderer = gl->description();
  std::printf("surf4 diff --suite: the splatter against %s\n", renderer.c_str());
  if (a.gl_angle_offset != 0.0)
    std::printf("  (GL drawn with its first angle turned by %g degrees: every scene should fail)\n", a.gl_angle_offset);
  std::fflush(stdout);
  const std::vector<SuiteSceneResult> results = run_backend_suite(*gl, a.gl_angle_offset, [](const SuiteSceneResult& r) {
    std::printf("  %s\n", suite_line(r).c_str());
    std::fflush(stdout);
  });
  std::size_t passed = 0;
  for (const SuiteSceneResult& r : results) passed += r.pass;

  if (!a.output.empty()) {
    std::vector<Image> cells;
    std::vector<std::string> captions;
    cells.reserve(3 * results.size());
    for (std::size_t i = 0; i < results.size(); ++i) {
      const SuiteSceneResult& r = results[i];
      cells.push_back(opaque(r.raster));
      cells.push_back(opaque(r.gl));
      cells.push_back(difference_image(r.raster, r.gl, a.gain));
      captions.push_back(std::to_string(i + 1) + " " + r.name);
      captions.push_back(std::string("gl ") + (r.pass ? "PASS" : "FAIL"));
      char b[64];
      std::snprintf(b, sizeof b, "diff x%g, mean %.3f", a.gain, 255.0 * r.comparison.mean_error);
      captions.push_back(b);
    }
    std::vector<const Image*> ptrs;
    for (const Image& im : cells) ptrs.push_back(&im);
    const float bg[4] = {0.08f, 0.08f, 0.08f, 1.0f};
    ImageMetadata meta;
    meta.command_line = command_line();
    meta.parameters.push_back({"gl_renderer", renderer});
    write_image(contact_sheet(ptrs, captions, 6, 160, bg), a.output, meta);
  }
  if (!a.report.empty()) write_file_atomically(a.report, suite_report(results, renderer, passed, a.gl_angle_offset));

  std::printf("surf4 diff --suite: %zu of %zu scenes pass (mean <= 0.5/255, <= 0.5 %% over 2/255, same coverage)\n", passed,
              results.size());
  std::printf("  GL_RENDERER    %s\n", renderer.c_str());
  if (!a.output.empty()) std::printf("  -> %s (per scene: splatter, GL, |raster - gl| x %g; magenta: lit by one only)\n", a.output.c_str(), a.gain);
  if (!a.report.empty()) std::printf("  -> %s\n", a.report.c_str());
  if (passed != results.size())
    throw std::runtime_error("diff --suite: " + std::to_string(results.size() - passed) + " of " + std::to_string(results.size()) +
                             " scenes differ by more than the tolerance on " + renderer);
}

void run_diff(const DiffArgs& a, const CLI::App& cmd) {
  if (a.suite) return run_suite(a, cmd);
  if (cmd.count("--report")) throw UsageError("--report: only with --suite (the one-scene diff prints its comparison)");
  if (cmd.count("--gl-angle-offset")) throw UsageError("--gl-angle-offset: only with --suite");
  if (a.output.empty()) throw UsageError("-o,--output is required: the difference image (.png, .exr or .tif)");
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
          "  surf4 diff --preset c --composite add --point-size 3 --angles 30,20,40,10,25,15 -o diff.png --json\n"
          "With --suite, cross-check a GL driver: every scene of the two-backend suite on both backends, one line\n"
          "per scene and a summary with GL_RENDERER; -o writes a contact sheet (splatter, GL, amplified difference),\n"
          "--report a Markdown table. Exit status 0 when every scene passes, 1 when some scene fails.\n"
          "  surf4 diff --suite --gl-context egl -o suite.png --report suite.md");
      a->options.add_to(cmd);
      cmd.add_option("-o,--output", a->output, "the difference image: .png, .exr or .tif (with --suite: the contact sheet)");
      cmd.add_option("--gain", a->gain, "amplification of the difference image")->capture_default_str();
      cmd.add_option("--raster-output", a->raster_output, "also write the splatter's render here");
      cmd.add_option("--gl-output", a->gl_output, "also write GL's render here");
      cmd.add_flag("--json", a->json, "print the comparison as one JSON object on stdout");
      cmd.add_flag("--check", a->check, "exit with status 1 when the difference exceeds the GL tests' tolerance");
      cmd.add_flag("--suite", a->suite, "run the two-backend suite's scenes instead of one scene (a GPU cross-check)");
      cmd.add_option("--report", a->report, "with --suite: write the table of results here (Markdown)");
      cmd.add_option("--gl-angle-offset", a->gl_angle_offset,
                     "with --suite: turn GL's first angle by this many degrees in every scene (a wrong GL, to see the check fail)");
      CLI::App* self = &cmd;
      cmd.callback([a, self] { run_diff(*a, *self); });
    }}};

}  // namespace
}  // namespace surf4::app
