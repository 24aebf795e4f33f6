// The golden reference images (tests/support/golden_images.h, tests/data/golden/) on the GL
// backend over OSMesa: the splatter's images, within the same tolerance.
#include "gl/renderer_factory.h"
#include "tests/support/golden_images.h"

namespace surf4::test {

INSTANTIATE_TEST_SUITE_P(Gl, GoldenImage,
                         ::testing::ValuesIn(golden_params(
                             {"osmesa", [] { return make_renderer(Backend::Gl, GlContextKind::OSMesa); },
                              /*reference=*/false})),
                         golden_param_name);

}  // namespace surf4::test
