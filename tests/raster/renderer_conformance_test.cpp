// The Renderer conformance suite (tests/support/renderer_conformance.h) on the CPU splatter, made
// through make_renderer as every front end makes it. Its own tests (thread-count determinism,
// the T(p) cache) are in splatter_test.cpp.
#include "gl/renderer_factory.h"
#include "tests/support/renderer_conformance.h"

namespace surf4::test {

INSTANTIATE_TEST_SUITE_P(Raster, RendererConformance,
                         ::testing::Values(RendererBackend{
                             "splatter", [] { return make_renderer(Backend::Raster, GlContextKind::OSMesa, 2); },
                             "raster", true}),
                         renderer_backend_name);

}  // namespace surf4::test
