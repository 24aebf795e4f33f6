// Surfel splatting in the splatter (docs/DESIGN.md §5, "Surfels"): a single surfel covers its
// analytic ellipse, edge-on discs keep a minimum width, mean is order independent, point mode is
// bit for bit what it was, and the presets render without holes or speckle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "bench/bench_points.h"
#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/io/point_io.h"
#include "core/render/surfel.h"
#include "core/scene/preset_looks.h"
#include "core/sample/sampler.h"
#include "core/shade/colormap.h"
#include "pipeline/scene_render.h"
#include "raster/splatter.h"
#include "tests/support/image_metrics.h"

namespace surf4 {
namespace {

// One point at the origin with frame (v1, v2) and radius r, seen along the XY-plane with
// NDC = (x, y): a W×W image has W/2 pixels per unit.
Image one_surfel(const std::array<float, 4>& v1, const std::array<float, 4>& v2, float r, int W,
                 Composite composite = Composite::Mean, float scale = 1.0f) {
  PointSet ps;
  float rec[12] = {0, 0, 0, 0};
  std::copy(v1.begin(), v1.end(), rec + 4);
  std::copy(v2.begin(), v2.end(), rec + 8);
  ps.data.assign(rec, rec + 12);
  ps.radius = {r};
  const SplatPoints sp = make_splat_points(ps, std::vector<float>{1.0f}, {});
  View v;
  v.width = v.height = W;
  FrameUniforms u = frame_uniforms(v, shade::Illumination{}, *shade::find_colormap("gray"), 0.0, 1.0);
  u.view.ndc_scale = shade::vec2(1.0f, 1.0f);
  SplatSettings st;
  st.splat = SplatMode::Surfel;
  st.composite = composite;
  st.surfel_scale = scale;
  st.background = {0, 0, 0, 0};
  Splatter splatter(2);
  return splatter.render(sp, u, st);
}

std::size_t covered(const Image& im) {
  std::size_t n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) n += im.channel(x, y, 3) > 0.0f;
  return n;
}

// The analytic footprint: q < 4 for V = σ²JJᵀ + ½I, area 4π·√det V.
double ellipse_area(double jxx, double jxy, double jyx, double jyy, double sigma) {
  const double s2 = sigma * sigma;
  const double vxx = s2 * (jxx * jxx + jxy * jxy) + 0.5, vyy = s2 * (jyx * jyx + jyy * jyy) + 0.5;
  const double vxy = s2 * (jxx * jyx + jxy * jyy);
  return 4.0 * std::numbers::pi * std::sqrt(vxx * vyy - vxy * vxy);
}

TEST(Surfel, SingleSurfelCoversItsAnalyticEllipse) {
  const int W = 256;
  const double ppu = W / 2.0;
  {  // face-on: a circle of truncation radius 2·√(σ²ppu² + ½)
    const Image im = one_surfel({1, 0, 0, 0}, {0, 1, 0, 0}, 0.04f, W);
    const double want = ellipse_area(ppu, 0, 0, ppu, 0.04);
    EXPECT_NEAR(double(covered(im)), want, 0.03 * want);
  }
  {  // tilted by 60° out of the screen plane along x: the x axis shrinks by cos 60°
    const float c = 0.5f, s = std::sqrt(3.0f) / 2.0f;
    const Image im = one_surfel({c, 0, s, 0}, {0, 1, 0, 0}, 0.04f, W);
    const double want = ellipse_area(ppu * c, 0, 0, ppu, 0.04);
    EXPECT_NEAR(double(covered(im)), want, 0.03 * want);
    // Wider along y than along x.
    int xs = 0, ys = 0;
    for (int i = 0; i < W; ++i) xs += im.channel(i, W / 2, 3) > 0, ys += im.channel(W / 2, i, 3) > 0;
    EXPECT_GT(ys, xs + 8);
  }
  {  // a general frame, through the surfel scale
    const float a = 0.6f, b = 0.8f;
    const Image im = one_surfel({a, 0, b, 0}, {0, b, 0, -a}, 0.02f, W, Composite::Over, 2.0f);
    const double want = ellipse_area(ppu * a, 0, 0, ppu * b, 0.04);
    EXPECT_NEAR(double(covered(im)), want, 0.03 * want);
  }
}

TEST(Surfel, EdgeOnDiscsKeepAMinimumWidth) {
  const int W = 64;
  // The frame ⟂ the screen plane: J = 0, the low-pass alone (V = ½I, q < 4 within √2 px).
  const Image dot = one_surfel({0, 0, 1, 0}, {0, 0, 0, 1}, 0.5f, W);
  EXPECT_EQ(covered(dot), 4u);  // the centre (32, 32) is a pixel corner: the 4 pixels around it
  // A disc seen edge-on along x: a segment, still >= 2 pixels thick across it.
  const Image line = one_surfel({1, 0, 0, 0}, {0, 0, 1, 0}, 0.2f, W);
  int thick = 0, long_ = 0;
  for (int i = 0; i < W; ++i) thick += line.channel(W / 2, i, 3) > 0, long_ += line.channel(i, W / 2, 3) > 0;
  EXPECT_GE(thick, 2);
  EXPECT_GT(long_, 4 * thick);
  // Nothing vanishes: radius 0 still lights the low-pass footprint.
  EXPECT_EQ(covered(one_surfel({1, 0, 0, 0}, {0, 1, 0, 0}, 0.0f, W)), 4u);
}

// The splatter covers a footprint's box with 16-pixel blocks in per-band buffers (docs/DESIGN.md
// §5, "The splatter"): whatever the block tiling (4 × 4, 8 × 2, several column groups), a box cut
// by the image's edges or by a band boundary (bands of 16 rows at this width), the pixels it
// covers are exactly those where the shared weight is positive, and each carries the point's
// colour.
TEST(Surfel, BlockRasterCoversExactlyThePixelsOfPositiveWeight) {
  const int W = 4096, H = 64;
  struct Case {
    float wx, wy, r;  // window position, radius
  };
  const Case cases[] = {{4095.3f, 15.8f, 0.002f}, {2.2f, 31.9f, 0.0005f}, {1000.5f, 48.1f, 0.0012f},
                        {3000.7f, 0.4f, 0.0f},    {4094.9f, 63.2f, 0.0009f}, {2047.5f, 16.0f, 0.004f}};
  for (const Case& c : cases) {
    PointSet ps;
    const float rec[12] = {(c.wx - 2048.0f) / 2048.0f, (c.wy - 32.0f) / 32.0f / 64.0f, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0};
    ps.data.assign(rec, rec + 12);
    ps.radius = {c.r};
    const SplatPoints sp = make_splat_points(ps, std::vector<float>{1.0f}, {});
    View v;
    v.width = W, v.height = H;
    FrameUniforms u = frame_uniforms(v, shade::Illumination{}, *shade::find_colormap("gray"), 0.0, 1.0);
    u.view.ndc_scale = shade::vec2(1.0f, 64.0f);  // 2048 pixels per unit on both axes
    SplatSettings st;
    st.splat = SplatMode::Surfel;
    st.composite = Composite::Mean;
    st.surfel_scale = 1.0f;
    st.background = {0, 0, 0, 0};
    st.format = Image::Format::RGBAF32;
    Splatter splatter(2);
    const Image im = splatter.render(sp, u, st);
    // The same shared functions the splatter runs.
    const shade::vec2 half(0.5f * W, 0.5f * H);
    const shade::vec4 p(sp.px[0], sp.py[0], sp.pz[0], sp.pw[0]);
    const shade::vec2 win = shade::surf4_window(shade::surf4_ndc(p, u.view), half);
    const shade::vec4 cov = shade::surf4_surfel_covariance(shade::vec4(sp.ax[0], sp.ay[0], sp.az[0], sp.aw[0]),
                                                           shade::vec4(sp.bx[0], sp.by[0], sp.bz[0], sp.bw[0]), c.r, u.view, half);
    const shade::vec4 conic = shade::surf4_surfel_conic(cov, 1.0f);
    std::size_t want = 0, wrong = 0, colour_off = 0;
    float r0 = -1.0f;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const shade::vec2 d((static_cast<float>(x) + 0.5f) - win.x, (static_cast<float>(y) + 0.5f) - win.y);
        const bool in = shade::surf4_surfel_weight(d, conic) > 0.0f;
        want += in;
        wrong += in != (im.channel(x, y, 3) > 0.0f);
        if (in) {
          if (r0 < 0.0f) r0 = im.channel(x, y, 0);
          colour_off += std::abs(im.channel(x, y, 0) - r0) > 1e-6f;
        }
      }
    EXPECT_GT(want, 0u) << c.wx << "," << c.wy;
    EXPECT_EQ(wrong, 0u) << c.wx << "," << c.wy << " r " << c.r << ": " << want << " pixels wanted";
    EXPECT_EQ(colour_off, 0u) << c.wx << "," << c.wy;
  }
}

// EWA's normalisation: the low-pass spreads a disc's weight instead of adding to it, so the
// weight summed over the pixels is that of the unfiltered disc, σ²·|det J| up to a constant,
// from discs far below a pixel (the low-pass alone sets the footprint) to discs of many
// pixels, face on or tilted. Without it a sub-pixel disc's sum would be √det V/(σ²|det J|)
// times too large: a pixel-sized grain where sheets of different σ overlap under mean.
TEST(SurfelWeight, PixelSumIsTheUnfilteredDiscsAtEveryFootprintSize) {
  shade::Surf4View view;
  view.m1 = shade::vec4(1, 0, 0, 0);
  view.m2 = shade::vec4(0, 1, 0, 0);
  view.center = shade::vec4(0, 0, 0, 0);
  view.ndc_scale = shade::vec2(1, 1);
  const shade::vec2 half(64.0f, 64.0f);  // 64 pixels per unit
  const float c = 0.5f * std::sqrt(0.5f);
  const shade::vec4 tilted(c, c, std::sqrt(1.0f - 2.0f * c * c), 0.0f);
  std::vector<double> ratio;
  for (const shade::vec4& v1 : {shade::vec4(1, 0, 0, 0), tilted})
    for (float sigma_px : {0.05f, 0.2f, 2.0f, 6.0f}) {
      const shade::vec4 cov = shade::surf4_surfel_covariance(v1, shade::vec4(0, 1, 0, 0), sigma_px / 64.0f, view, half);
      const shade::vec4 conic = shade::surf4_surfel_conic(cov, 1.0f);
      double sum = 0;
      for (int y = -40; y <= 40; ++y)
        for (int x = -40; x <= 40; ++x)
          sum += shade::surf4_surfel_weight(shade::vec2(x + 0.37f, y - 0.21f), conic);
      const double own = double(sigma_px) * sigma_px * std::abs(double(v1.x));  // σ²·|det J| in px²
      EXPECT_NEAR(cov.w, std::max(own, 1.0 / 64.0), 1e-4 * own + 1e-7) << sigma_px;
      if (own >= 1.0 / 64.0) ratio.push_back(sum / own);
    }
  ASSERT_GE(ratio.size(), 4u);
  const auto [lo, hi] = std::minmax_element(ratio.begin(), ratio.end());
  EXPECT_LT(*hi / *lo, 1.05) << *lo << " .. " << *hi;
}

// The Clifford torus at random parameters (bench/bench_points.h's generator).
PointSet torus(std::size_t n, uint64_t seed) { return bench::clifford_torus(n, seed); }

struct TorusFrame {
  SplatPoints points;
  FrameUniforms uniforms;
};

TorusFrame torus_frame(const PointSet& ps, int w, int h) {
  std::vector<float> t(ps.size()), d(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) {
    t[i] = ps.point(i)[0] + ps.point(i)[3];
    d[i] = 0.05f + 0.5f * static_cast<float>(i % 97) / 97.0f;
  }
  ViewSpec spec;
  spec.angles_deg = {30, 20, 40, 10, 25, 15};
  spec.width = w;
  spec.height = h;
  const View view = resolve_view(spec, &ps);
  return {make_splat_points(ps, t, d), frame_uniforms(view, shade::Illumination{}, *shade::find_colormap("viridis"), -2.0, 2.0)};
}

uint64_t fnv(const void* p, std::size_t n) {
  uint64_t h = 1469598103934665603ull;
  const auto* b = static_cast<const unsigned char*>(p);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

// Point mode is bit for bit the splatter before surfels: FNV-1a digests of these frames made by
// the splatter at commit e43dff2 (the parent of the surfel work), every composite that existed
// then, sizes 1 and 3, 8-bit and float output.
TEST(Surfel, PointModeIsUnchangedBitForBit) {
  struct Digest {
    int composite, size, float_output;
    uint64_t fnv;
  };
  const Digest digests[] = {
      {0, 1, 0, 0xdb4c588474518462ull}, {0, 1, 1, 0x6b72cc615c4df03aull}, {0, 3, 0, 0xc29588043f864a70ull},
      {0, 3, 1, 0x97f4c6356ae77cb4ull}, {1, 1, 0, 0xe0f14a81195fda9eull}, {1, 1, 1, 0x65fbed5ae7c5e445ull},
      {1, 3, 0, 0xda8d7c8cae085bd9ull}, {1, 3, 1, 0x122e9c25e9dcc8beull}, {2, 1, 0, 0xb2c75007e920dfc8ull},
      {2, 1, 1, 0x62de8abf50497540ull}, {2, 3, 0, 0x25a1b1ac1544d73aull}, {2, 3, 1, 0xe67c24364cf576a5ull},
  };
  const PointSet ps = torus(60000, 7);
  const TorusFrame f = torus_frame(ps, 256, 192);
  Splatter splatter(2);
  for (const Digest& d : digests) {
    SplatSettings s;
    s.composite = Composite(d.composite);
    s.point_size = d.size;
    s.format = d.float_output ? Image::Format::RGBAF32 : Image::Format::RGBA8;
    s.background = {0.1f, 0.2f, 0.3f, 1.0f};
    const Image im = splatter.render(f.points, f.uniforms, s);
    const uint64_t h = d.float_output ? fnv(im.rgbaf.data(), im.rgbaf.size() * 4) : fnv(im.rgba8.data(), im.rgba8.size());
    EXPECT_EQ(h, d.fnv) << composite_name(s.composite) << " size " << d.size << (d.float_output ? " float" : " 8-bit");
  }
}

// Mean sums w·colour and w in float in buffer order; another order changes only the rounding of
// the sums. Bound: with n terms of one sign a float sum's relative error is below n·2⁻²⁴; a pixel
// here sums < 200 surfels, so numerator and denominator move by < 1.2e-5 relative and the colour
// (<= 1) by < 2.4e-5. Coverage is identical (it does not depend on sums), and the radius estimate
// does not depend on the order.
TEST(Surfel, MeanIsOrderIndependent) {
  const PointSet ps = torus(150000, 3);
  PointSet shuffled = ps;
  std::vector<std::size_t> perm(ps.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), std::mt19937_64(11));
  for (std::size_t i = 0; i < perm.size(); ++i) std::memcpy(shuffled.point(i), ps.point(perm[i]), 12 * sizeof(float));
  const TorusFrame a = torus_frame(ps, 320, 240), b = torus_frame(shuffled, 320, 240);
  // The transfer values and distances follow the points (torus_frame derives d from the index:
  // make it a function of the position instead, for both).
  TorusFrame fa = torus_frame(ps, 320, 240), fb = torus_frame(shuffled, 320, 240);
  for (auto* f : {&fa, &fb})
    for (std::size_t i = 0; i < f->points.count; ++i) f->points.d[i] = 0.3f + 0.2f * f->points.px[i];
  SplatSettings s;
  s.splat = SplatMode::Surfel;
  s.composite = Composite::Mean;
  s.format = Image::Format::RGBAF32;
  s.background = {0, 0, 0, 0};
  Splatter splatter(2);
  const Image ia = splatter.render(fa.points, fa.uniforms, s), ib = splatter.render(fb.points, fb.uniforms, s);
  float worst = 0;
  std::size_t cov = 0;
  for (std::size_t p = 0; p < ia.pixels(); ++p) {
    ASSERT_EQ(ia.rgbaf[4 * p + 3] > 0, ib.rgbaf[4 * p + 3] > 0) << "pixel " << p;
    cov += ia.rgbaf[4 * p + 3] > 0;
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(ia.rgbaf[4 * p + c] - ib.rgbaf[4 * p + c]));
  }
  EXPECT_GT(cov, ia.pixels() / 4);
  EXPECT_LT(worst, 2.4e-5f);
  // In 8 bits: at most one level, on a few pixels.
  s.format = Image::Format::RGBA8;
  const Image ja = splatter.render(fa.points, fa.uniforms, s), jb = splatter.render(fb.points, fb.uniforms, s);
  std::size_t off = 0;
  for (std::size_t i = 0; i < ja.rgba8.size(); ++i) {
    ASSERT_LE(std::abs(int(ja.rgba8[i]) - int(jb.rgba8[i])), 1);
    off += ja.rgba8[i] != jb.rgba8[i];
  }
  EXPECT_LT(off, ja.rgba8.size() / 1000);
  (void)a, (void)b;
}

// Surfel frames, like point frames, are the same bits for any thread count (fixed chunks and
// bands; the radius and weight estimate writes each point's values from a fixed order).
TEST(Surfel, SameImageForAnyThreadCount) {
  const PointSet ps = torus(120000, 9);
  const TorusFrame f = torus_frame(ps, 300, 200);
  for (Composite c : {Composite::Mean, Composite::Over, Composite::Add, Composite::Max}) {
    SplatSettings s;
    s.splat = SplatMode::Surfel;
    s.composite = c;
    s.format = Image::Format::RGBAF32;
    Splatter one(1), two(2);
    const Image a = one.render(f.points, f.uniforms, s), b = two.render(f.points, f.uniforms, s);
    ASSERT_EQ(a.rgbaf.size(), b.rgbaf.size());
    EXPECT_EQ(std::memcmp(a.rgbaf.data(), b.rgbaf.data(), a.rgbaf.size() * sizeof(float)), 0) << composite_name(c);
  }
}

TEST(Surfel, RadiusEstimateIsOrderIndependentAndScalesWithSpacing) {
  const PointSet ps = torus(40000, 5);
  PointSet rev = ps;
  for (std::size_t i = 0; i < ps.size(); ++i) std::memcpy(rev.point(i), ps.point(ps.size() - 1 - i), 12 * sizeof(float));
  const SplatPoints a = make_splat_points(ps, {}, {}), b = make_splat_points(rev, {}, {});
  std::vector<float> ra(a.count), rb(b.count);
  estimate_surfel_radii(a, ra.data());
  estimate_surfel_radii(b, rb.data());
  for (std::size_t i = 0; i < ra.size(); ++i) ASSERT_EQ(ra[i], rb[ra.size() - 1 - i]) << i;
  // The torus has area 4π²; each point's share is 4π²/n = π·r², so r ≈ √(4π/n) on average.
  std::vector<float> s = ra;
  std::sort(s.begin(), s.end());
  const double expect = std::sqrt(4.0 * std::numbers::pi / double(ps.size()));
  EXPECT_NEAR(s[s.size() / 2], expect, 0.25 * expect);
  // Four times the points: half the radius.
  const PointSet dense = torus(160000, 6);
  const SplatPoints c = make_splat_points(dense, {}, {});
  std::vector<float> rc(c.count);
  estimate_surfel_radii(c, rc.data());
  std::sort(rc.begin(), rc.end());
  EXPECT_NEAR(rc[rc.size() / 2] / s[s.size() / 2], 0.5, 0.06);
}

// A point file's radius column: read back, and refused when negative or not a number.
TEST(Surfel, RadiusColumnInPointFiles) {
  const std::string dir = ::testing::TempDir();
  PointSet ps = torus(10, 1);
  ps.radius.resize(10);
  for (int i = 0; i < 10; ++i) ps.radius[i] = 0.01f * float(i);
  for (const char* ext : {".ply", ".csv"}) {
    const std::string path = dir + "/surfel_radius" + ext;
    write_points(ps, path);
    const PointSet back = read_points(path);
    EXPECT_EQ(back.data.size(), ps.data.size()) << ext;
    EXPECT_EQ(back.radius, ps.radius) << ext;
    for (std::size_t i = 0; i < ps.data.size(); ++i) ASSERT_EQ(back.data[i], ps.data[i]) << ext;
  }
  // Files without the column still read (and render: the radius is then estimated).
  ps.radius.clear();
  write_points(ps, dir + "/surfel_noradius.csv");
  EXPECT_TRUE(read_points(dir + "/surfel_noradius.csv").radius.empty());
  for (const char* bad : {"-0.5", "nan", "inf"}) {
    const std::string path = dir + "/surfel_bad.csv";
    std::ofstream(path) << "x,y,z,w,t1x,t1y,t1z,t1w,t2x,t2y,t2z,t2w,radius\n"
                        << "0,0,0,0,1,0,0,0,0,1,0,0,0.1\n"
                        << "1,0,0,0,1,0,0,0,0,1,0,0," << bad << "\n";
    try {
      read_points(path);
      ADD_FAILURE() << "radius " << bad << " accepted";
    } catch (const PointFileError& e) {
      EXPECT_NE(std::string(e.what()).find("point 1: radius"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("not a finite number >= 0"), std::string::npos) << e.what();
    }
  }
  {  // binary PLY with a negative radius
    const std::string path = dir + "/surfel_bad.ply";
    std::ofstream f(path, std::ios::binary);
    f << "ply\nformat binary_little_endian 1.0\nelement vertex 1\n";
    for (const char* n : {"x", "y", "z", "w", "t1x", "t1y", "t1z", "t1w", "t2x", "t2y", "t2z", "t2w", "radius"})
      f << "property float " << n << "\n";
    f << "end_header\n";
    const float rec[13] = {0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1.0f};
    f.write(reinterpret_cast<const char*>(rec), sizeof rec);
    f.close();
    EXPECT_THROW(read_points(path), PointFileError);
  }
}

// The targets on sampled presets at their demo views and default sampling: hole fraction
// <= 0.1 % and speckle <= 0.6 grey levels with surfel+mean at the default surfel scale.
void check_preset(const char* preset, const std::vector<int>& sizes) {
  const PresetLook* look = find_preset_look(preset);
  ASSERT_NE(look, nullptr) << preset;
  const PointSet ps = sample(compile_map(find_preset(preset)->map), Box::cube(4, -2, 2), SampleOptions{});
  Scene s = look_scene(*look);
  SceneSurface surface;
  surface.map = [&] { return compile_map(find_preset(preset)->map); };
  surface.domain = [] { return Box::cube(4, -2, 2); };
  PreparedScene prep = prepare_scene(s, ps, surface, Image::Format::RGBA8);
  prep.settings.splat = SplatMode::Surfel;
  prep.settings.composite = Composite::Mean;
  prep.settings.background = {0, 0, 0, 0};
  Splatter splatter(0);
  for (int size : sizes) {
    s.width = s.height = size;
    const Image im = splatter.render(prep.points, prep.uniforms(scene_view(s, ps)), prep.settings);
    const metrics::Quality q = metrics::quality(im);
    EXPECT_GT(q.interior, std::size_t(size) * size / 10) << preset << " at " << size;
    EXPECT_LE(q.hole_fraction, 0.001) << preset << " at " << size;
    EXPECT_LE(q.speckle, 0.6) << preset << " at " << size;
  }
}

TEST(SurfelPresets, ClosedTorusD) { check_preset("d", {1024, 2048}); }
TEST(SurfelPresets, SquareRootA) { check_preset("a", {256, 1024, 2048}); }

// The metrics themselves: a full disc has no holes; a disc with every 5th pixel missing has 20 %.
TEST(SurfelMetrics, HoleFractionAndSpeckleOfKnownImages) {
  const int W = 128;
  Image im = Image::make(W, W, Image::Format::RGBA8);
  for (int y = 0; y < W; ++y)
    for (int x = 0; x < W; ++x) {
      const bool in = (x - 64) * (x - 64) + (y - 64) * (y - 64) < 50 * 50;
      uint8_t* p = &im.rgba8[4 * (std::size_t(y) * W + x)];
      p[0] = p[1] = p[2] = in ? 100 : 0;
      p[3] = in ? 255 : 0;
    }
  metrics::Quality q = metrics::quality(im);
  EXPECT_EQ(q.holes, 0u);
  EXPECT_EQ(q.speckle, 0.0);
  for (int y = 0; y < W; ++y)
    for (int x = 0; x < W; ++x)
      if ((x + 2 * y) % 5 == 0) im.rgba8[4 * (std::size_t(y) * W + x) + 3] = 0, im.rgba8[4 * (std::size_t(y) * W + x)] = 0;
  q = metrics::quality(im);
  EXPECT_NEAR(q.hole_fraction, 0.2, 0.01);
}

}  // namespace
}  // namespace surf4
