// The Renderer conformance suite (tests/support/renderer_conformance.h) on the GL backend: on
// OSMesa, on EGL as `--gl-context egl` makes it (a GPU; skipped where there is none), and on
// EGL over Mesa's software device (llvmpipe), so that the EGL path runs here too. The GL-only
// tests (the point rule at every sub-pixel offset against the splatter, the context, the pasted
// shader source) are in gl_renderer_test.cpp.
#include "gl/gl_context.h"
#include "gl/renderer_factory.h"
#include "tests/gl/backend_scenes.h"
#include "tests/support/renderer_conformance.h"

namespace surf4::test {

INSTANTIATE_TEST_SUITE_P(
    Gl, RendererConformance,
    ::testing::Values(
        RendererBackend{"osmesa", [] { return make_renderer(Backend::Gl, GlContextKind::OSMesa); }, "gl", false},
        RendererBackend{"egl", [] { return make_renderer(Backend::Gl, GlContextKind::Egl); }, "gl", false},
        RendererBackend{"egl_software",
                        []() -> std::unique_ptr<Renderer> {
                          return std::make_unique<GlRenderer>(gl::make_egl_context(/*allow_software=*/true),
                                                              GlContextKind::Egl);
                        },
                        "gl", false}),
    renderer_backend_name);

}  // namespace surf4::test
