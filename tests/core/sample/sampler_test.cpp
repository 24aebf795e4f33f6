// The sampler: points on S with orthonormal tangent frames, every component found, dense
// coverage, the paper's counts, determinism across thread counts, and bad input rejected.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <new>
#include <string>

#include "core/eval/gradient_evaluator.h"
#include "core/ops/interval.h"
#include "core/eval/interval_jacobian_evaluator.h"
#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/sample/kd_explorer.h"
#include "core/sample/sampler.h"
#include "core/util/thread_count.h"

namespace surf4 {
namespace {

SampleOptions opts(int depth, int refine, int threads = 0) {
  SampleOptions o;
  o.depth = depth;
  o.refine = refine;
  o.threads = threads;
  o.double_positions = true;
  return o;
}

// Every point satisfies ||F|| <= 1e-7 at its double position, lies within float rounding of
// its float position, and has an orthonormal frame tangent to S: ||J v|| <= 1e-5 ||J||.
void expect_on_surface(const Tape& F, const PointSet& ps) {
  const int n = ps.dim, m = F.num_outputs(), k = ps.tangent_dim;
  ASSERT_EQ(k, n - m);
  ASSERT_EQ(ps.positions64.size(), ps.size() * n);
  GradientEvaluator<double> g(F);
  std::vector<double> val(m), jac(m * n);
  size_t bad_f = 0, bad_frame = 0;
  for (size_t i = 0; i < ps.size(); ++i) {
    const double* x = &ps.positions64[i * n];
    g.eval(x, val.data(), jac.data());
    double f2 = 0, j2 = 0;
    for (int c = 0; c < m; ++c) f2 += val[c] * val[c];
    for (double v : jac) j2 += v * v;
    if (!(std::sqrt(f2) <= 1e-7)) ++bad_f;
    for (int j = 0; j < n; ++j)
      if (std::fabs(ps.point(i)[j] - static_cast<float>(x[j])) != 0) ++bad_f;
    for (int a = 0; a < k; ++a) {
      const float* va = ps.tangent(i, a);
      for (int b = 0; b < k; ++b) {
        const float* vb = ps.tangent(i, b);
        double d = 0;
        for (int j = 0; j < n; ++j) d += double(va[j]) * vb[j];
        if (std::fabs(d - (a == b ? 1.0 : 0.0)) > 1e-6) ++bad_frame;
      }
      for (int c = 0; c < m; ++c) {
        double jv = 0;
        for (int j = 0; j < n; ++j) jv += jac[c * n + j] * va[j];
        if (!(std::fabs(jv) <= 1e-5 * std::sqrt(j2))) ++bad_frame;
      }
    }
  }
  EXPECT_EQ(bad_f, 0u) << "points off the surface, of " << ps.size();
  EXPECT_EQ(bad_frame, 0u) << "bad frames, of " << ps.size();
}

TEST(Sampler, PresetsLieOnTheSurfaceWithTangentFrames) {
  for (const Preset& p : presets()) {
    Tape F = compile_map(p.map);
    SampleStats st;
    PointSet ps = sample(F, Box::cube(4, -2, 2), opts(16, 1), &st);
    EXPECT_GT(ps.size(), 100u) << p.name;
    EXPECT_EQ(st.points, ps.size());
    SCOPED_TRACE(std::string(p.name));
    expect_on_surface(F, ps);
  }
}

TEST(Sampler, CurvesAndSurfacesInOtherDimensions) {
  struct Case { const char* map; int n; double lo, hi; };
  for (Case c : {Case{"x^2 + y^2 - 1", 2, -1.5, 1.5},                 // circle in R2
                 Case{"x^2 + y^2 + z^2 - 1", 3, -1.5, 1.5},           // sphere in R3
                 Case{"x^2 + y^2 - 1, z - x*y", 3, -1.5, 1.5},        // space curve
                 Case{"x1^2 + x2^2 + x3^2 + x4^2 + x5^2 - 1, x5 - x1*x2", 5, -1.2, 1.2},  // 3-fold in R5
                 Case{"x^2 + y^2 + z^2 + w^2 - 1", 4, -1.5, 1.5}}) {  // 3-sphere
    Tape F = compile_map(c.map, c.n);
    PointSet ps = sample(F, Box::cube(c.n, c.lo, c.hi), opts(c.n * 4, 1));
    SCOPED_TRACE(c.map);
    EXPECT_GT(ps.size(), 50u);
    expect_on_surface(F, ps);
  }
  // The circle: every point at radius 1.
  Tape circle = compile_map("x^2 + y^2 - 1", 2);
  PointSet ps = sample(circle, Box::cube(2, -2, 2), opts(12, 2));
  for (size_t i = 0; i < ps.size(); ++i)
    EXPECT_NEAR(std::hypot(ps.positions64[2 * i], ps.positions64[2 * i + 1]), 1.0, 1e-8);  // |F| < 1e-8
}

// Labels each point with the nearest of the given centres and counts points per label.
std::vector<size_t> count_by_nearest(const PointSet& ps, const std::vector<std::array<double, 4>>& centres) {
  std::vector<size_t> counts(centres.size());
  for (size_t i = 0; i < ps.size(); ++i) {
    size_t best = 0;
    double bd = INFINITY;
    for (size_t c = 0; c < centres.size(); ++c) {
      double d = 0;
      for (int j = 0; j < 4; ++j) d += std::pow(ps.positions64[i * 4 + j] - centres[c][j], 2);
      if (d < bd) bd = d, best = c;
    }
    counts[best]++;
  }
  return counts;
}

TEST(Sampler, FindsEveryComponent) {
  // Three 2-spheres of radius 0.5 in the hyperplanes w = -1, 0, 1.
  {
    Tape F = compile_map("x^2 + y^2 + z^2 - 0.25, w*(w - 1)*(w + 1)");
    PointSet ps = sample(F, Box::cube(4, -2, 2), opts(16, 0));
    auto c = count_by_nearest(ps, {{0, 0, 0, -1}, {0, 0, 0, 0}, {0, 0, 0, 1}});
    for (size_t n : c) EXPECT_GT(n, 10u);
  }
  // A torus beside a sphere in the hyperplane w = 0.3.
  {
    Tape F = compile_map(
        "w - 0.3, ((sqrt((x + 1)^2 + y^2) - 0.6)^2 + z^2 - 0.04) * ((x - 1.1)^2 + y^2 + z^2 - 0.25)");
    PointSet ps = sample(F, Box::cube(4, -2, 2), opts(16, 1));
    auto c = count_by_nearest(ps, {{-1, 0, 0, 0.3}, {1.1, 0, 0, 0.3}});
    for (size_t n : c) EXPECT_GT(n, 10u);
  }
  // A tiny sphere (radius 0.004) next to a big one, at depth 28 where a leaf's side (1/32)
  // is eight times the tiny sphere's diameter: rigour keeps its box; its centre projects.
  {
    Tape F = compile_map("w - 0.01, ((x + 0.5)^2 + y^2 + z^2 - 1) * ((x - 1.2)^2 + (y - 0.3)^2 + (z - 0.1)^2 - 0.000016)");
    SampleStats st;
    PointSet ps = sample(F, Box::cube(4, -2, 2), opts(28, 0), &st);
    size_t tiny = 0, big = 0;
    for (size_t i = 0; i < ps.size(); ++i) {
      const double* p = &ps.positions64[i * 4];
      double dt = std::sqrt(std::pow(p[0] - 1.2, 2) + std::pow(p[1] - 0.3, 2) + std::pow(p[2] - 0.1, 2));
      if (std::fabs(dt - 0.004) < 1e-6) ++tiny;
      else ++big;
    }
    EXPECT_GE(tiny, 1u) << "the tiny component was lost";
    EXPECT_GT(big, 1000u);
  }
}

TEST(Sampler, CoversTheGraphOfPresetA) {
  // Preset a is the graph x = z^2 - w^2, y = 2zw over (z, w); every point of a dense
  // parametric sample inside the domain has a sample point within one leaf diagonal.
  Tape F = compile_map(find_preset("a")->map);
  PointSet ps = sample(F, Box::cube(4, -2, 2), opts(20, 2));
  const double diag = ps.leaf_diagonal;
  ASSERT_GT(diag, 0);
  // Bucket the points on a (z, w) grid of cell size diag for the nearest-point search.
  const int G = static_cast<int>(std::ceil(4 / diag));
  std::vector<std::vector<size_t>> grid(G * G);
  auto cell = [&](double v) { return std::clamp(static_cast<int>((v + 2) / diag), 0, G - 1); };
  for (size_t i = 0; i < ps.size(); ++i) grid[cell(ps.positions64[i * 4 + 2]) * G + cell(ps.positions64[i * 4 + 3])].push_back(i);
  double worst = 0;
  int checked = 0;
  for (int a = 0; a <= 200; ++a)
    for (int b = 0; b <= 200; ++b) {
      double z = -2 + 4.0 * a / 200, w = -2 + 4.0 * b / 200;
      double q[4] = {z * z - w * w, 2 * z * w, z, w};
      if (std::fabs(q[0]) > 2 || std::fabs(q[1]) > 2) continue;
      double best = INFINITY;
      for (int dz = -1; dz <= 1; ++dz)
        for (int dw = -1; dw <= 1; ++dw) {
          int cz = cell(z) + dz, cw = cell(w) + dw;
          if (cz < 0 || cw < 0 || cz >= G || cw >= G) continue;
          for (size_t i : grid[cz * G + cw]) {
            double d = 0;
            for (int j = 0; j < 4; ++j) d += std::pow(ps.positions64[i * 4 + j] - q[j], 2);
            best = std::min(best, d);
          }
        }
      worst = std::max(worst, std::sqrt(best));
      ++checked;
    }
  EXPECT_GT(checked, 5000);
  EXPECT_LT(worst, diag) << "a part of the surface has no point within a leaf diagonal";
}

TEST(Sampler, MatchesThePapersCounts) {
  // docs/DESIGN.md §2: depth 28 with 2 refinements against Table 4. The paper's counts are 16 x the
  // leaves of a half-open zero test (lo < 0 <= hi); surf4's closed test also keeps the boxes
  // that touch S only on their boundary, which on the dyadic grid is not rare for these
  // polynomial maps: exact leaf counts (closed / half-open) are a: 107304 / 98366 and
  // d: 67600 / 63504 (bench/RESULTS.md). So: exactly 16 x leaves, and the leaves within
  // the closed test's known surplus of the paper's.
  struct Row { const char* name; double paper; uint64_t closed_leaves; };
  for (Row r : {Row{"a", 1574720, 107304}, Row{"d", 1016064, 67600}}) {
    Tape F = compile_map(find_preset(r.name)->map);
    SampleOptions o = opts(28, 2);
    o.double_positions = false;
    SampleStats st;
    PointSet ps = sample(F, Box::cube(4, -2, 2), o, &st);
    EXPECT_EQ(st.leaves, r.closed_leaves) << r.name;
    EXPECT_EQ(ps.size(), 16 * st.leaves) << r.name << ": every seed and candidate converges";
    EXPECT_NEAR(static_cast<double>(ps.size()) / r.paper, 1.0, 0.10)
        << r.name << ": " << ps.size() << " points, paper " << r.paper;
    EXPECT_EQ(st.refine_points.size(), 2u);
  }
}

TEST(Sampler, SameBitsForAnyThreadCount) {
  Tape F = compile_map(find_preset("f")->map);
  SampleOptions o1 = opts(18, 2, 1), o2 = opts(18, 2, 2), o8 = opts(18, 2, 8);
  PointSet a = sample(F, Box::cube(4, -2, 2), o1);
  PointSet b = sample(F, Box::cube(4, -2, 2), o2);
  PointSet c = sample(F, Box::cube(4, -2, 2), o8);
  ASSERT_GT(a.size(), 1000u);
  EXPECT_EQ(a.data, b.data);
  EXPECT_EQ(a.data, c.data);
  EXPECT_EQ(a.positions64, c.positions64);
  // A different seed moves the refined points.
  SampleOptions o3 = o2;
  o3.seed = 7;
  EXPECT_NE(sample(F, Box::cube(4, -2, 2), o3).data, a.data);
}

TEST(Sampler, RefineKeepAndPaperProjector) {
  Tape F = compile_map(find_preset("d")->map);
  SampleStats s0, s1;
  PointSet plain = sample(F, Box::cube(4, -2, 2), opts(16, 1), &s0);
  SampleOptions keep = opts(16, 1);
  keep.refine_keep = true;
  PointSet kept = sample(F, Box::cube(4, -2, 2), keep, &s1);
  EXPECT_EQ(kept.size(), plain.size() + s1.seeds);
  SampleOptions paper = opts(16, 1);
  paper.projector = ProjectorKind::Paper;
  PointSet pp = sample(F, Box::cube(4, -2, 2), paper);
  EXPECT_GT(pp.size(), 0u);
  expect_on_surface(F, pp);
}

TEST(Sampler, CertifiesRegularLeaves) {
  Tape F = compile_map(find_preset("d")->map);
  SampleOptions o = opts(20, 0);
  o.certify = true;
  SampleStats st;
  sample(F, Box::cube(4, -2, 2), o, &st);
  EXPECT_GT(st.certified, st.leaves / 2);  // the Clifford torus is regular everywhere
  EXPECT_LE(st.certified, st.leaves);
}

// A cone has a singular vertex: the leaves around it cannot be certified (no 2x2 minor of the
// interval Jacobian excludes 0 there), the leaves far from it can. The certificate therefore
// says something, and the batched evaluation behind it agrees with the single-box one.
TEST(Sampler, CertificateFailsOnlyNearASingularPoint) {
  Tape F = compile_map("x^2 + y^2 - z^2, w - 0.3");
  SampleOptions o = opts(20, 0);
  o.certify = true;
  SampleStats st;
  sample(F, Box::cube(4, -2, 2), o, &st);
  ASSERT_GT(st.leaves, 100u);
  EXPECT_LT(st.certified, st.leaves);
  EXPECT_GT(st.certified, st.leaves / 2);
  // The same leaves, box by box through the single-box interval Jacobian.
  KdExplorer ex(F, Box::cube(4, -2, 2), 20, 1u << 30);
  const ExploreResult r = ex.run(true, {});
  ASSERT_EQ(r.leaves.size(), st.leaves);
  IntervalJacobianEvaluator je(F);
  uint64_t single = 0, near_vertex_uncertified = 0;
  for (std::size_t i = 0; i < r.leaves.size(); ++i) {
    const Box b = ex.cell_box(r.leaves[i]);
    Interval box[4], value[2], jac[8];
    for (int d = 0; d < 4; ++d) box[d] = Interval(b.lo[d], b.hi[d]);
    je.eval(box, value, jac);
    bool ok = false;
    for (int a = 0; a < 4 && !ok; ++a)
      for (int c = a + 1; c < 4 && !ok; ++c) {
        // The (a, c) minor of [J0; J1], outward rounded like the sampler's certificate.
        bool clip = false;
        const Interval p = apply_interval(Opcode::Mul, jac[a], jac[4 + c], 0, clip);
        const Interval q = apply_interval(Opcode::Mul, jac[c], jac[4 + a], 0, clip);
        const Interval minor = apply_interval(Opcode::Sub, p, q, 0, clip);
        ok = !minor.empty() && (minor.lo > 0 || minor.hi < 0);
      }
    single += ok;
    EXPECT_EQ(static_cast<bool>(r.certified[i]), ok) << "leaf " << i;
    const bool near = std::abs(b.lo[0]) < 0.2 && std::abs(b.lo[1]) < 0.2 && std::abs(b.lo[2]) < 0.2;
    near_vertex_uncertified += near && !r.certified[i];
  }
  EXPECT_EQ(single, r.certified_count);
  EXPECT_GT(near_vertex_uncertified, 0u);
}

TEST(Sampler, RejectsBadInput) {
  Tape F = compile_map(find_preset("a")->map);
  SampleOptions o = opts(10, 0);
  EXPECT_THROW(sample(F, Box::cube(3, -2, 2), o), SampleError);        // dimension mismatch
  Box bad = Box::cube(4, -2, 2);
  bad.hi[2] = bad.lo[2];
  EXPECT_THROW(sample(F, bad, o), SampleError);                        // lo >= hi
  SampleOptions deep = o;
  deep.depth = 61;
  EXPECT_THROW(sample(F, Box::cube(4, -2, 2), deep), SampleError);     // depth over 60
  Tape three = compile_map("x, y, z, w");
  EXPECT_THROW(sample(three, Box::cube(4, -2, 2), o), SampleError);    // m >= n
}

TEST(Sampler, StopsOnThickZeroSets) {
  for (const char* map : {"x*0, y*0", "max(x, 0), y"}) {
    Tape F = compile_map(map);
    SampleOptions o = opts(28, 2);
    try {
      sample(F, Box::cube(4, -2, 2), o);
      FAIL() << map << " was sampled";
    } catch (const SampleError& e) {
      std::string what = e.what();
      EXPECT_NE(what.find("thick"), std::string::npos) << what;
      EXPECT_NE(what.find("boxes survive"), std::string::npos) << what;
    }
  }
}

// Sampling under an address-space limit: what the request would need is known once the
// leaves are counted, so a request too big for the limit is refused then, with the knobs to
// turn, instead of allocating until std::bad_alloc.
TEST(Sampler, RefusesWorkThatCannotFitBeforeMakingPoints) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space for its shadow: RLIMIT_AS cannot apply";
#endif
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_AS, &old), 0);
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  ASSERT_NE(f, nullptr);
  double pages = 0;
  ASSERT_EQ(std::fscanf(f, "%lf", &pages), 1);
  std::fclose(f);
  // 1.5 GB above the current size: room for the threads and the explorer, not for the
  // 2000-odd leaves of preset a at depth 16 each refined into 5^8 points (about 40 GB).
  rlimit lim = old;
  lim.rlim_cur = static_cast<rlim_t>(pages * static_cast<double>(sysconf(_SC_PAGE_SIZE)) + 1.5e9);
  if (old.rlim_cur != RLIM_INFINITY && old.rlim_cur < lim.rlim_cur) GTEST_SKIP() << "already under a tighter ulimit -v";
  ASSERT_EQ(setrlimit(RLIMIT_AS, &lim), 0);
  Tape F = compile_map(find_preset("a")->map);
  SampleOptions o = opts(16, 8);
  o.refine_keep = true;
  std::string what;
  try {
    sample(F, Box::cube(4, -2, 2), o);
  } catch (const SampleError& e) {
    what = e.what();
  } catch (const std::bad_alloc&) {
    what = "bad_alloc";
  }
  // The same request within the limit (refine 2) runs.
  SampleOptions small = opts(16, 2);
  size_t points = 0;
  EXPECT_NO_THROW(points = sample(F, Box::cube(4, -2, 2), small).size());
  setrlimit(RLIMIT_AS, &old);
  EXPECT_NE(what.find("does not fit"), std::string::npos) << what;
  EXPECT_NE(what.find("ulimit -v"), std::string::npos) << what;
  EXPECT_NE(what.find("--refine-keep"), std::string::npos) << what;
  EXPECT_NE(what.find("lower --depth"), std::string::npos) << what;
  EXPECT_GT(points, 1000u);
}

TEST(Sampler, WideAndTinyDomains) {
  // Far from the origin F's terms are huge and round at a huge absolute level: points
  // converge at F's own rounding level there. The graph of U = V^2 on [-1e10, 1e10]^4 and
  // the plane on a box of side 1e-300.
  Tape a = compile_map(find_preset("a")->map);
  SampleStats st;
  PointSet wide = sample(a, Box::cube(4, -1e10, 1e10), opts(16, 1), &st);
  EXPECT_GT(st.leaves, 0u);
  EXPECT_GT(wide.size(), st.leaves) << "points converge on a wide domain";
  Tape plane = compile_map("x - 1e-301, y");
  PointSet tiny = sample(plane, Box::cube(4, 0, 1e-300), opts(12, 0));
  EXPECT_GT(tiny.size(), 10u);
  for (size_t i = 0; i < wide.size(); ++i) {
    const double* p = &wide.positions64[i * 4];
    ASSERT_LE(std::fabs(p[0] - (p[2] * p[2] - p[3] * p[3])), 1e-12 * (p[2] * p[2] + p[3] * p[3]) + 1e-6);
  }
  // A domain wider than the largest double is refused with a reason.
  try {
    sample(a, Box::cube(4, -1e308, 1e308), opts(8, 0));
    FAIL() << "a domain of width 2e308 was sampled";
  } catch (const SampleError& e) {
    EXPECT_NE(std::string(e.what()).find("too wide"), std::string::npos) << e.what();
  }
}

TEST(Sampler, ClampsAbsurdThreadCounts) {
  Tape F = compile_map(find_preset("d")->map);
  SampleStats st;
  PointSet a = sample(F, Box::cube(4, -2, 2), opts(12, 1, 10000000), &st);
  EXPECT_LE(st.threads, max_thread_count());
  EXPECT_EQ(a.data, sample(F, Box::cube(4, -2, 2), opts(12, 1, 1)).data);
}

// FNV-1a over the bytes of a point set's arrays.
template <class V>
uint64_t digest(const V& v) {
  uint64_t h = 0xcbf29ce484222325ull;
  const auto* p = reinterpret_cast<const unsigned char*>(v.data());
  for (size_t i = 0; i < v.size() * sizeof(v[0]); ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

// The sample's bits, pinned: the images and the tests downstream depend on them, so a change
// of arithmetic or order anywhere in exploration, seeding or refinement (a faster kernel, a
// different batch layout) must show here, and be made on purpose. Polynomial presets only:
// their arithmetic is IEEE operations throughout, the same on every x86-64 vector width.
TEST(Sampler, PointsArePinnedBitForBit) {
  const Tape a = compile_map(find_preset("a")->map), b = compile_map(find_preset("b")->map);
  // What `surf4 sample --preset a --depth 16` writes (float positions feed the refinement).
  SampleOptions o = opts(16, 2, 2);
  o.double_positions = false;
  const PointSet pa = sample(a, Box::cube(4, -2, 2), o);
  EXPECT_EQ(pa.size(), 16u * 2096u);
  EXPECT_EQ(digest(pa.data), 4122081011492082421ull);
  // Double positions (what `surf4 profile` asks for) refine from the unrounded points.
  const PointSet pd = sample(a, Box::cube(4, -2, 2), opts(16, 2, 1));
  EXPECT_EQ(digest(pd.data), 12327157954603562968ull);
  EXPECT_EQ(digest(pd.positions64), 3476731463532286183ull);
  // --refine-keep: parents before their candidates.
  SampleOptions keep = opts(14, 2, 1);
  keep.refine_keep = true;
  keep.double_positions = false;
  EXPECT_EQ(digest(sample(b, Box::cube(4, -2, 2), keep).data), 1569547778141855420ull);
  // Candidates that do not converge (preset g, `surf4 sample --preset g --depth 14`): the
  // stores of the converged lanes skip them, eight lanes at a time or one by one.
  const Tape g = compile_map(find_preset("g")->map);
  SampleOptions og = opts(14, 2, 2);
  og.double_positions = false;
  const PointSet pg = sample(g, Box::cube(4, -2, 2), og);
  EXPECT_EQ(pg.size(), 40940u);
  EXPECT_EQ(digest(pg.data), 5221157349185412469ull);
}

}  // namespace
}  // namespace surf4
