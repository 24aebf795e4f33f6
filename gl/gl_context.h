// OpenGL 4.5 core contexts without a window: OSMesa (llvmpipe) and an EGL device context,
// each with the entry-point table loaded from its own GetProcAddress; and the context already
// current on the calling thread (a window's). Private to gl/.
#pragma once

#include <memory>
#include <string>

#include "gl/gl_api.h"
#include "gl/gl_renderer.h"

namespace surf4::gl {

class GlContext {
 public:
  virtual ~GlContext() = default;
  // Binds the context to the calling thread, and releases it. The renderer binds around each
  // frame, so a context never stays current while another library's context is used.
  virtual void make_current() = 0;
  virtual void release() = 0;
  const GlApi& api() const { return api_; }

 protected:
  GlApi api_;
};

// Both throw GlError (or GlUnavailable) with a message that says what failed.
std::unique_ptr<GlContext> make_osmesa_context();
// With allow_software, Mesa's software EGL device is accepted when no GPU is listed (the tests
// use it to run the EGL path on machines without a GPU); otherwise no GPU = GlUnavailable.
std::unique_ptr<GlContext> make_egl_context(bool allow_software = false);

std::unique_ptr<GlContext> make_context(GlContextKind kind);

// The context current on the calling thread (a window's), entry points from `get_proc` (the
// window library's GetProcAddress): make_current and release do nothing, since the caller keeps
// it current around every call. Throws GlError when no context is current or an entry point
// is missing.
std::unique_ptr<GlContext> wrap_current_context(GlApi::GetProc get_proc);

}  // namespace surf4::gl
