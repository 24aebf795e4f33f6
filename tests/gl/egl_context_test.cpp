// The EGL path: on a machine with a GPU it renders what the splatter renders; without one,
// `GlContextKind::Egl` is refused with a message that points to OSMesa, and the same code runs
// on Mesa's software EGL device (llvmpipe) so that it is tested here too.
#include <gtest/gtest.h>

#include "gl/gl_context.h"
#include "gl/image_diff.h"
#include "tests/gl/backend_scenes.h"

namespace surf4::test {
namespace {

void expect_matches_splatter(GlRenderer& r) {
  for (Composite mode : {Composite::Over, Composite::Add}) {
    const PreparedScene p = prepare({.name = "egl", .preset = "c", .composite = mode, .point_size = 3});
    const ImageComparison c = compare_images(render_raster(p), r.render(p.points, p.uniforms, p.settings));
    EXPECT_EQ(c.coverage_mismatch, 0u) << r.description();
    EXPECT_TRUE(within(c)) << r.description() << ": mean " << 255 * c.mean_error << "/255";
  }
}

TEST(EglContext, GpuDeviceOrAClearRefusal) {
  try {
    GlRenderer r(GlContextKind::Egl);
    std::printf("[ egl      ] GPU: %s\n", r.description().c_str());
    EXPECT_EQ(r.kind(), GlContextKind::Egl);
    expect_matches_splatter(r);
  } catch (const GlUnavailable& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("EGL"), std::string::npos) << m;
    EXPECT_NE(m.find("--gl-context osmesa"), std::string::npos) << m;
    GTEST_SKIP() << "no GPU here: " << m;
  }
}

TEST(EglContext, SoftwareDeviceRunsTheEglPath) {
  std::unique_ptr<gl::GlContext> context;
  try {
    context = gl::make_egl_context(/*allow_software=*/true);
  } catch (const GlUnavailable& e) {
    GTEST_SKIP() << "no EGL device at all (not even Mesa's software one): " << e.what();
  }
  GlRenderer r(std::move(context), GlContextKind::Egl);
  std::printf("[ egl      ] device: %s\n", r.description().c_str());
  expect_matches_splatter(r);
  // Both kinds in one process, used in turn: each frame binds its own context.
  const PreparedScene p = prepare({.name = "both", .preset = "a"});
  EXPECT_EQ(r.render(p.points, p.uniforms, p.settings).rgba8, render_gl(p).rgba8);
  EXPECT_EQ(render_gl(p).rgba8, r.render(p.points, p.uniforms, p.settings).rgba8);
}

}  // namespace
}  // namespace surf4::test

namespace surf4 {
namespace {

// GL failures are surf4::Errors like every other: no context of the kind asked for is the
// user's to change (exit 2), a driver failure is the machine's (exit 1).
TEST(GlErrors, UnavailableIsAUsageErrorAndDriverFailuresAreSystemErrors) {
  const GlUnavailable unavailable("no GPU");
  const GlError driver("shader did not compile");
  EXPECT_EQ(static_cast<const Error&>(unavailable).category(), ErrorCategory::Usage);
  EXPECT_EQ(static_cast<const Error&>(driver).category(), ErrorCategory::System);
  EXPECT_EQ(exit_status(unavailable.category()), 2);
  EXPECT_EQ(exit_status(driver.category()), 1);
}

}  // namespace
}  // namespace surf4
