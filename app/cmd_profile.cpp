// `surf4 profile`: the refinement-versus-depth trade-off (docs/DESIGN.md §9, paper §5.1)
// measured over a grid of depths × refinement steps: stage times, points, memory, and two
// quality figures.
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "app/command.h"
#include "app/output_paths.h"
#include "app/progress.h"
#include "app/sampling_args.h"
#include "app/scene_render.h"
#include "core/geom/bulk_allocator.h"
#include "core/io/animation_io.h"
#include "core/os/atomic_file.h"
#include "core/os/process.h"
#include "core/os/signal_cleanup.h"
#include "core/sample/coverage.h"
#include "core/sample/nearest_grid.h"
#include "core/sample/sampler.h"
#include "core/scene/scene.h"
#include "core/shade/colormap.h"
#include "core/util/number_text.h"
#include "core/util/parse_size.h"
#include "core/util/printable.h"
#include "core/util/timing.h"
#include "core/view/view.h"
#include "gl/renderer_factory.h"

namespace surf4::app {
namespace {

namespace fs = std::filesystem;

struct ProfileArgs {
  SamplingOptions sampling_cli;
  // The default grid stops at depth 24: its reference (depth 24, 4 refinements) is 7-11 M points
  // and a whole profile takes about a minute on two cores; 20:28:2 needs a 27 M-point reference
  // for preset a (148 s, 2.5 GB) and about 110 M for f.
  std::string depths = "16:24:2", refines = "0:3", output, plot;
  int reference_refine = -1;  // -1: the grid's largest refinement + 1
  std::string size = "512x512", angles = "0,0,0,0,0,0";
  int point_size = 1, repeat = 1;
  std::string splat = std::string(enum_name(Scene{}.splat));  // the render default
  std::string cells;                                          // "I:J": only grid rows I..J-1
  std::vector<std::string> merge;                             // piece CSVs to join into -o (and --plot)
};

// "a", "a:b" or "a:b:step" -> a, a + step, ..., up to b.
std::vector<int> parse_range(const std::string& text, const std::string& option, int lo, int hi) {
  std::vector<int> parts;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ':')) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0') {
      std::string msg = option;
      msg += ": '";
      msg += text;
      msg += "' is not FROM[:TO[:STEP]] in whole numbers";
      throw UsageError(msg);
    }
    parts.push_back(static_cast<int>(v));
  }
  if (parts.empty() || parts.size() > 3 || text.back() == ':')
    throw UsageError(option + ": '" + text + "' is not FROM[:TO[:STEP]] in whole numbers");
  const int a = parts[0], b = parts.size() > 1 ? parts[1] : a, step = parts.size() > 2 ? parts[2] : 1;
  if (step < 1) throw UsageError(option + ": the step must be at least 1");
  if (b < a) throw UsageError(option + ": '" + text + "' runs backwards (FROM > TO)");
  if (a < lo || b > hi) throw UsageError(option + ": values must lie in " + std::to_string(lo) + ".." + std::to_string(hi));
  std::vector<int> out;
  for (int v = a; v <= b; v += step) out.push_back(v);
  return out;
}

// /proc/self/status fields in bytes; -1 when unreadable.
long long proc_status_bytes(const char* field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t n = std::strlen(field);
  while (std::getline(in, line))
    if (line.compare(0, n, field) == 0 && line.size() > n && line[n] == ':') return std::atoll(line.c_str() + n + 1) * 1024;
  return -1;
}

// Resets VmHWM (the peak RSS) to the current RSS (Linux: "5" in clear_refs).
bool reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

struct Cell {
  int index = 0;  // the row of the whole grid: depths outer, refinements inner
  int depth = 0, refine = 0;
  SampleStats stats;
  std::size_t points = 0, point_bytes = 0;
  long long peak_rss_delta = -1;
  CoverageStats cover;
  double holes = 0;
};

// Pixels that at least one point reaches, through the real splatter: every point shades to
// white (ambient 1, grey colormap at its top), the background is black.
std::vector<uint8_t> reach_mask(Renderer& splatter, const PointSet& points, const View& view, SplatMode splat, int point_size) {
  const std::vector<float> ones(points.size(), 1.0f);
  const SplatPoints sp = make_splat_points(points, ones, {});
  const FrameUniforms u = frame_uniforms(view, shade::Illumination{1.0, 0.0, 0.0, 0.0}, *shade::find_colormap("gray"), 0.0, 1.0);
  SplatSettings s;
  s.splat = splat;
  s.point_size = point_size;
  s.background = {0, 0, 0, 1};
  const Image im = splatter.render(sp, u, s);
  std::vector<uint8_t> mask(im.pixels());
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = (im.rgba8[4 * i] | im.rgba8[4 * i + 1] | im.rgba8[4 * i + 2]) != 0;
  return mask;
}

// The points inside the closed box. Refinement steps along the tangent plane and may leave
// the domain (about 8 % of preset a's points at depth 20 with 3 steps); the reference stands for
// S ∩ Ω, so those go.
PointSet inside(const PointSet& ps, const Box& box) {
  PointSet out;
  out.dim = ps.dim;
  out.tangent_dim = ps.tangent_dim;
  out.leaf_diagonal = ps.leaf_diagonal;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const float* p = ps.point(i);
    bool in = true;
    for (int a = 0; a < 4; ++a) in = in && p[a] >= box.lo[a] && p[a] <= box.hi[a];
    if (in) out.data.insert(out.data.end(), p, p + ps.stride());
  }
  return out;
}

std::vector<float> positions_of(const PointSet& ps) {
  std::vector<float> out(4 * ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) std::copy(ps.point(i), ps.point(i) + 4, &out[4 * i]);
  return out;
}

std::string fmt(double v, const char* f = "%.6g") {
  if (!std::isfinite(v)) return v > 0 ? "inf" : "nan";
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// `grid_cells`: the size of the whole grid, of which `cells` may be a piece (--cells).
std::string csv_table(const std::vector<Cell>& cells, int max_refine, std::size_t grid_cells) {
  std::string s = "depth,refine,leaves,seeds,points,ms_explore,ms_seed";
  for (int r = 1; r <= max_refine; ++r) s += ",ms_refine_" + std::to_string(r);
  s += ",ms_sample,point_bytes,peak_rss_delta_bytes,coverage_max,coverage_p99,coverage_mean,hole_fraction,cell,cells\n";
  // Field by field (`s += a + "," + b` chains trip GCC 12's -Wrestrict false positive).
  auto field = [&s](const std::string& v, char end = ',') {
    s += v;
    s += end;
  };
  for (const Cell& c : cells) {
    field(std::to_string(c.depth));
    field(std::to_string(c.refine));
    field(std::to_string(c.stats.leaves));
    field(std::to_string(c.stats.seeds));
    field(std::to_string(c.points));
    field(fmt(c.stats.ms_explore));
    field(fmt(c.stats.ms_seed));
    for (int r = 1; r <= max_refine; ++r)
      field(r <= static_cast<int>(c.stats.ms_refine.size()) ? fmt(c.stats.ms_refine[r - 1]) : std::string());
    field(fmt(c.stats.ms_sample));
    field(std::to_string(c.point_bytes));
    field(c.peak_rss_delta >= 0 ? std::to_string(c.peak_rss_delta) : std::string());
    field(fmt(c.cover.max));
    field(fmt(c.cover.p99));
    field(fmt(c.cover.mean));
    field(fmt(c.holes));
    field(std::to_string(c.index));
    field(std::to_string(grid_cells), '\n');
  }
  return s;
}

// The cells no other cell beats on both time and quality, by increasing time: the cheapest
// way to each quality level.
std::vector<const Cell*> pareto(const std::vector<Cell>& cells, double (*quality)(const Cell&)) {
  std::vector<const Cell*> by_time;
  by_time.reserve(cells.size());
  for (const Cell& c : cells) by_time.push_back(&c);
  std::stable_sort(by_time.begin(), by_time.end(),
                   [&](const Cell* a, const Cell* b) {
                     if (a->stats.ms_sample != b->stats.ms_sample) return a->stats.ms_sample < b->stats.ms_sample;
                     return quality(*a) < quality(*b);
                   });
  std::vector<const Cell*> front;
  double best = std::numeric_limits<double>::infinity();
  for (const Cell* c : by_time)
    if (quality(*c) < best) best = quality(*c), front.push_back(c);
  return front;
}

double q_p99(const Cell& c) { return c.cover.p99; }
double q_holes(const Cell& c) { return c.holes; }

// Runs gnuplot on `script` (its standard input) and returns what it writes on its standard
// output: the PNG. The bytes are checked here, and written by AtomicFile, because gnuplot's
// own writes to a file go unchecked (a full disk gave a truncated chart and success).
std::string run_gnuplot(const std::string& gnuplot, const std::string& script, const std::string& path, SignalCleanup& cleanup) {
  SpawnOptions options;
  options.pipe_stdout = true;
  const ChildProcess child = spawn_process({gnuplot}, "gnuplot", options);
  const int in_fd = child.stdin_fd, out_fd = child.stdout_fd;
  cleanup.set_child(child.pid);
  // The whole script first: gnuplot writes the PNG only when the multiplot ends, at its end.
  // (SIGPIPE is ignored while a SignalCleanup lives: a gnuplot that died gives EPIPE.)
  bool sent = true;
  for (std::size_t off = 0; off < script.size();) {
    const ssize_t n = ::write(in_fd, script.data() + off, script.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      sent = false;
      break;
    }
    off += static_cast<std::size_t>(n);
  }
  close(in_fd);
  std::string png;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(out_fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    png.append(buf, static_cast<std::size_t>(n));
  }
  close(out_fd);
  const int status = wait_process(child.pid);
  cleanup.set_child(0);
  // A PNG ends with its IEND chunk: anything else is a chart gnuplot did not finish.
  static const char kIend[] = "\0\0\0\0IEND\xAE\x42\x60\x82";
  const bool complete = png.size() > 20 && png.compare(0, 4, "\x89PNG") == 0 &&
                        png.compare(png.size() - 12, 12, std::string(kIend, 12)) == 0;
  if (!sent || !exited_cleanly(status) || !complete)
    throw SystemError("gnuplot failed to draw '" + path + "' (" + wait_status_text(status) +
                      (complete ? "" : ", incomplete PNG") + "; see its message above)");
  return png;
}

// The chart as PNG bytes. The data goes inline (a gnuplot datablock), so no scratch file is
// made, and none can be left behind.
std::string make_plot(const std::vector<Cell>& cells, const std::vector<int>& refines, const std::string& title,
                      const std::string& gnuplot, const std::string& path, SignalCleanup& cleanup) {
  auto quote = [](const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
    return q + "'";
  };
  // Blocks (gnuplot "index"): one per refinement count, then the two Pareto fronts. A cell on a
  // panel's front is labelled by the front ("d16 r0", below it), the others by their depth in
  // their curve's colour (above it): one label per point, so that they do not pile up.
  const std::vector<const Cell*> fronts[2] = {pareto(cells, &q_p99), pareto(cells, &q_holes)};
  auto on_front = [&](int f, const Cell& c) {
    return std::find(fronts[f].begin(), fronts[f].end(), &c) != fronts[f].end();
  };
  std::string d;
  for (int r : refines) {
    d += "# refine " + std::to_string(r) + "\n";
    for (const Cell& c : cells)
      if (c.refine == r) {
        const std::string label = "\"d" + std::to_string(c.depth) + "\"";
        d += fmt(c.stats.ms_sample) + "," + fmt(c.cover.p99) + "," + fmt(c.holes) + "," + (on_front(0, c) ? "\"\"" : label) +
             "," + (on_front(1, c) ? "\"\"" : label) + "\n";
      }
    d += "\n\n";
  }
  for (int f = 0; f < 2; ++f) {
    d += "# cheapest\n";
    for (const Cell* c : fronts[f])
      d += fmt(c->stats.ms_sample) + "," + fmt(f == 0 ? q_p99(*c) : q_holes(*c)) + ",\"d" + std::to_string(c->depth) + " r" +
           std::to_string(c->refine) + "\"\n";
    d += "\n\n";
  }
  const std::string data = "$cells";
  const int front0 = static_cast<int>(refines.size());
  std::string g = data + " << EOD\n" + d + "EOD\n";
  g += "set terminal pngcairo size 1500,640 font 'DejaVu Sans,11'\n";
  g += "set datafile separator ','\nset grid\nset key top right box opaque\nset logscale x\n";
  g += "set multiplot layout 1,2 title " + quote(title) + "\n";
  auto panel = [&](int col, int front, const std::string& ylabel, bool logy) {
    std::string p = std::string(logy ? "set logscale y\nset key top right\n" : "unset logscale y\nset yrange [0:*]\nset key bottom left\n");
    p += "set xlabel 'sampling time (ms)'\nset ylabel " + quote(ylabel) + "\nplot ";
    for (std::size_t i = 0; i < refines.size(); ++i) {
      p += data;
      p += " index ";
      p += std::to_string(i);
      p += " using 1:";
      p += std::to_string(col);
      p += " with linespoints pt 7 lw 2 title 'refine ";
      p += std::to_string(refines[i]);
      p += "', ";
      p += data;
      p += " index ";
      p += std::to_string(i);
      p += " using 1:";
      p += std::to_string(col);
      p += ":";
      p += std::to_string(col + 2);  // the label column of this panel
      p += " with labels offset char 0,0.8 font ',8' tc lt ";
      p += std::to_string(i + 1);
      p += " notitle, ";
    }
    p += data + " index " + std::to_string(front) + " using 1:2 with steps lw 1.5 dt 2 lc rgb 'black' title 'cheapest way to each level', " +
         data + " index " + std::to_string(front) + " using 1:2 with points pt 6 ps 2.2 lc rgb 'black' notitle, " +
         data + " index " + std::to_string(front) + " using 1:2:3 with labels offset char 0,-1.1 font ',8' tc rgb 'black' notitle\n";
    return p;
  };
  g += panel(2, front0, "coverage: 99th-percentile distance from S to the sample", true);
  g += panel(3, front0 + 1, "hole fraction of the projected footprint", false);
  g += "unset multiplot\n";
  return run_gnuplot(gnuplot, g, path, cleanup);
}

// One row of a profile CSV read back: its fields by column name.
struct CsvRow {
  std::vector<std::string> fields;
  std::string line;
};

std::vector<std::string> split_csv(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = s.find(',', start);
    out.push_back(s.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// `surf4 profile --merge a.csv b.csv ... -o all.csv [--plot all.png]`: the pieces of one grid
// (made with --cells) joined in grid order, line for line as the pieces wrote them: the whole
// run's table, its timings measured wherever each piece ran. Every cell must come exactly once.
void run_merge(const ProfileArgs& a, const std::string& gnuplot) {
  std::string header;
  long long grid = -1;
  std::vector<std::string> rows;  // by cell index
  std::vector<std::string> from;  // the piece each row came from
  std::vector<Cell> cells;
  int col_cell = -1, col_cells = -1, col_depth = -1, col_refine = -1, col_ms = -1, col_p99 = -1, col_holes = -1;
  for (const std::string& path : a.merge) {
    std::ifstream in(path);
    if (!in) throw UsageError("--merge: cannot read '" + path + "'");
    std::string first;
    std::getline(in, first);
    if (header.empty()) {
      header = first;
      const std::vector<std::string> names = split_csv(header);
      for (int i = 0; i < static_cast<int>(names.size()); ++i) {
        const std::string& n = names[static_cast<std::size_t>(i)];
        if (n == "cell") col_cell = i;
        if (n == "cells") col_cells = i;
        if (n == "depth") col_depth = i;
        if (n == "refine") col_refine = i;
        if (n == "ms_sample") col_ms = i;
        if (n == "coverage_p99") col_p99 = i;
        if (n == "hole_fraction") col_holes = i;
      }
      if (col_cell < 0 || col_cells < 0 || col_depth < 0 || col_refine < 0 || col_ms < 0 || col_p99 < 0 || col_holes < 0)
        throw UsageError("--merge: '" + path +
                         "' is not a table of surf4 profile (its header lacks the cell, cells, depth, "
                         "refine, ms_sample, coverage_p99 or hole_fraction column)");
    } else if (first != header) {
      throw UsageError("--merge: '" + path + "' has other columns than '" + a.merge.front() +
                       "' (pieces of one grid share its header)");
    }
    std::string line;
    int line_no = 1;
    while (std::getline(in, line)) {
      ++line_no;
      if (line.empty()) continue;
      const std::vector<std::string> v = split_csv(line);
      auto whole = [&](int col) {
        const std::string& t = v[static_cast<std::size_t>(col)];
        char* end = nullptr;
        const long long x = std::strtoll(t.c_str(), &end, 10);
        if (t.empty() || *end != '\0' || x < 0)
          throw UsageError("--merge: " + path + ":" + std::to_string(line_no) + ": '" + t + "' is not a whole number");
        return x;
      };
      auto number = [&](int col) {
        const std::string& t = v[static_cast<std::size_t>(col)];
        char* end = nullptr;
        const double x = std::strtod(t.c_str(), &end);
        if (t.empty() || *end != '\0')
          throw UsageError("--merge: " + path + ":" + std::to_string(line_no) + ": '" + t + "' is not a number");
        return x;
      };
      if (v.size() != split_csv(header).size())
        throw UsageError("--merge: " + path + ":" + std::to_string(line_no) + ": the row has " + std::to_string(v.size()) +
                         " fields, the header " + std::to_string(split_csv(header).size()));
      const long long index = whole(col_cell), size = whole(col_cells);
      if (grid < 0) {
        if (size < 1 || size > 100000) throw UsageError("--merge: " + path + ": a grid of " + std::to_string(size) + " cells");
        grid = size;
        rows.assign(static_cast<std::size_t>(grid), std::string());
        from.assign(static_cast<std::size_t>(grid), std::string());
        cells.assign(static_cast<std::size_t>(grid), Cell{});
      }
      if (size != grid)
        throw UsageError("--merge: " + path + " is a piece of a grid of " + std::to_string(size) + " cells, '" + a.merge.front() +
                         "' of one of " + std::to_string(grid) + ": not the same profile");
      if (index >= grid)
        throw UsageError("--merge: " + path + ":" + std::to_string(line_no) + ": cell " + std::to_string(index) +
                         " lies outside the grid of " + std::to_string(grid) + " cells");
      const auto k = static_cast<std::size_t>(index);
      if (!rows[k].empty())
        throw UsageError("--merge: cell " + std::to_string(index) + " comes twice, in " + from[k] + " and " + path +
                         " (the pieces' --cells ranges overlap)");
      rows[k] = line;
      from[k] = path;
      Cell& c = cells[k];
      c.index = static_cast<int>(index);
      c.depth = static_cast<int>(whole(col_depth));
      c.refine = static_cast<int>(whole(col_refine));
      c.stats.ms_sample = number(col_ms);
      c.cover.p99 = number(col_p99);
      c.holes = number(col_holes);
    }
  }
  if (grid < 0) throw UsageError("--merge: the pieces hold no cells");
  std::string missing;
  int n_missing = 0;
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (rows[k].empty()) {
      if (n_missing++ < 10) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
    }
  if (n_missing)
    throw UsageError("--merge: " + std::to_string(n_missing) + " of the grid's " + std::to_string(grid) + " cells are missing (" +
                     missing + (n_missing > 10 ? ", ..." : "") + "): merge every piece (profile --cells I:J for each range)");
  std::string table = header + "\n";
  for (const std::string& r : rows) table += r + "\n";
  SignalCleanup cleanup(1, 16);
  AtomicFile csv(a.output);
  csv.write(table);
  std::vector<AtomicFile*> files = {&csv};
  std::unique_ptr<AtomicFile> chart;
  if (!a.plot.empty()) {
    std::vector<int> refines;
    for (const Cell& c : cells)
      if (std::find(refines.begin(), refines.end(), c.refine) == refines.end()) refines.push_back(c.refine);
    std::sort(refines.begin(), refines.end());
    const std::string title = "surf4 profile: " + std::to_string(grid) + " cells merged from " + std::to_string(a.merge.size()) +
                              " pieces (" + fs::path(a.merge.front()).filename().string() + ", ...)";
    const std::string png = make_plot(cells, refines, title, gnuplot, a.plot, cleanup);
    chart = std::make_unique<AtomicFile>(a.plot);
    chart->write(png);
    files.push_back(chart.get());
  }
  commit_all(files);
  std::fprintf(stderr, "surf4 profile: %lld cells from %zu pieces -> %s%s\n", grid, a.merge.size(), a.output.c_str(),
               a.plot.empty() ? "" : (" and " + a.plot).c_str());
}

// The plot's checks (a .png name, gnuplot on PATH): the path of gnuplot, or empty without --plot.
std::string plot_program(const std::string& plot) {
  if (plot.empty()) return {};
  std::string ext = fs::path(plot).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext != ".png") throw UsageError("--plot '" + plot + "': the chart is a PNG; name it *.png");
  std::string gnuplot = find_program("gnuplot");
  if (gnuplot.empty())
    throw UsageError("--plot needs gnuplot, which is not on PATH: install Debian's gnuplot-nox package (apt-get install gnuplot-nox, or scripts/setup); the CSV needs nothing");
  return gnuplot;
}

void run_profile(ProfileArgs& a, const CLI::App& cmd) {
  if (!a.merge.empty()) {
    for (const char* option : {"--f", "--preset", "--depths", "--refines", "--cells", "--reference-refine", "--repeat"})
      if (cmd.count(option))
        throw UsageError(std::string("--merge joins finished pieces: ") + option +
                         " belongs to the runs that made them (give only the pieces, -o and --plot)");
    std::vector<NamedPath> inputs;
    for (const std::string& m : a.merge) inputs.push_back({"--merge", m});
    const std::string gnuplot = plot_program(a.plot);
    check_paths(inputs, {{"-o", a.output}, {"--plot", a.plot}});
    run_merge(a, gnuplot);
    return;
  }
  const SamplingArgs sampling = a.sampling_cli.resolve();
  const Tape tape = sampling.tape();
  const Box box = sampling.box();
  if (sampling.vars != 4) throw UsageError("profile measures surfaces in R4: --vars must be 4");
  check_surface_map(tape, "--f");
  const std::vector<int> depths = parse_range(a.depths, "--depths", 0, 60);
  const std::vector<int> refines = parse_range(a.refines, "--refines", 0, 8);
  const int max_depth = depths.back(), max_refine = refines.back();
  const int ref_refine = a.reference_refine >= 0 ? a.reference_refine : max_refine + 1;
  if (ref_refine > 8) throw UsageError("--reference-refine: at most 8");
  if (ref_refine <= max_refine)
    throw UsageError("--reference-refine " + std::to_string(ref_refine) + ": the reference must be denser than every cell (more than " +
                     std::to_string(max_refine) + " steps)");
  if (a.repeat < 1 || a.repeat > 50) throw UsageError("--repeat: 1..50");
  const SizeWxH size = parse_size(a.size, "--size", 8, 8192);
  const int w = size.width, h = size.height;
  if (a.point_size < 1 || a.point_size > kMaxPointSize) throw UsageError("--point-size: must be 1..16");
  const std::optional<SplatMode> splat = parse_enum<SplatMode>(a.splat);
  if (!splat) throw UsageError("--splat '" + a.splat + "': expected " + enum_choices<SplatMode>());
  const std::vector<double> ang = parse_numbers(a.angles, "--angles");
  if (ang.size() != 6) throw UsageError("--angles: expected 6 comma-separated angles, got " + std::to_string(ang.size()));
  const std::string gnuplot = plot_program(a.plot);
  // The grid's cells, depths outer and refinements inner; --cells I:J keeps rows I..J-1.
  const std::size_t grid = depths.size() * refines.size();
  std::size_t cell_lo = 0, cell_hi = grid;
  if (!a.cells.empty()) {
    const std::size_t colon = a.cells.find(':');
    auto whole = [](const std::string& t, std::size_t& v) {
      if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos) return false;
      v = static_cast<std::size_t>(std::stoul(t));
      return true;
    };
    if (colon == std::string::npos || !whole(a.cells.substr(0, colon), cell_lo) || !whole(a.cells.substr(colon + 1), cell_hi))
      throw UsageError("--cells: expected I:J, rows I..J-1 of the grid's " + std::to_string(grid) + " cells, got '" + a.cells + "'");
    if (cell_lo >= cell_hi)
      throw UsageError("--cells " + a.cells + ": the range is empty (I:J holds rows I..J-1, so I must be less than J)");
    if (cell_hi > grid)
      throw UsageError("--cells " + a.cells + ": beyond the grid's " + std::to_string(grid) + " cells (" +
                       std::to_string(depths.size()) + " depths x " + std::to_string(refines.size()) + " refinements, rows 0.." +
                       std::to_string(grid - 1) + ")");
  }
  SampleOptions base = sampling.options();
  check_paths({}, {{"-o", a.output}, {"--plot", a.plot}});
  // Kills gnuplot on a signal (the outputs are AtomicFiles, whose temporaries go by themselves).
  SignalCleanup cleanup(1, 16);
  ProgressBar bar("profile");

  // The reference: the deepest grid depth, more refinement, its own seed (independent of the
  // cells' random tangent offsets).
  SampleOptions ro = base;
  ro.depth = max_depth;
  ro.refine = ref_refine;
  ro.seed = base.seed ^ 0x9E3779B97F4A7C15ull;
  bar.update(0.0, "reference");
  auto t0 = std::chrono::steady_clock::now();
  SampleStats rs;
  std::vector<float> reference;
  std::vector<uint8_t> footprint;
  View view;
  const std::unique_ptr<Renderer> splatter = make_renderer(Backend::Raster, GlContextKind::OSMesa, sampling.scene.threads);
  {
    const PointSet ref = inside(sample(tape, box, ro, &rs), box);
    if (ref.empty()) throw UsageError("the reference sample (depth " + std::to_string(max_depth) + ") found no point of S in the domain");
    ViewSpec spec;
    std::copy(ang.begin(), ang.end(), spec.angles_deg.begin());
    spec.width = w;
    spec.height = h;
    view = resolve_view(spec, &ref);
    footprint = close_mask(reach_mask(*splatter, ref, view, *splat, a.point_size), w, h, 1);
    reference = positions_of(ref);
  }
  const double ms_reference = ms_since(t0);
  {
    char line[512];
    std::snprintf(line, sizeof line, "surf4 profile: %s; reference depth %d, %d refinements: %zu points in %.1f s",
                  printable(sampling.label(), 200).c_str(), max_depth, ref_refine, reference.size() / 4, ms_reference / 1000.0);
    bar.note(line);
  }

  std::vector<Cell> cells;
  const std::size_t total = cell_hi - cell_lo;
  std::size_t index = 0;
  for (int d : depths)
    for (int r : refines) {
      if (index < cell_lo || index >= cell_hi) {
        ++index;
        continue;
      }
      Cell c;
      c.index = static_cast<int>(index++);
      c.depth = d, c.refine = r;
      bar.update(static_cast<double>(cells.size()) / double(total), "d" + std::to_string(d) + " r" + std::to_string(r));
      SampleOptions o = base;
      o.depth = d;
      o.refine = r;
      // Sampling is deterministic, so every run makes the same points: the first run's are
      // kept (and its peak RSS growth taken, from a cold start: cached point blocks and free
      // heap returned to the system first); later runs only offer faster timings.
      bulk_block_release_cache();
      malloc_trim(0);
      const long long rss0 = proc_status_bytes("VmRSS");
      const bool reset = reset_peak_rss();
      PointSet best = sample(tape, box, o, &c.stats);
      const long long peak = proc_status_bytes("VmHWM");
      c.peak_rss_delta = (reset && rss0 >= 0 && peak >= 0) ? std::max(0LL, peak - rss0) : -1;
      for (int k = 1; k < a.repeat; ++k) {
        SampleStats st;
        sample(tape, box, o, &st);
        if (st.ms_sample < c.stats.ms_sample) c.stats = st;
      }
      c.points = best.size();
      c.point_bytes = best.data.size() * sizeof(float);
      const NearestGrid grid(best.data.data(), best.size(), best.stride());
      c.cover = coverage(grid, reference);
      c.holes = hole_fraction(footprint, reach_mask(*splatter, best, view, *splat, a.point_size));
      cells.push_back(std::move(c));
    }
  bar.finish();

  std::fprintf(stderr, "%6s %6s %10s %10s %12s %12s %8s\n", "depth", "refine", "points", "ms_sample", "cover_p99", "cover_max", "holes");
  for (const Cell& c : cells)
    std::fprintf(stderr, "%6d %6d %10zu %10.1f %12.5g %12.5g %8.4f\n", c.depth, c.refine, c.points, c.stats.ms_sample, c.cover.p99,
                 c.cover.max, c.holes);
  // The table and the chart land together, once both are made.
  AtomicFile csv(a.output);
  csv.write(csv_table(cells, max_refine, grid));
  std::vector<AtomicFile*> files = {&csv};
  std::unique_ptr<AtomicFile> chart;
  if (!a.plot.empty()) {
    const std::string title = "surf4 profile: " + sampling.label() + " (reference: depth " + std::to_string(max_depth) + ", " +
                              std::to_string(ref_refine) + " refinements; holes at " + a.size + " with " +
                              (*splat == SplatMode::Point ? "point splats of size " + std::to_string(a.point_size) : std::string("surfels")) + ")";
    const std::string png = make_plot(cells, refines, title, gnuplot, a.plot, cleanup);
    chart = std::make_unique<AtomicFile>(a.plot);
    chart->write(png);
    files.push_back(chart.get());
  }
  commit_all(files);
  std::fprintf(stderr, "surf4 profile: %zu cells -> %s%s\n", cells.size(), a.output.c_str(), a.plot.empty() ? "" : (" and " + a.plot).c_str());
}

const CommandRegistration kProfile{{
    "profile", "measure the refinement-versus-depth trade-off: time, points, memory and quality per cell", 60,
    [](CLI::App& cmd) {
      auto a = std::make_shared<ProfileArgs>();
      cmd.description(
          "Sample S for every depth x refinement cell of a grid and measure each: the time of every stage,\n"
          "the points, the memory (bytes of the point set; peak RSS growth while sampling) and two quality\n"
          "figures against a dense reference sample of S in the domain (the grid's greatest depth, one\n"
          "refinement more, points that refinement carried out of the domain dropped):\n"
          "  coverage_max / coverage_p99 / coverage_mean: distance from each reference point to the nearest\n"
          "    point of the cell's sample (the largest approximates the one-sided Hausdorff distance);\n"
          "  hole_fraction: pixels of the reference's projected footprint (--size, --splat, --point-size, --angles)\n"
          "    that no point of the cell reaches, through the CPU splatter.\n"
          "Writes one CSV row per cell; --plot draws time against quality with gnuplot, one curve per\n"
          "refinement count, the cheapest way to each quality level marked. The default grid takes under a\n"
          "minute on two cores; deeper grids grow the reference sample 4x every 2 levels.\n"
          "  surf4 profile --preset a -o a.csv --plot a.png\n"
          "  surf4 profile --preset f --depths 16:24:4 --refines 0:2 -o f.csv\n"
          "Split across machines: each piece measures rows I..J-1 (--cells I:J) against the same reference,\n"
          "and --merge joins the pieces into the whole table (and chart):\n"
          "  surf4 profile --preset a --cells 0:10 -o a0.csv; surf4 profile --preset a --cells 10:20 -o a1.csv\n"
          "  surf4 profile --merge a0.csv a1.csv -o a.csv --plot a.png");
      a->sampling_cli.add_to(cmd, false);  // --merge needs no map; a run does (resolve() says so)
      auto* g = cmd.add_option_group("Grid", "The cells and how they are measured");
      g->add_option("--depths", a->depths, "depths FROM:TO[:STEP]")->capture_default_str();
      g->add_option("--refines", a->refines, "refinement steps FROM:TO[:STEP]")->capture_default_str();
      g->add_option("--reference-refine", a->reference_refine, "refinements of the reference (default: the grid's largest + 1)");
      g->add_option("--size", a->size, "image size WxH for the hole fraction")->capture_default_str();
      g->add_option("--splat", a->splat, "splat mode of the hole fraction: surfel (the render default) or point")->capture_default_str();
      g->add_option("--point-size", a->point_size, "point size in pixels for the hole fraction (--splat point)")->capture_default_str();
      g->add_option("--angles", a->angles, "view angles th1..th6 for the hole fraction")->capture_default_str();
      g->add_option("--repeat", a->repeat, "sample each cell this many times and keep the fastest (timings on a busy machine are noisy)")
          ->capture_default_str();
      g->add_option("--cells", a->cells,
                    "I:J: measure only rows I..J-1 of the grid (depths outer, refinements inner), for one piece of a "
                    "profile split across machines; join the pieces with --merge");
      cmd.add_option("--merge", a->merge, "piece CSVs (made with --cells) to join into -o, each cell exactly once")
          ->expected(1, -1);
      cmd.add_option("-o,--output", a->output, "the CSV table")->required();
      cmd.add_option("--plot", a->plot, "a PNG chart (needs gnuplot)");
      CLI::App* self = &cmd;
      cmd.callback([a, self] { run_profile(*a, *self); });
    }}};

}  // namespace
}  // namespace surf4::app
