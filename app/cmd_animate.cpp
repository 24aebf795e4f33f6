// `surf4 animate`: the kaleidoscope of paper §5.4 (docs/DESIGN.md §9): sample once, then
// render frames along a path of Euler angles at one fixed zoom, in parallel, into a GIF, an
// MP4 or images.
#include <tbb/concurrent_queue.h>
#include <tbb/info.h>
#include <tbb/parallel_pipeline.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "app/command.h"
#include "core/util/number_text.h"
#include "app/json_writer.h"
#include "app/output_paths.h"
#include "app/process_clock.h"
#include "app/progress.h"
#include "app/scene_render.h"
#include "core/io/animation_io.h"
#include "core/os/process.h"
#include "core/os/signal_cleanup.h"
#include "core/util/timing.h"
#include "core/view/path.h"
#include "core/view/view_sequence.h"
#include "gl/renderer_factory.h"

namespace surf4::app {
namespace {

using Clock = std::chrono::steady_clock;

struct AnimateArgs {
  RenderOptions options;
  std::string from, to, path, output;
  int frames = 60;
  std::string frame_range;  // "A:B": frames A..B-1 of the N
  double fps = 30.0;
  bool stats = false;
};

EulerAngles parse_angles(const std::string& text, const std::string& option) {
  const std::vector<double> v = parse_numbers(text, option);
  if (v.size() != 6)
    throw UsageError(option + ": expected 6 comma-separated angles th1..th6 in degrees, got " + std::to_string(v.size()) +
                     " in '" + text + "'");
  EulerAngles a{};
  std::copy(v.begin(), v.end(), a.begin());
  return a;
}

// "a1,..,a6; a1,..,a6; ..." -> keyframes.
std::vector<EulerAngles> parse_path(const std::string& text) {
  std::vector<EulerAngles> keys;
  std::size_t start = 0;
  while (true) {
    const std::size_t semi = text.find(';', start);
    std::string item = text.substr(start, semi == std::string::npos ? std::string::npos : semi - start);
    const auto first = item.find_first_not_of(" \t"), last = item.find_last_not_of(" \t");
    item = first == std::string::npos ? "" : item.substr(first, last - first + 1);
    if (item.empty()) {
      if (semi == std::string::npos && !keys.empty()) break;  // a trailing ';'
      throw UsageError("--path: empty keyframe in '" + text + "' (keyframes are 6 angles each, separated by ';')");
    }
    keys.push_back(parse_angles(item, "--path keyframe " + std::to_string(keys.size() + 1)));
    if (semi == std::string::npos) break;
    start = semi + 1;
  }
  if (keys.size() < 2) throw UsageError("--path: needs at least two keyframes separated by ';'");
  return keys;
}

std::string seconds_text(double s) {
  char buf[32];
  if (s < 60)
    std::snprintf(buf, sizeof buf, "%.0f s", std::ceil(s));
  else
    std::snprintf(buf, sizeof buf, "%d min %02d s", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return buf;
}

// --frame-range "A:B" of an N-frame animation: [A, B), 0 <= A < B <= N. Empty: all frames.
std::pair<int, int> parse_frame_range(const std::string& text, int frames) {
  if (text.empty()) return {0, frames};
  const std::size_t colon = text.find(':');
  auto whole = [&](const std::string& part, long long& v) {
    if (part.empty() || part.size() > 12 || part.find_first_not_of("0123456789") != std::string::npos) return false;
    v = std::stoll(part);
    return true;
  };
  long long lo = 0, hi = 0;
  if (colon == std::string::npos || !whole(text.substr(0, colon), lo) || !whole(text.substr(colon + 1), hi))
    throw UsageError("--frame-range: expected A:B, frames A..B-1 of the --frames N (0 <= A < B <= N), got '" + text + "'");
  if (lo >= hi)
    throw UsageError("--frame-range " + text + ": the range is empty (A:B holds frames A..B-1, so A must be less than B)");
  if (hi > frames)
    throw UsageError("--frame-range " + text + ": beyond the animation's " + std::to_string(frames) +
                     " frames (--frames " + std::to_string(frames) + " numbers them 0.." + std::to_string(frames - 1) + ")");
  return {static_cast<int>(lo), static_cast<int>(hi)};
}

void run_animate(const AnimateArgs& a, const CLI::App& cmd) {
  const auto t_start = Clock::now();
  Scene scene = a.options.resolve();
  validate_scene(scene);
  const GlContextKind gl_context = a.options.gl_context_kind();  // an unknown name: refused now
  if (scene.colorbar || scene.axes) (void)overlay_font_path();  // a missing font: refused now

  // Everything a user can get wrong is refused before any work is done.
  if (a.frames < 1) throw UsageError("--frames " + std::to_string(a.frames) + ": needs at least 1 frame");
  if (!(a.fps > 0) || !std::isfinite(a.fps) || a.fps > 1000) throw UsageError("--fps: must be a positive rate up to 1000");
  AnimationTarget target;
  try {
    target = animation_target(a.output);
  } catch (const AnimationFileError& e) {
    throw UsageError(std::string("-o ") + e.what());
  }
  if (target.kind == AnimationKind::Gif && a.fps > 50)
    throw UsageError("--fps " + json_number(a.fps) +
                     ": GIF delays are counted in 1/100 s and viewers slow delays under 2/100 s down to 1/10 s; use --fps 50 or less for a GIF, or write an MP4");
  if (target.kind == AnimationKind::Mp4 && find_program("ffmpeg").empty()) throw UsageError(ffmpeg_missing_message());
  // The frames this run makes: a piece [frame_lo, frame_hi) of the N-frame animation, at the view and
  // the fitted zoom of the whole, so that pieces run anywhere add up to the whole sequence.
  const auto [frame_lo, frame_hi] = parse_frame_range(a.frame_range, a.frames);
  if (!a.frame_range.empty() && target.kind != AnimationKind::Sequence)
    throw UsageError("--frame-range splits image sequences (-o frames/frame_%04d.png), not a " +
                     std::string(target.kind == AnimationKind::Gif ? "GIF" : "MP4") +
                     ": render the pieces as images, then join them (ffmpeg, gifsicle)");
  const int count = frame_hi - frame_lo;
  const bool given_path = cmd.count("--path") > 0;
  if (given_path && (cmd.count("--from") || cmd.count("--to")))
    throw UsageError("give the angles either as --from/--to or as --path keyframes, not both");
  AnglePath path = AnglePath::segment(scene.angles, scene.angles);
  if (given_path) {
    path = AnglePath::catmull_rom(parse_path(a.path));
  } else {
    if (!cmd.count("--to")) throw UsageError("animate needs --to a1..a6 (and --from, default the --angles) or --path");
    const EulerAngles from = cmd.count("--from") ? parse_angles(a.from, "--from") : scene.angles;
    path = AnglePath::segment(from, parse_angles(a.to, "--to"));
  }
  const std::vector<EulerAngles> angles = path.frames(a.frames);
  scene.angles = angles.front();
  {
    std::vector<NamedPath> outputs = {{"--save-scene", a.options.save_scene}};
    if (target.kind == AnimationKind::Sequence) {
      for (int k = frame_lo; k < frame_hi; ++k) outputs.push_back({"-o", sequence_frame_path(a.output, k), true});
    } else {
      outputs.push_back({"-o", a.output});
    }
    check_paths({{"--points", scene.points}, {"--scene", a.options.scene_file}}, outputs);
  }

  // Installed before sampling: until something is written its table is empty, so a Ctrl-C then
  // simply ends the program.
  SignalCleanup cleanup(2 * static_cast<std::size_t>(count) + 8, a.output.size() + 64);

  SampleStats st;
  PointSet points;
  const auto t_sample = Clock::now();
  {
    ProgressBar bar("sampling");
    points = scene_points(scene, &st, [&bar](double f, const char* stage) { bar.update(f, stage); });
    bar.finish();
  }
  const double ms_sample = ms_since(t_sample);
  if (points.empty()) std::fprintf(stderr, "surf4: warning: no points to render (the frames are background only)\n");

  auto t0 = Clock::now();
  SequenceFit fit;
  if (scene.scale || scene.center) {
    // As `render`: a given scale or centre switches fitting off, the other one at its default.
    fit.scale = scene.scale.value_or(1.0);
    fit.center = scene.center.value_or(Vec4d{});
  } else {
    fit = fit_sequence(angles, scene.width, scene.height, points);
  }
  // The surfels' level of detail, once for every frame: one zoom and image size hold for the
  // whole animation, and the grid does not turn with the view.
  const View lod_view = sequence_view(angles[0], scene.width, scene.height, fit);
  const PreparedScene source = prepare_points(scene, points, target.format, nullptr, &lod_view);
  const OverlayRequest aids = overlay_request(scene, source);  // --colorbar, --axes on every frame
  const double ms_prepare = ms_since(t0);

  AnimationSettings as;
  as.width = scene.width;
  as.height = scene.height;
  as.frames = count;
  as.first_frame = frame_lo;
  as.fps = a.fps;
  Scene recorded = scene;
  recorded.scale = fit.scale;
  recorded.center = fit.center;
  as.meta = scene_metadata(recorded, command_line(), a.output);
  // Each frame of a sequence records its own view: its scene renders that frame again.
  as.frame_meta = [&recorded, &angles, &a](int k) {
    Scene frame = recorded;
    frame.angles = angles[static_cast<std::size_t>(k)];
    return scene_metadata(frame, command_line(), sequence_frame_path(a.output, k));
  };
  for (int c = 0; c < 4; ++c) as.background[c] = static_cast<float>(scene.background[c]);
  std::unique_ptr<AnimationWriter> writer = open_animation(target, as, &cleanup);

  t0 = Clock::now();
  int done = 0;
  std::size_t drawn_first = 0;
  int in_flight = 1, threads = 0;
  auto progress = [&](ProgressBar& bar) {
    ++done;
    const double elapsed = ms_since(t0) / 1000.0;
    const double left = elapsed / done * (count - done);
    bar.update(static_cast<double>(done) / count,
               std::to_string(done) + "/" + std::to_string(count) + " frames, " + seconds_text(left) + " left");
  };
  // Every frame is drawn and appended, then the file is finished; on any failure the partial
  // file is removed and the error goes on (no GL context here is a usage error: GlUnavailable).
  auto abort_on_failure = [&writer](auto&& step) {
    try {
      step();
    } catch (...) {
      writer->abort();
      throw;
    }
  };
  auto write_all_frames = [&](auto&& draw_frames) {
    abort_on_failure([&] {
      draw_frames();
      writer->finish();
    });
  };
  // The first renderer is made where a failure removes the partial file (no GL context, say).
  std::unique_ptr<Renderer> first;
  abort_on_failure([&] { first = make_renderer(scene.backend, gl_context, scene.threads); });
  if (!first->concurrent_instances()) {
    // One renderer (a GL context), frames in order: the points go up once, each frame is one draw.
    write_all_frames([&] {
      ProgressBar bar("frames");
      Renderer& renderer = *first;
      renderer.upload(source.points);
      Image image;
      for (int k = frame_lo; k < frame_hi; ++k) {
        const View view = sequence_view(angles[k], scene.width, scene.height, fit);
        SplatStats ss;
        renderer.draw_into(source.uniforms(view), source.settings, image, &ss);
        draw_overlays(image, aids, view);
        if (k == frame_lo) drawn_first = ss.drawn;
        writer->append(writer->encode(image, k), k);
        progress(bar);
      }
      bar.finish();
    });
  } else {
    // Frames in flight, each with its own renderer (whose buffers it reuses): rendering and
    // encoding run in parallel, appending runs in frame order.
    const int concurrency = scene.threads > 0 ? scene.threads : tbb::info::default_concurrency();
    in_flight = std::max(1, std::min({count, std::max(2, concurrency), 4}));
    std::vector<std::unique_ptr<Renderer>> renderers;
    tbb::concurrent_queue<Renderer*> idle;  // as many tokens in flight as renderers: a pop never waits
    renderers.push_back(std::move(first));
    while (static_cast<int>(renderers.size()) < in_flight)
      renderers.push_back(make_renderer(scene.backend, gl_context, scene.threads));
    for (const auto& r : renderers) idle.push(r.get());
    struct Job {
      int k = 0;
      std::vector<uint8_t> encoded;
    };
    auto render_frame = [&](int k) {
      Renderer* sp = nullptr;
      while (!idle.try_pop(sp)) {
      }
      auto job = std::make_shared<Job>();
      job->k = k;
      try {
        const View view = sequence_view(angles[k], scene.width, scene.height, fit);
        SplatStats ss;
        Image image;
        sp->render_into(source.points, source.uniforms(view), source.settings, image, &ss);
        draw_overlays(image, aids, view);
        if (k == frame_lo) drawn_first = ss.drawn;
        job->encoded = writer->encode(image, k);
      } catch (...) {
        idle.push(sp);
        throw;
      }
      idle.push(sp);
      return job;
    };
    int next = frame_lo;
    write_all_frames([&] {
      ProgressBar bar("frames");
      tbb::parallel_pipeline(static_cast<std::size_t>(in_flight),
                             tbb::make_filter<void, int>(tbb::filter_mode::serial_in_order,
                                                         [&](tbb::flow_control& fc) -> int {
                                                           if (next >= frame_hi) {
                                                             fc.stop();
                                                             return 0;
                                                           }
                                                           return next++;
                                                         }) &
                                 tbb::make_filter<int, std::shared_ptr<Job>>(tbb::filter_mode::parallel, render_frame) &
                                 tbb::make_filter<std::shared_ptr<Job>, void>(tbb::filter_mode::serial_in_order,
                                                                              [&](const std::shared_ptr<Job>& job) {
                                                                                writer->append(std::move(job->encoded), job->k);
                                                                                progress(bar);
                                                                              }));
      bar.finish();
    });
    threads = renderers.front()->threads();
  }
  const double ms_frames = ms_since(t0);
  save_scene_if_asked(recorded, a.options.save_scene);  // last: only an animation that was made
  // The command's wall time, from the process's start as for render and sample; ms_setup is
  // the part before this command began (loading, argument parsing).
  const double ms_total = ms_since(process_start());
  const double ms_setup = ms_total - ms_since(t_start);

  if (a.stats) {
    JsonObject j;
    j.add("leaves", static_cast<double>(st.leaves));
    j.add("seeds", static_cast<double>(st.seeds));
    j.add("points", static_cast<double>(points.size()));
    j.add("frames", static_cast<double>(a.frames));
    j.add("frame_range", std::vector<double>{static_cast<double>(frame_lo), static_cast<double>(frame_hi)});
    j.add("fps", a.fps);
    j.add("scale", fit.scale);
    j.add("center", std::vector<double>(fit.center.begin(), fit.center.end()));
    j.add("first_angles", std::vector<double>(angles[frame_lo].begin(), angles[frame_lo].end()));
    j.add("last_angles", std::vector<double>(angles[frame_hi - 1].begin(), angles[frame_hi - 1].end()));
    j.add("drawn_first", static_cast<double>(drawn_first));
    j.add("ms_setup", ms_setup);
    j.add("ms_explore", st.ms_explore);
    j.add("ms_seed", st.ms_seed);
    j.add("ms_refine", st.ms_refine);
    j.add("ms_sample", ms_sample);
    j.add("ms_prepare", ms_prepare);
    j.add("ms_frames", ms_frames);
    j.add("ms_per_frame", ms_frames / count);
    j.add("ms_total", ms_total);
    j.add("frames_in_flight", static_cast<double>(in_flight));
    j.add("backend", std::string(backend_name(scene.backend)));
    j.add("threads", static_cast<double>(threads));
    std::printf("%s\n", j.str().c_str());
  } else {
    std::fprintf(stderr, "surf4: %zu points, %d frames in %.1f s (%.0f ms a frame), scale %.6g -> %s\n", points.size(), count,
                 ms_frames / 1000.0, ms_frames / count, fit.scale, a.output.c_str());
  }
}

const CommandRegistration kAnimate{{
    "animate", "render the kaleidoscope: frames along a path of 4-D view angles, as GIF, MP4 or images", 25,
    [](CLI::App& cmd) {
      auto a = std::make_shared<AnimateArgs>();
      cmd.description(
          "Sample S once, then render it frame by frame while the six Euler angles move from --from to\n"
          "--to ((1-s)*from + s*to, s = k/(N-1)), or through --path keyframes on a Catmull-Rom curve that\n"
          "eases in and out (a path whose last keyframe repeats its first loops smoothly). One zoom, fitted\n"
          "to every frame's projection, holds for the whole animation. Every render option applies.\n"
          "Output by name: .gif (looping; frame delays in 1/100 s), .mp4 (H.264, yuv420p, needs Debian's\n"
          "ffmpeg), or an image sequence such as frames/frame_%04d.png (frames numbered from 0).\n"
          "  surf4 animate --preset a --from 0,0,0,0,0,0 --to 0,90,0,0,0,0 --frames 60 --size 480x480 -o a.gif\n"
          "  surf4 animate --preset c --path \"0,0,0,0,0,0; 40,30,60,0,0,0; 0,0,0,0,0,0\" --frames 120 -o c.mp4\n"
          "  surf4 animate --preset d --to 90,90,0,0,0,0 --frames 30 -o frames/d_%04d.png --stats\n"
          "A long sequence splits into pieces run anywhere (scripts/pieces N K lists even ranges):\n"
          "  surf4 animate --preset d --to 90,90,0,0,0,0 --frames 30 --frame-range 10:20 -o frames/d_%04d.png");
      a->options.add_to(cmd);
      auto* g = cmd.add_option_group("Animation", "The path of the view and the output");
      g->add_option("--from", a->from, "angles th1..th6 of the first frame, in degrees (default: --angles)");
      g->add_option("--to", a->to, "angles th1..th6 of the last frame");
      g->add_option("--path", a->path, "keyframes \"a1,..,a6; a1,..,a6; ...\" on a Catmull-Rom curve (instead of --from/--to)");
      g->add_option("--frames", a->frames, "number of frames N")->capture_default_str();
      g->add_option("--fps", a->fps, "frames per second (GIF: at most 50)")->capture_default_str();
      g->add_option("--frame-range", a->frame_range,
                    "A:B: make only frames A..B-1 of the N (image sequences), at the zoom fitted to all N, so that "
                    "pieces run on many machines add up to the whole sequence");
      cmd.add_option("-o,--output", a->output, "anim.gif, anim.mp4 or frames/frame_%04d.png")->required();
      cmd.add_flag("--stats", a->stats, "print one JSON object of counts, the fitted scale and centre, and timings on stdout");
      CLI::App* self = &cmd;
      cmd.callback([a, self] { run_animate(*a, *self); });
    }}};

}  // namespace
}  // namespace surf4::app
