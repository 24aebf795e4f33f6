// The interface of a backend: what the CPU splatter (raster/) and the GL mirror (gl/) both
// implement, so that programs, tests and benchmarks draw frames without knowing which one runs.
// gl/renderer_factory.h makes one by name.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "core/io/image_io.h"
#include "core/render/frame.h"
#include "core/render/splat_points.h"
#include "core/util/enum_names.h"

namespace surf4 {

// Which backend draws: the CPU splatter (raster/, the reference) or the GL mirror (gl/).
// gl/renderer_factory.h makes either.
enum class Backend { Raster, Gl };
inline constexpr EnumName<Backend> kBackendNames[] = {{Backend::Raster, "raster"}, {Backend::Gl, "gl"}};
constexpr std::span<const EnumName<Backend>> enum_names(Backend) { return kBackendNames; }
constexpr std::string_view backend_name(Backend b) { return enum_name(b); }
constexpr std::optional<Backend> parse_backend(std::string_view name) { return parse_enum<Backend>(name); }

// Which OpenGL context the GL backend draws with.
//  - OSMesa: Mesa's off-screen library, a 4.5 core profile on llvmpipe; needs no GPU, no display.
//  - Egl: an EGL device context on the first GPU EGL lists (surfaceless, 4.5 core). Mesa's
//    software device does not count: where there is no GPU this kind is unavailable.
enum class GlContextKind { OSMesa, Egl };
inline constexpr EnumName<GlContextKind> kGlContextKindNames[] = {{GlContextKind::OSMesa, "osmesa"},
                                                                   {GlContextKind::Egl, "egl"}};
constexpr std::span<const EnumName<GlContextKind>> enum_names(GlContextKind) { return kGlContextKindNames; }
constexpr std::string_view gl_context_name(GlContextKind k) { return enum_name(k); }
constexpr std::optional<GlContextKind> parse_gl_context(std::string_view name) { return parse_enum<GlContextKind>(name); }

class Renderer {
 public:
  virtual ~Renderer() = default;
  Renderer() = default;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // One frame of `points` into `image`, whose pixels are reused when its size and format
  // already match (an animation or benchmark then allocates nothing per frame). Every pixel is
  // written. Backends agree up to float rounding inside a GL driver (gl/README.md).
  virtual void render_into(const SplatPoints& points, const FrameUniforms& uniforms, const SplatSettings& settings,
                           Image& image, SplatStats* stats = nullptr) = 0;
  // The same into a new image.
  Image render(const SplatPoints& points, const FrameUniforms& uniforms, const SplatSettings& settings,
               SplatStats* stats = nullptr);

  // The two halves of render_into, for many frames of one point set (an animation, a
  // benchmark): upload hands the points over once (GL copies them into a vertex buffer; the
  // splatter keeps a reference, so they must outlive the draws), draw_into renders them.
  virtual void upload(const SplatPoints& points) = 0;
  virtual void draw_into(const FrameUniforms& uniforms, const SplatSettings& settings, Image& image,
                         SplatStats* stats = nullptr) = 0;

  // The backend's name as --backend spells it ("raster", "gl").
  virtual std::string_view name() const = 0;
  // What draws, for reports: "raster, 16 threads", or GL_RENDERER and GL_VERSION.
  virtual std::string description() const = 0;
  // The worker threads it draws with; 0 when a driver runs its own.
  virtual int threads() const = 0;
  // Whether several instances may draw frames at the same time (each with its own buffers):
  // true for the splatter; a GL context draws one frame at a time, in order.
  virtual bool concurrent_instances() const = 0;
};

}  // namespace surf4
