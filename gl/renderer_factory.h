// The one place that makes a Renderer of either kind. It needs both
// backends, so it lives in gl/, the higher of the two (gl depends on raster for this alone;
// the GL renderer itself draws to core/render's contract).
#pragma once

#include <memory>
#include <optional>
#include <string_view>

#include "core/render/renderer.h"
#include "gl/gl_renderer.h"

namespace surf4 {

// A renderer of `backend`: the splatter on `threads` (<= 0: all cores), or GL on a context of
// `gl_context` (throws GlUnavailable or GlError when it cannot be made).
std::unique_ptr<Renderer> make_renderer(Backend backend, GlContextKind gl_context = GlContextKind::OSMesa, int threads = 0);

}  // namespace surf4
