// `surf4 sample`: sample S = F^-1(0) into a PLY or CSV point file (docs/DESIGN.md §9), with --stats.
#include <cstdio>
#include <string>

#include "app/command.h"
#include "app/json_writer.h"
#include "app/output_paths.h"
#include "app/process_clock.h"
#include "app/progress.h"
#include "app/sampling_args.h"
#include "core/io/point_io.h"
#include "core/util/timing.h"

namespace surf4::app {
namespace {

struct SampleArgs {
  SamplingOptions sampling_cli;
  std::string output;
  bool stats = false;
  std::string command_line;
};

// The stages of the command, in the order they run: they add up to ms_total.
struct CommandTimes {
  double ms_setup = 0;  // from the program's start: arguments, the map's compilation, checks
  double ms_write = 0;  // the point file, encoded and written (fsync'ed); 0 without -o
  double ms_total = 0;  // wall time of the command (app/process_clock.h)
};

std::string stats_json(const SampleStats& st, const CommandTimes& t, bool certify) {
  JsonObject j;
  j.add("leaves", static_cast<double>(st.leaves));
  if (certify) j.add("certified", static_cast<double>(st.certified));
  j.add("seeds", static_cast<double>(st.seeds));
  j.add("points", static_cast<double>(st.points));
  j.add("ms_explore", st.ms_explore);
  j.add("ms_seed", st.ms_seed);
  j.add("ms_refine", st.ms_refine);
  j.add("ms_sample", st.ms_sample);
  j.add("ms_boundary", 0.0);
  j.add("ms_render", 0.0);
  j.add("ms_setup", t.ms_setup);
  j.add("ms_write", t.ms_write);
  j.add("ms_total", t.ms_total);
  j.add("threads", static_cast<double>(st.threads));
  return j.str();
}

void run_sample(SampleArgs& a) {
  const SamplingArgs sampling = a.sampling_cli.resolve();
  const std::string& out = a.output;
  auto ends_with = [&](const char* ext) {
    std::string e(ext);
    if (out.size() < e.size()) return false;
    std::string tail = out.substr(out.size() - e.size());
    for (char& c : tail) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return tail == e;
  };
  // Without -o, --stats alone samples and reports (a timing or a count needs no 80 MB file).
  const bool write = !out.empty();
  if (!write && !a.stats)
    throw UsageError("nothing to do: give -o points.ply (or .csv) to write the points, or --stats to print counts and timings");
  if (write && !ends_with(".ply") && !ends_with(".csv"))
    throw UsageError("-o must name a .ply or .csv file, got '" + out + "'");
  if (write) check_paths({}, {{"-o", out}});
  Tape tape = sampling.tape();
  Box box = sampling.box();
  SampleOptions opt = sampling.options();
  ProgressBar bar("sampling");
  opt.progress = [&bar](double f, const char* stage) { bar.update(f, stage); };
  SampleStats st;
  CommandTimes times;
  times.ms_setup = ms_since(process_start());
  PointSet ps = sample(tape, box, opt, &st);
  bar.finish();
  // The name was checked above: what fails now is the machine (OutputFileError, exit 1).
  const auto t_write = std::chrono::steady_clock::now();
  if (write) write_points(ps, out, a.command_line);
  times.ms_write = write ? ms_since(t_write) : 0.0;
  times.ms_total = ms_since(process_start());
  if (a.stats) {
    std::printf("%s\n", stats_json(st, times, opt.certify).c_str());
  } else {
    std::fprintf(stderr, "surf4: %llu points (%llu leaves, %llu seeds) in %.0f ms -> %s\n",
                 static_cast<unsigned long long>(st.points), static_cast<unsigned long long>(st.leaves),
                 static_cast<unsigned long long>(st.seeds), st.ms_sample, out.c_str());
  }
  if (st.points == 0 && st.leaves == 0)
    std::fprintf(stderr, "surf4: warning: no points: F has no zero in the domain (no box survived)\n");
  else if (st.points == 0)
    std::fprintf(stderr,
                 "surf4: warning: no points: %llu boxes may hold a zero of F, but no leaf centre converged onto "
                 "it (a greater --depth brings the centres closer)\n",
                 static_cast<unsigned long long>(st.leaves));
}

const CommandRegistration kSample{{
    "sample", "sample S = F^-1(0,0) into a point file (PLY or CSV)", 10,
    [](CLI::App& cmd) {
      auto a = std::make_shared<SampleArgs>();
      cmd.description(
          "Sample the implicit surface S = F^-1(0,0): interval KD-tree exploration to --depth,\n"
          "leaf centres projected onto S, then --refine tangent-plane refinement steps.\n"
          "  surf4 sample --preset a -o a.ply --stats\n"
          "  surf4 sample --f \"x^2 + y^2 - 1, z^2 + w^2 - 1\" --depth 24 -o torus.csv\n"
          "  surf4 sample --vars 3 --f \"x^2 + y^2 + z^2 - 1\" --domain -1.5,1.5 -o sphere.ply\n"
          "  surf4 sample --preset a --stats        (counts and timings only: no file)");
      a->sampling_cli.add_to(cmd);
      cmd.add_option("-o,--output", a->output,
                     "output file: points.ply (binary) or points.csv (may be left out with --stats)");
      cmd.add_flag("--stats", a->stats, "print one JSON object of counts and timings on stdout");
      cmd.callback([a] {
        a->command_line = command_line();
        run_sample(*a);
      });
    }}};

}  // namespace
}  // namespace surf4::app
