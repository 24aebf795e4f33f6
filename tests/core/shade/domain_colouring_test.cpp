// Domain colouring: the packing of complex values into the per-point float, and the shading
// source's enhanced phase portrait (hue from the argument, lightness bands of log2|w|, steps).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "core/expr/complex.h"
#include "core/geom/point_set.h"
#include "core/shade/colormap.h"
#include "core/shade/domain_colouring.h"
#include "core/shade/shading.h"

namespace surf4::shade {
namespace {

const float* twilight() { return &find_colormap("twilight")->table[0].x; }

vec4 colour_of(double re, double im, float steps = 0.0f) {
  return surf4_domain_colour(pack_domain_value(re, im), steps, twilight());
}

float brightness(vec4 c) { return c.x + c.y + c.z; }

TEST(DomainColouring, PacksPhaseAndBandExactly) {
  EXPECT_EQ(pack_domain_value(1.0, 0.0), 0.0f);
  EXPECT_EQ(pack_domain_value(0.0, 3.0), 512.0f + std::floor((std::log2(3.0) - 1.0) * 4096.0) / 4096.0f);
  EXPECT_EQ(pack_domain_value(-1.0, 0.0), 1024.0f);
  EXPECT_EQ(pack_domain_value(0.0, -1.0), 1536.0f);
  EXPECT_EQ(pack_domain_value(std::sqrt(2.0), 0.0), 0.5f);
  EXPECT_EQ(pack_domain_value(0.25, 0.0), 0.0f);  // |w| = 2^-2: the start of a band
  EXPECT_EQ(pack_domain_value(0.0, 0.0), 0.0f);
  EXPECT_EQ(pack_domain_value(std::nan(""), 1.0), -1.0f);
  EXPECT_EQ(pack_domain_value(std::numeric_limits<double>::infinity(), 0.0), -1.0f);
  // The phase just below a full turn stays in the last bin.
  EXPECT_LT(pack_domain_value(1.0, -1e-12), 2048.0f);
  EXPECT_GE(pack_domain_value(1.0, -1e-12), 2047.0f);
}

TEST(DomainColouring, LightnessRepeatsInEveryBandAndRisesWithin) {
  for (double theta : {0.3, 1.7, -2.5}) {
    for (double r : {0.3, 1.0, 1.4}) {
      const vec4 a = colour_of(r * std::cos(theta), r * std::sin(theta));
      const vec4 b = colour_of(2 * r * std::cos(theta), 2 * r * std::sin(theta));
      const vec4 c = colour_of(8 * r * std::cos(theta), 8 * r * std::sin(theta));
      EXPECT_NEAR(a.x, b.x, 1e-3f);
      EXPECT_NEAR(a.y, c.y, 1e-3f);
      EXPECT_NEAR(a.z, c.z, 1e-3f);
    }
    // Within the band [1, 2): darkest at 1, brightest just below 2, by the factor 0.55 .. 1.
    const vec4 lo = colour_of(std::cos(theta), std::sin(theta));
    const vec4 hi = colour_of(1.999 * std::cos(theta), 1.999 * std::sin(theta));
    EXPECT_NEAR(brightness(lo) / brightness(hi), 0.55f, 0.01f);
  }
}

TEST(DomainColouring, HueIsTheCyclicColormapAtThePhase) {
  const Colormap& m = *find_colormap("twilight");
  for (double phase : {0.0, 0.125, 0.5, 0.8}) {
    const double a = 2 * std::numbers::pi * phase;
    const vec4 c = colour_of(std::cos(a) * 1.999, std::sin(a) * 1.999);  // lightness ~1
    const vec4 e = m.table[static_cast<std::size_t>(std::lround(phase * 255))];
    EXPECT_NEAR(c.x, e.x, 0.02f) << phase;
    EXPECT_NEAR(c.y, e.y, 0.02f) << phase;
    EXPECT_NEAR(c.z, e.z, 0.02f) << phase;
  }
  // Continuous across the positive real axis (the map is cyclic).
  const vec4 above = colour_of(1.5, 1e-6), below = colour_of(1.5, -1e-6);
  EXPECT_NEAR(above.x, below.x, 0.02f);
  EXPECT_NEAR(above.z, below.z, 0.02f);
}

TEST(DomainColouring, ArgumentStepsAndUndefinedValues) {
  // With 4 steps a quarter turn is one step: darker just after it than just before.
  const double a = std::numbers::pi / 2;
  const vec4 before = colour_of(1.999 * std::cos(a - 0.01), 1.999 * std::sin(a - 0.01), 4.0f);
  const vec4 after = colour_of(1.999 * std::cos(a + 0.01), 1.999 * std::sin(a + 0.01), 4.0f);
  EXPECT_LT(brightness(after), 0.8f * brightness(before));
  const vec4 none = colour_of(std::nan(""), 0.0);
  EXPECT_EQ(none.x, 0.5f);
  EXPECT_EQ(none.y, 0.5f);
  EXPECT_EQ(none.z, 0.5f);
}

TEST(DomainColouring, PointColourSelectsByTheUniform) {
  Surf4Shading s = shading_uniforms(View{}, Illumination{}, -1.0, 1.0);
  const float t = pack_domain_value(0.0, 1.5);
  const vec4 mapped = surf4_colormap(t, s, twilight());
  EXPECT_EQ(surf4_point_colour(t, s, twilight()).x, mapped.x);
  s.domain_colouring = 1.0f;
  const vec4 d = surf4_domain_colour(t, 0.0f, twilight());
  EXPECT_EQ(surf4_point_colour(t, s, twilight()).x, d.x);
  EXPECT_EQ(surf4_point_colour(t, s, twilight()).z, d.z);
}

TEST(DomainColouring, EvaluatesTheComplexValueAtThePoints) {
  PointSet ps;
  ps.dim = 4;
  ps.tangent_dim = 2;
  ps.data.assign(12 * 2, 0.0f);
  ps.data[0] = 0.0f, ps.data[1] = 2.0f;   // u = 2i
  ps.data[12] = -1.0f, ps.data[13] = 0.0f;  // u = -1
  const auto t = evaluate_domain_values(compile_complex_value("u"), ps);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0], 512.0f);
  EXPECT_EQ(t[1], 1024.0f);
}

}  // namespace
}  // namespace surf4::shade
