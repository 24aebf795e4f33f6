// The GL mirror of the CPU splatter: the same inputs, the same Image, the same point rule and
// compositing, drawn by OpenGL 4.5 (Mesa's llvmpipe through OSMesa, or a GPU through EGL).
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "core/io/image_io.h"
#include "core/util/error.h"
#include "core/render/frame.h"
#include "core/render/renderer.h"
#include "core/render/splat_points.h"

namespace surf4 {

namespace gl {
class GlContext;  // gl/gl_context.h
}

// GlContextKind (which context draws) is in core/render/renderer.h, beside Backend.

// The GL side failed: no context, a shader that does not compile, a framebuffer GL rejects.
// A system error (exit status 1): the driver or the machine failed.
class GlError : public Error {
 public:
  explicit GlError(const std::string& what, ErrorCategory category = ErrorCategory::System) : Error(category, what) {}
};
// The context asked for cannot exist on this machine (EGL without a GPU or without libEGL): a
// usage error (exit status 2), since another --gl-context or --backend is the user's to choose.
class GlUnavailable : public GlError {
 public:
  explicit GlUnavailable(const std::string& what) : GlError(what, ErrorCategory::Usage) {}
};

class GlRenderer final : public Renderer {
 public:
  // Creates the context, compiles the shaders (Mesa's shader cache is switched off first:
  // MESA_SHADER_CACHE_DISABLE=true, unless the environment already sets it). Throws
  // GlUnavailable or GlError.
  explicit GlRenderer(GlContextKind kind = GlContextKind::OSMesa);
  // On a context made by gl/gl_context.h (the tests run the EGL path on Mesa's software device).
  GlRenderer(std::unique_ptr<gl::GlContext> context, GlContextKind kind);
  ~GlRenderer() override;

  // On the OpenGL 4.5 context current on the calling thread (a window's), its entry points
  // from `get_proc` (glfwGetProcAddress, say). The caller keeps that context current around
  // every call, this object included; `kind` is only what kind() answers.
  static std::unique_ptr<GlRenderer> on_current_context(void* (*get_proc)(const char*), GlContextKind kind);

  // A frame drawn into the renderer's framebuffer object and left there, for the caller to
  // blit from in the same context (no read-back): for the frames GL completes by itself, point
  // splats composited `over` into RGBA8 (the background cleared in, as the read-back path
  // fills it in). Returns the framebuffer's name (its size is the uniforms'), or 0 for any
  // other settings, which need the read-back and the CPU's resolve (draw_into).
  unsigned draw_to_framebuffer(const FrameUniforms& uniforms, const SplatSettings& settings);

  using Renderer::render;
  // Renderer's contract: one frame of `points`, with the splatter's results up to float
  // rounding inside the driver (see gl/README.md for what remains). Uploads the points first,
  // unless they are the point set (SplatPoints::id) uploaded last.
  void render_into(const SplatPoints& points, const FrameUniforms& uniforms, const SplatSettings& settings,
                   Image& image, SplatStats* stats = nullptr) override;

  // The two halves of render_into, for frames of points already in GL's memory (an animation,
  // a benchmark): upload copies the points into a vertex buffer (the paper's 12 floats, then
  // t and D), draw_into renders the uploaded points.
  void upload(const SplatPoints& points) override;
  void draw_into(const FrameUniforms& uniforms, const SplatSettings& settings, Image& image,
                 SplatStats* stats = nullptr) override;

  std::string_view name() const override { return "gl"; }
  // GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile) Mesa 22.3.6".
  std::string description() const override;
  int threads() const override { return 0; }  // the driver runs its own
  bool concurrent_instances() const override { return false; }
  GlContextKind kind() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace surf4
