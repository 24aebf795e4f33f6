// The golden reference images (tests/support/golden_images.h, tests/data/golden/) on the CPU
// splatter, the reference: SURF4_UPDATE_GOLDEN=1 regenerates them from this instance.
#include "gl/renderer_factory.h"
#include "tests/support/golden_images.h"

namespace surf4::test {

INSTANTIATE_TEST_SUITE_P(Raster, GoldenImage,
                         ::testing::ValuesIn(golden_params(
                             {"splatter", [] { return make_renderer(Backend::Raster, GlContextKind::OSMesa, 2); },
                              /*reference=*/true})),
                         golden_param_name);

}  // namespace surf4::test
