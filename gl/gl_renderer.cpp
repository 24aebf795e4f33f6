// The GL frame: points in a vertex buffer, uniforms from FrameUniforms, one glDrawArrays of
// GL_POINTS into a framebuffer object (RGBA8 for over, RGBA32F for add and max), glReadPixels,
// and the splatter's resolve (background, add's tone map) applied to what comes back.
#include "gl/gl_renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <vector>

#include "core/render/point_rule.h"
#include "core/render/resolve.h"
#include "core/render/surfel.h"
#include "core/shade/shading.h"
#include "gl/gl_context.h"
#include "gl/gl_program.h"

namespace surf4 {

namespace {

using gl::GlApi;

// Binds a context for one call and releases it on the way out, exceptions included.
class Bound {
 public:
  explicit Bound(gl::GlContext& c) : c_(c) { c_.make_current(); }
  ~Bound() { c_.release(); }
  Bound(const Bound&) = delete;
  Bound& operator=(const Bound&) = delete;

 private:
  gl::GlContext& c_;
};

std::string error_name(GLenum e) {
  switch (e) {
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    default: return "GL error " + std::to_string(e);
  }
}

// GL reports errors only when asked: ask after each step, so a message names the step.
void check(const GlApi& gl, const char* step) {
  const GLenum e = gl.GetError();
  if (e != GL_NO_ERROR) throw GlError(std::string("GL: ") + step + ": " + error_name(e));
}

}  // namespace

struct GlRenderer::Impl {
  GlContextKind kind;
  std::unique_ptr<gl::GlContext> context;
  gl::ProgramUniforms u{};
  GLuint program = 0, vao = 0, vbo = 0, colormap = 0, fbo = 0, rbo = 0, radius_vbo = 0;
  bool radius_ready = false;  // radius_vbo holds the uploaded points' radii and weights
  std::vector<float> file_radius;  // the uploaded points' own radii (empty: estimated)
  std::vector<float> radius_scale;  // their SplatPoints::radius_scale (empty: 1)
  int fbo_width = 0, fbo_height = 0;
  GLenum fbo_format = 0;
  std::size_t uploaded = 0;
  uint64_t uploaded_id = 0;  // SplatPoints::id of the points in the vertex buffer (0: unknown)
  int max_size = 0;
  float max_point_size = 1.0f;
  std::string description;
  std::vector<float> readback;  // RGBA32F framebuffers come back here

  const GlApi& gl() const { return context->api(); }

  void setup() {
    const GlApi& g = gl();
    description = std::string(reinterpret_cast<const char*>(g.GetString(GL_RENDERER))) + ", " +
                  reinterpret_cast<const char*>(g.GetString(GL_VERSION));
    GLint major = 0, minor = 0;
    g.GetIntegerv(GL_MAJOR_VERSION, &major);
    g.GetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 45) throw GlError("GL: OpenGL 4.5 needed, the context gives " + description);
    GLint rb = 0, vp[2] = {0, 0};
    g.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &rb);
    g.GetIntegerv(GL_MAX_VIEWPORT_DIMS, vp);
    max_size = std::min({rb, vp[0], vp[1]});
    GLfloat range[2] = {1.0f, 1.0f};
    g.GetFloatv(GL_POINT_SIZE_RANGE, range);
    max_point_size = range[1];
    program = gl::build_program(g, &u);
    g.GenVertexArrays(1, &vao);
    g.GenBuffers(1, &vbo);
    g.BindVertexArray(vao);
    g.BindBuffer(GL_ARRAY_BUFFER, vbo);
    const GLsizei stride = gl::kFloatsPerPoint * sizeof(float);
    auto attrib = [&](GLuint loc, GLint size, int offset) {
      g.VertexAttribPointer(loc, size, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(offset * sizeof(float)));  // NOLINT(performance-no-int-to-ptr): GL passes a buffer offset as a pointer
      g.EnableVertexAttribArray(loc);
    };
    attrib(gl::kAttribPosition, 4, 0);
    attrib(gl::kAttribV1, 4, 4);
    attrib(gl::kAttribV2, 4, 8);
    attrib(gl::kAttribT, 1, 12);
    attrib(gl::kAttribD, 1, 13);
    g.GenBuffers(1, &radius_vbo);
    g.BindBuffer(GL_ARRAY_BUFFER, radius_vbo);
    g.VertexAttribPointer(gl::kAttribRadius, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), nullptr);
    g.DisableVertexAttribArray(gl::kAttribRadius);  // enabled for surfel frames only
    g.BindBuffer(GL_ARRAY_BUFFER, vbo);
    g.BindVertexArray(0);

    g.GenTextures(1, &colormap);
    g.ActiveTexture(GL_TEXTURE0);
    g.BindTexture(GL_TEXTURE_1D, colormap);
    g.TexImage1D(GL_TEXTURE_1D, 0, GL_RGBA32F, 256, 0, GL_RGBA, GL_FLOAT, nullptr);
    g.TexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    g.TexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    g.TexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MAX_LEVEL, 0);
    g.GenFramebuffers(1, &fbo);
    g.GenRenderbuffers(1, &rbo);
    check(g, "setting up buffers and textures");
  }

  void teardown() {
    const GlApi& g = gl();
    g.DeleteFramebuffers(1, &fbo);
    g.DeleteRenderbuffers(1, &rbo);
    g.DeleteTextures(1, &colormap);
    g.DeleteBuffers(1, &vbo);
    g.DeleteBuffers(1, &radius_vbo);
    g.DeleteVertexArrays(1, &vao);
    g.DeleteProgram(program);
  }

  void framebuffer(int w, int h, GLenum format) {
    const GlApi& g = gl();
    g.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    if (w == fbo_width && h == fbo_height && format == fbo_format) return;
    g.BindRenderbuffer(GL_RENDERBUFFER, rbo);
    g.RenderbufferStorage(GL_RENDERBUFFER, format, w, h);
    g.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rbo);
    check(g, "allocating the framebuffer");
    const GLenum status = g.CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      fbo_width = fbo_height = 0;
      throw GlError("GL: the " + std::string(format == GL_RGBA8 ? "RGBA8" : "RGBA32F") + " framebuffer is incomplete (status " +
                    std::to_string(status) + ")");
    }
    g.ReadBuffer(GL_COLOR_ATTACHMENT0);
    fbo_width = w, fbo_height = h, fbo_format = format;
  }

  void upload(const SplatPoints& P) {
    const GlApi& g = gl();
    const std::size_t n = P.count;
    const std::size_t bytes = n * gl::kFloatsPerPoint * sizeof(float);
    g.BindBuffer(GL_ARRAY_BUFFER, vbo);
    g.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), nullptr, GL_STATIC_DRAW);
    check(g, "allocating the vertex buffer");
    uploaded = 0;
    uploaded_id = 0;
    if (n == 0) return;
    auto* dst = static_cast<float*>(g.MapBufferRange(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(bytes),
                                                     GL_MAP_WRITE_BIT | GL_MAP_INVALIDATE_BUFFER_BIT));
    if (!dst) throw GlError("GL: mapping the vertex buffer failed (" + error_name(g.GetError()) + ")");
    // Surfel radii and weights go up at the first surfel frame (surfel_inputs); the points' own
    // radii are kept for it.
    radius_ready = false;
    file_radius.assign(P.radius.data(), P.radius.data() + P.radius.size());
    radius_scale.assign(P.radius_scale.data(), P.radius_scale.data() + P.radius_scale.size());
    const float* planes[gl::kFloatsPerPoint] = {P.px.data(), P.py.data(), P.pz.data(), P.pw.data(),
                                                P.ax.data(), P.ay.data(), P.az.data(), P.aw.data(),
                                                P.bx.data(), P.by.data(), P.bz.data(), P.bw.data(),
                                                P.t.data(),  P.d.data()};
    // The splatter's planes interleaved into the paper's per-point record.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        float* rec = dst + i * gl::kFloatsPerPoint;
        for (int k = 0; k < gl::kFloatsPerPoint; ++k) rec[k] = planes[k][i];
      }
    });
    if (!g.UnmapBuffer(GL_ARRAY_BUFFER)) throw GlError("GL: the vertex buffer was lost while mapped");
    check(g, "filling the vertex buffer");
    uploaded = n;
    uploaded_id = P.id;
  }

  // The splatter's radii and weights (core/render/surfel.h) from the positions in the vertex
  // buffer (the same floats, so the same results) and the points' own radii, into radius_vbo.
  void upload_surfel_inputs() {
    const GlApi& g = gl();
    SplatPoints P;
    P.count = uploaded;
    for (auto* plane : {&P.px, &P.py, &P.pz, &P.pw}) plane->allocate(uploaded);
    if (uploaded > 0) {
      g.BindBuffer(GL_ARRAY_BUFFER, vbo);
      const auto bytes = static_cast<GLsizeiptr>(uploaded * gl::kFloatsPerPoint * sizeof(float));
      const auto* rec = static_cast<const float*>(g.MapBufferRange(GL_ARRAY_BUFFER, 0, bytes, GL_MAP_READ_BIT));
      if (!rec) throw GlError("GL: mapping the vertex buffer for reading failed (" + error_name(g.GetError()) + ")");
      for (std::size_t i = 0; i < uploaded; ++i) {
        const float* p = rec + i * gl::kFloatsPerPoint;
        P.px[i] = p[0], P.py[i] = p[1], P.pz[i] = p[2], P.pw[i] = p[3];
      }
      g.UnmapBuffer(GL_ARRAY_BUFFER);
    }
    if (file_radius.size() == uploaded) {
      P.radius.allocate(uploaded);
      std::copy(file_radius.begin(), file_radius.end(), P.radius.data());
    }
    if (radius_scale.size() == uploaded) {
      P.radius_scale.allocate(uploaded);
      std::copy(radius_scale.begin(), radius_scale.end(), P.radius_scale.data());
    }
    const SurfelInputs in = surfel_inputs(P);
    std::vector<float> pairs(2 * uploaded);
    for (std::size_t i = 0; i < uploaded; ++i) pairs[2 * i] = in.radius[i], pairs[2 * i + 1] = in.weight[i];
    g.BindBuffer(GL_ARRAY_BUFFER, radius_vbo);
    g.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(pairs.size() * sizeof(float)), pairs.data(), GL_STATIC_DRAW);
    g.BindBuffer(GL_ARRAY_BUFFER, vbo);
    check(g, "filling the surfel buffer");
    radius_ready = true;
  }

  // direct: the frame stays in the framebuffer object, the background cleared in (over8 only).
  void draw(const FrameUniforms& U, const SplatSettings& settings, Image& image, SplatStats* stats, bool direct = false) {
    const int W = U.width, H = U.height, s = settings.point_size;
    if (W <= 0 || H <= 0 || W > 16384 || H > 16384)
      throw std::invalid_argument("image size must be 1..16384 on each side");
    if (s < 1 || s > kMaxPointSize) throw std::invalid_argument("point size must be 1..16");
    if (U.colormap == nullptr) throw std::invalid_argument("no colormap");
    if (W > max_size || H > max_size)
      throw GlError("GL: " + std::to_string(W) + "x" + std::to_string(H) + " exceeds this context's largest framebuffer, " +
                    std::to_string(max_size) + " pixels a side");
    if (static_cast<float>(s) > max_point_size)
      throw GlError("GL: point size " + std::to_string(s) + " exceeds this context's largest, " + std::to_string(max_point_size));
    const bool surfel = settings.splat == SplatMode::Surfel;
    if (surfel && !(settings.surfel_scale > 0.0f && settings.surfel_scale <= kMaxSurfelScale))
      throw std::invalid_argument("surfel scale must be in (0, 8]");
    if (surfel && max_point_size < 128.0f)
      throw GlError("GL: surfels need points up to 128 pixels, this context draws at most " + std::to_string(max_point_size));
    const GlApi& g = gl();
    const Composite mode = settings.composite;
    // Surfels always go through RGBA32F and the shared resolve (over included).
    const bool over8 = mode == Composite::Over && settings.format == Image::Format::RGBA8 && !surfel;
    framebuffer(W, H, over8 ? GL_RGBA8 : GL_RGBA32F);
    g.Viewport(0, 0, W, H);
    // Cleared to 0 everywhere, alpha included: every fragment writes alpha 1 (and add sums a
    // count), so alpha 0 afterwards means "no point", and the background goes in on the CPU
    // exactly as the splatter puts it in.
    if (direct) g.ClearColor(settings.background[0], settings.background[1], settings.background[2], settings.background[3]);
    else g.ClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    g.Clear(GL_COLOR_BUFFER_BIT);
    g.Disable(GL_DEPTH_TEST);
    g.Disable(GL_DITHER);  // on by default; it may perturb the RGBA8 quantisation
    g.Disable(GL_CULL_FACE);
    g.Enable(GL_PROGRAM_POINT_SIZE);
    if (mode == Composite::Over) {
      g.Disable(GL_BLEND);  // the later point overwrites: GL draws in primitive order
    } else {
      g.Enable(GL_BLEND);
      g.BlendEquation(mode == Composite::Add || mode == Composite::Mean ? GL_FUNC_ADD : GL_MAX);
      g.BlendFunc(GL_ONE, GL_ONE);  // ignored by GL_MAX
    }
    g.UseProgram(program);
    const shade::Surf4View& v = U.view;
    const shade::Surf4Shading& sh = U.shading;
    g.Uniform4f(u.view_m1, v.m1.x, v.m1.y, v.m1.z, v.m1.w);
    g.Uniform4f(u.view_m2, v.m2.x, v.m2.y, v.m2.z, v.m2.w);
    g.Uniform4f(u.view_center, v.center.x, v.center.y, v.center.z, v.center.w);
    g.Uniform2f(u.view_ndc_scale, v.ndc_scale.x, v.ndc_scale.y);
    g.Uniform2f(u.half_size, 0.5f * static_cast<float>(W), 0.5f * static_cast<float>(H));  // as the splatter's
    g.Uniform1f(u.point_size, static_cast<float>(s));
    g.Uniform4f(u.r1, sh.r1.x, sh.r1.y, sh.r1.z, sh.r1.w);
    g.Uniform4f(u.r2, sh.r2.x, sh.r2.y, sh.r2.z, sh.r2.w);
    g.Uniform1f(u.ambient, sh.ambient);
    g.Uniform1f(u.specular, sh.specular);
    g.Uniform1f(u.silhouette, sh.silhouette);
    g.Uniform1f(u.boundary, sh.boundary);
    g.Uniform1f(u.range_lo, sh.range_lo);
    g.Uniform1f(u.range_scale, sh.range_scale);
    g.Uniform1f(u.domain_colouring, sh.domain_colouring);
    g.Uniform1i(u.colormap, 0);
    g.Uniform1i(u.surfel, surfel ? 1 : 0);
    g.Uniform1i(u.weighted, mode == Composite::Add || mode == Composite::Mean ? 1 : 0);
    g.Uniform1f(u.surfel_scale, settings.surfel_scale);
    g.ActiveTexture(GL_TEXTURE0);
    g.BindTexture(GL_TEXTURE_1D, colormap);
    g.TexSubImage1D(GL_TEXTURE_1D, 0, 0, 256, GL_RGBA, GL_FLOAT, U.colormap);
    check(g, "setting the uniforms");

    double ms_surfel_inputs = 0;
    if (surfel && !radius_ready) {
      const auto t0 = std::chrono::steady_clock::now();
      upload_surfel_inputs();
      ms_surfel_inputs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
    if (uploaded > 0) {
      g.BindVertexArray(vao);
      if (surfel)
        g.EnableVertexAttribArray(gl::kAttribRadius);
      else
        g.DisableVertexAttribArray(gl::kAttribRadius);
      g.DrawArrays(GL_POINTS, 0, static_cast<GLsizei>(uploaded));
      g.BindVertexArray(0);
      check(g, "drawing the points");
    }
    if (direct) return;

    if (image.width != W || image.height != H || image.format != settings.format)
      image = Image::make(W, H, settings.format);
    const std::size_t pixels = image.pixels();
    const auto bg = settings.background;
    g.PixelStorei(GL_PACK_ALIGNMENT, 1);
    if (over8) {
      g.ReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba8.data());
      check(g, "reading the RGBA8 framebuffer");
      uint8_t bg8[4];
      for (int c = 0; c < 4; ++c) bg8[c] = render::unorm8(bg[c]);
      uint8_t* px = image.rgba8.data();
      for (std::size_t p = 0; p < pixels; ++p)
        if (px[4 * p + 3] == 0) std::memcpy(px + 4 * p, bg8, 4);
    } else {
      readback.resize(4 * pixels);
      g.ReadPixels(0, 0, W, H, GL_RGBA, GL_FLOAT, readback.data());
      check(g, "reading the RGBA32F framebuffer");
      resolve(mode, settings, image, surfel);
    }
    if (stats) stats->drawn = count_drawn(U, s, surfel), stats->ms_surfel_inputs = ms_surfel_inputs;
  }

  // SplatStats::drawn as the splatter defines it (centre inside the clip volume, some covered
  // pixel inside the image), from the vertex buffer through the shared vertex code. GL has no
  // reliable count of its own here: llvmpipe's GL_CLIPPING_OUTPUT_PRIMITIVES gave 200000 for a
  // draw of 200000 points of which 199999 lie inside.
  std::size_t count_drawn(const FrameUniforms& U, int s, bool surfel) {
    if (uploaded == 0) return 0;
    const GlApi& g = gl();
    g.BindBuffer(GL_ARRAY_BUFFER, vbo);
    const auto bytes = static_cast<GLsizeiptr>(uploaded * gl::kFloatsPerPoint * sizeof(float));
    const auto* rec = static_cast<const float*>(g.MapBufferRange(GL_ARRAY_BUFFER, 0, bytes, GL_MAP_READ_BIT));
    if (!rec) throw GlError("GL: mapping the vertex buffer for reading failed (" + error_name(g.GetError()) + ")");
    const shade::vec2 half(0.5f * static_cast<float>(U.width), 0.5f * static_cast<float>(U.height));
    const std::size_t n = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, uploaded, 1 << 14), std::size_t{0},
        [&](const tbb::blocked_range<std::size_t>& r, std::size_t acc) {
          for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const float* p = rec + i * gl::kFloatsPerPoint;
            const shade::vec2 ndc = shade::surf4_ndc(shade::vec4(p[0], p[1], p[2], p[3]), U.view);
            const bool inside = ndc.x >= -1.0f && ndc.x <= 1.0f && ndc.y >= -1.0f && ndc.y <= 1.0f;
            const shade::vec2 win = shade::surf4_window(ndc, half);
            const int x0 = first_covered_pixel(win.x, s), y0 = first_covered_pixel(win.y, s);
            // A surfel whose centre is inside always covers some pixel (its box is >= 2·√½ px).
            acc += inside && (surfel || (x0 < U.width && x0 + s > 0 && y0 < U.height && y0 + s > 0));
          }
          return acc;
        },
        std::plus<>());
    g.UnmapBuffer(GL_ARRAY_BUFFER);
    check(g, "counting the drawn points");
    return n;
  }

  void resolve(Composite mode, const SplatSettings& settings, Image& image, bool surfel) {
    const std::size_t pixels = image.pixels();
    const float* a = readback.data();
    const float* bg = settings.background.data();
    if (mode == Composite::Over && !surfel) {  // float output: colours as drawn, background where none
      float* out = image.rgbaf.data();
      for (std::size_t p = 0; p < pixels; ++p) {
        const bool covered = a[4 * p + 3] > 0.0f;
        for (int c = 0; c < 4; ++c) out[4 * p + c] = covered ? a[4 * p + c] : bg[c];
      }
      return;
    }
    // Add and max: the splatter's resolve (core/render/resolve.h), whole-image exposure sum.
    float k = settings.exposure;
    if (mode == Composite::Add && !(k > 0.0f)) k = render::add_exposure(k, render::exposure_sum(a, 0, pixels));
    render::resolve_accumulation(a, mode, k, settings.background, image);
  }
};

namespace {

// Before any context exists: Mesa otherwise writes compiled shaders under $HOME/.cache, and
// surf4 leaves no files behind. An explicit setting in the environment is kept.
GlContextKind disable_shader_cache(GlContextKind kind) {
  setenv("MESA_SHADER_CACHE_DISABLE", "true", 0);
  return kind;
}

}  // namespace

GlRenderer::GlRenderer(GlContextKind kind) : GlRenderer(gl::make_context(disable_shader_cache(kind)), kind) {}

GlRenderer::GlRenderer(std::unique_ptr<gl::GlContext> context, GlContextKind kind) : impl_(std::make_unique<Impl>()) {
  disable_shader_cache(kind);  // contexts made outside (tests) compile here, after this
  impl_->kind = kind;
  impl_->context = std::move(context);
  Bound bound(*impl_->context);
  impl_->setup();
}

GlRenderer::~GlRenderer() {
  if (!impl_ || !impl_->context) return;
  try {
    Bound bound(*impl_->context);
    impl_->teardown();
  } catch (const GlError&) {
    // Destroying the context frees its objects anyway.
  }
}

void GlRenderer::render_into(const SplatPoints& points, const FrameUniforms& uniforms, const SplatSettings& settings,
                             Image& image, SplatStats* stats) {
  Bound bound(*impl_->context);
  // The same point set as last frame (SplatPoints::id, as the splatter's colour cache keys on
  // it) is already in the vertex buffer.
  if (points.id == 0 || points.id != impl_->uploaded_id || points.count != impl_->uploaded) impl_->upload(points);
  impl_->draw(uniforms, settings, image, stats);
}

void GlRenderer::upload(const SplatPoints& points) {
  Bound bound(*impl_->context);
  impl_->upload(points);
}

void GlRenderer::draw_into(const FrameUniforms& uniforms, const SplatSettings& settings, Image& image, SplatStats* stats) {
  Bound bound(*impl_->context);
  impl_->draw(uniforms, settings, image, stats);
}

std::unique_ptr<GlRenderer> GlRenderer::on_current_context(void* (*get_proc)(const char*), GlContextKind kind) {
  return std::make_unique<GlRenderer>(gl::wrap_current_context(get_proc), kind);
}

unsigned GlRenderer::draw_to_framebuffer(const FrameUniforms& uniforms, const SplatSettings& settings) {
  const bool over8 =
      settings.composite == Composite::Over && settings.format == Image::Format::RGBA8 && settings.splat != SplatMode::Surfel;
  if (!over8) return 0;
  Bound bound(*impl_->context);
  Image unused;
  impl_->draw(uniforms, settings, unused, nullptr, true);
  return impl_->fbo;
}

std::string GlRenderer::description() const { return impl_->description; }
GlContextKind GlRenderer::kind() const { return impl_->kind; }

}  // namespace surf4
