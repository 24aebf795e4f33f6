// `surf4 demo`: the whole gallery (docs/DESIGN.md §8) sampled and rendered with per-preset views and
// colours chosen by looking at the results, into a folder with a labelled contact sheet.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/command.h"
#include "core/scene/preset_looks.h"
#include "app/output_paths.h"
#include "app/progress.h"
#include "app/scene_render.h"
#include "core/os/atomic_file.h"
#include "core/io/oiio_module.h"
#include "core/expr/presets.h"
#include "core/util/parse_size.h"

namespace surf4::app {
namespace {

struct DemoArgs {
  std::string folder = "surf4-demo";
  std::string size = "768x768";
  int depth = 28, refine = 2, threads = 0, tile = 256, columns = 5;
  std::vector<std::string> only;
};

void run_demo(const DemoArgs& a) {
  namespace fs = std::filesystem;
  const SizeWxH size = parse_size(a.size, "--size", 1, 16384);
  const int w = size.width, h = size.height;
  std::error_code ec;
  fs::create_directories(a.folder, ec);
  if (ec) throw UsageError("cannot create folder '" + a.folder + "': " + ec.message());
  {
    std::vector<NamedPath> outputs = {{"-o", (fs::path(a.folder) / "index.png").string()}};
    for (const PresetLook& look : preset_looks()) outputs.push_back({"-o", (fs::path(a.folder) / (std::string(look.preset) + ".png")).string()});
    check_paths({}, outputs);  // a folder we cannot write is refused before the work
  }
  // OpenImageIO loads while the first surface is sampled. A module that cannot load shows when
  // the first image is written, as an ImageFileError: exit status 2, as for render and diff.
  preload_oiio_module();
  std::vector<Image> images;
  std::vector<std::string> captions;
  std::vector<std::string> paths;
  std::vector<ImageMetadata> metas;
  const auto t0 = std::chrono::steady_clock::now();
  for (const PresetLook& look : preset_looks()) {
    if (!a.only.empty() && std::find(a.only.begin(), a.only.end(), look.preset) == a.only.end()) continue;
    Scene s = look_scene(look);
    s.depth = a.depth;
    s.refine = a.refine;
    s.threads = a.threads;
    s.width = w;
    s.height = h;
    validate_scene(s);
    SampleStats st;
    PointSet points;
    {
      ProgressBar bar("sampling " + s.preset);
      points = scene_points(s, &st, [&bar](double f, const char* stage) { bar.update(f, stage); });
    }
    RenderTimings rt;
    Image im = render_points(s, points, Image::Format::RGBA8, &rt);
    const std::string path = (fs::path(a.folder) / (std::string(look.preset) + ".png")).string();
    // The surfels' radius and weight estimate is its own stage (once per point set), not the splat's.
    std::fprintf(stderr, "surf4: %-4s %8zu points, sampled in %6.0f ms, surfels estimated in %6.0f ms, rendered in %5.1f ms\n",
                 s.preset.c_str(), points.size(), st.ms_sample, rt.ms_surfel, rt.ms_render);
    images.push_back(std::move(im));
    paths.push_back(path);
    metas.push_back(scene_metadata(s, command_line(), path));
    captions.push_back(s.preset + ": " + s.transfer + ", " + s.colormap);
  }
  if (images.empty()) throw UsageError("--only: no such preset in the gallery");
  std::vector<const Image*> ptrs;
  ptrs.reserve(images.size());
  for (const Image& im : images) ptrs.push_back(&im);
  const float bg[4] = {0.08f, 0.08f, 0.08f, 1.0f};
  const Image sheet = contact_sheet(ptrs, captions, a.columns, a.tile, bg);
  const std::string index = (fs::path(a.folder) / "index.png").string();
  ImageMetadata meta;
  meta.command_line = command_line();
  // The whole gallery lands at once, after every image is made: an interrupted or failed demo
  // leaves an earlier gallery as it was and no partial one.
  std::vector<std::unique_ptr<AtomicFile>> files;
  for (std::size_t i = 0; i < images.size(); ++i) {
    files.push_back(std::make_unique<AtomicFile>(paths[i]));
    write_image(images[i], *files.back(), metas[i]);
    files.back()->close();
  }
  files.push_back(std::make_unique<AtomicFile>(index));
  write_image(sheet, *files.back(), meta);
  std::vector<AtomicFile*> all;
  all.reserve(files.size());
  for (auto& f : files) all.push_back(f.get());
  commit_all(all);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "surf4: %zu surfaces in %.1f s -> %s (contact sheet %s)\n", images.size(), s, a.folder.c_str(),
               index.c_str());
}

const CommandRegistration kDemo{{
    "demo", "render the whole gallery into a folder with a contact sheet", 70,
    [](CLI::App& cmd) {
      auto a = std::make_shared<DemoArgs>();
      cmd.description(
          "Sample and render every preset of `surf4 presets` (depth 28, 2 refinements: the paper's\n"
          "workload) with a view and colouring chosen for it and the render defaults (surfels blended by\n"
          "their weights, `--splat surfel --composite mean`), into FOLDER/<preset>.png, plus a labelled\n"
          "contact sheet FOLDER/index.png. Each image stores its scene: `surf4 render --scene` can\n"
          "reproduce it after `--save-scene`, and its metadata holds the TOML.\n"
          "  surf4 demo\n"
          "  surf4 demo -o gallery --size 1024x1024 --only a,cos");
      cmd.add_option("-o,--output", a->folder, "output folder")->capture_default_str();
      cmd.add_option("--size", a->size, "image size WxH")->capture_default_str();
      cmd.add_option("--depth", a->depth, "KD-tree depth of the sampling")->capture_default_str();
      cmd.add_option("--refine", a->refine, "refinement steps")->capture_default_str();
      cmd.add_option("--threads", a->threads, "worker threads (0 = all cores)")->capture_default_str();
      cmd.add_option("--tile", a->tile, "contact-sheet tile size in pixels")->capture_default_str()->check(CLI::Range(32, 2048));
      cmd.add_option("--columns", a->columns, "contact-sheet columns")->capture_default_str()->check(CLI::Range(1, 64));
      cmd.add_option("--only", a->only, "render only these presets (comma-separated)")->delimiter(',');
      cmd.callback([a] { run_demo(*a); });
    }}};

}  // namespace
}  // namespace surf4::app
