// The two shaders: GLSL 4.50 preambles that define the shared source's macros as its header
// comment prescribes, the shared source verbatim, and stage mains that only move data.
#include "gl/gl_program.h"

#include <string>
#include <vector>

#include "gl/gl_renderer.h"
#include "gl/shading_glsl.h"  // generated: kShadingGlsl, core/shade/shading.glsl as a string

namespace surf4::gl {
namespace {

// What core/shade/shading.glsl asks of a GLSL includer. The colormap is a 256-texel RGBA32F
// 1-D texture read with texelFetch: exact floats, no filtering (the shared code interpolates).
// `#line 1 1` makes the driver's messages count lines of shading.glsl in source string 1.
constexpr const char* kPreamble =
    "#version 450 core\n"
    "#define SURF4_PRECISE precise\n"
    "#define SURF4_FN\n"
    "#define SURF4_COLORMAP_PARAM\n"
    "#define SURF4_COLORMAP_ARG\n"
    "#define SURF4_COLORMAP_FETCH(i) texelFetch(u_colormap, (i), 0)\n"
    "uniform sampler1D u_colormap;\n"
    "#line 1 1\n";

// The vertex stage: the shared Φ(p) in NDC, then the splatter's window coordinate snapped to
// GL's 1/256-pixel grid here, in the shader (round half to even), and handed to GL as the NDC
// that lands exactly on it. GL's own snap then has nothing to round, so its tie rule cannot
// matter: llvmpipe rounds a 1/512 tie up where the splatter rounds it to even, which moved one
// pixel in ~10^5 points before this. Clipping stays GL's test by the centre, inclusive, on the
// unsnapped NDC (the splatter's): a point outside goes to z = 2, beyond the far plane, which
// every implementation clips whatever its guard band does in x and y. The frame, t and D are
// flat: a point's fragments all get the vertex's values bit for bit.
constexpr const char* kVertexMain = R"glsl(
#line 1 2
layout(location = 0) in vec4 a_position;
layout(location = 1) in vec4 a_v1;
layout(location = 2) in vec4 a_v2;
layout(location = 3) in float a_t;
layout(location = 4) in float a_d;
layout(location = 5) in vec2 a_surfel;  // radius, weight
uniform Surf4View u_view;
uniform vec2 u_half_size;
uniform float u_point_size;
uniform int u_surfel;
uniform float u_surfel_scale;
flat out vec4 f_v1;
flat out vec4 f_v2;
flat out float f_t;
flat out float f_d;
flat out vec2 f_center;
flat out vec4 f_conic;
void main() {
  vec2 ndc = surf4_ndc(a_position, u_view);
  bool inside = ndc.x >= -1.0f && ndc.x <= 1.0f && ndc.y >= -1.0f && ndc.y <= 1.0f;
  precise vec2 window = surf4_window(ndc, u_half_size);
  precise vec2 snapped = roundEven(window * 256.0f) * 0.00390625f;
  precise vec2 snapped_ndc = (snapped - u_half_size) / u_half_size;
  gl_Position = inside ? vec4(snapped_ndc, 0.0f, 1.0f) : vec4(0.0f, 0.0f, 2.0f, 1.0f);
  gl_PointSize = u_point_size;
  f_center = window;
  f_conic = vec4(0.0f);
  if (u_surfel != 0) {
    // The splatter's footprint (shared), and a sprite square around the snapped centre that
    // holds the splatter's pixel box with a margin; the fragment stage decides coverage.
    vec4 cov = surf4_surfel_covariance(a_v1, a_v2, u_surfel_scale * a_surfel.x, u_view, u_half_size);
    f_conic = surf4_surfel_conic(cov, a_surfel.y);
    float h = 2.0f * sqrt(max(cov.x, cov.z)) * 1.0001f + 0.01f;
    gl_PointSize = 2.0f * ceil(h) + 4.0f;
  }
  f_v1 = a_v1;
  f_v2 = a_v2;
  f_t = a_t;
  f_d = a_d;
}
)glsl";

constexpr const char* kFragmentMain = R"glsl(
#line 1 2
flat in vec4 f_v1;
flat in vec4 f_v2;
flat in float f_t;
flat in float f_d;
flat in vec2 f_center;
flat in vec4 f_conic;
uniform Surf4Shading u_shading;
uniform int u_surfel;
uniform int u_weighted;
layout(location = 0) out vec4 o_color;
void main() {
  vec4 c = surf4_shade(f_v1, f_v2, f_t, f_d, u_shading);
  if (u_surfel != 0) {
    // gl_FragCoord.xy is the pixel centre (i + ½, j + ½), as the splatter's.
    precise vec2 d = gl_FragCoord.xy - f_center;
    float w = surf4_surfel_weight(d, f_conic);
    if (!(w > 0.0f)) discard;
    precise vec4 weighted = vec4(c.x * w, c.y * w, c.z * w, w);
    c = u_weighted != 0 ? weighted : vec4(c.xyz, 1.0f);
  }
  o_color = c;
}
)glsl";

GLuint compile(const GlApi& gl, GLenum stage, const std::string& source, const char* name) {
  const GLuint shader = gl.CreateShader(stage);
  const char* text = source.c_str();
  gl.ShaderSource(shader, 1, &text, nullptr);
  gl.CompileShader(shader);
  GLint ok = GL_FALSE;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint length = 0;
    gl.GetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    std::vector<char> log(static_cast<std::size_t>(length) + 1, '\0');
    gl.GetShaderInfoLog(shader, length, nullptr, log.data());
    gl.DeleteShader(shader);
    throw GlError(std::string("GL: the ") + name + " shader does not compile (source 1 = core/shade/shading.glsl, 2 = gl/gl_program.cpp):\n" +
                  log.data());
  }
  return shader;
}

}  // namespace

std::string vertex_shader_source() { return std::string(kPreamble) + kShadingGlsl + kVertexMain; }
std::string fragment_shader_source() { return std::string(kPreamble) + kShadingGlsl + kFragmentMain; }

GLuint build_program(const GlApi& gl, ProgramUniforms* u) {
  const GLuint vs = compile(gl, GL_VERTEX_SHADER, vertex_shader_source(), "vertex");
  GLuint fs = 0;
  try {
    fs = compile(gl, GL_FRAGMENT_SHADER, fragment_shader_source(), "fragment");
  } catch (...) {
    gl.DeleteShader(vs);
    throw;
  }
  const GLuint program = gl.CreateProgram();
  gl.AttachShader(program, vs);
  gl.AttachShader(program, fs);
  gl.LinkProgram(program);
  gl.DeleteShader(vs);  // flagged; freed with the program
  gl.DeleteShader(fs);
  GLint ok = GL_FALSE;
  gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint length = 0;
    gl.GetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
    std::vector<char> log(static_cast<std::size_t>(length) + 1, '\0');
    gl.GetProgramInfoLog(program, length, nullptr, log.data());
    gl.DeleteProgram(program);
    throw GlError(std::string("GL: the splatting program does not link:\n") + log.data());
  }
  auto at = [&](const char* name) {
    const GLint loc = gl.GetUniformLocation(program, name);
    if (loc < 0) {
      gl.DeleteProgram(program);
      throw GlError(std::string("GL: the splatting program has no uniform ") + name);
    }
    return loc;
  };
  u->view_m1 = at("u_view.m1");
  u->view_m2 = at("u_view.m2");
  u->view_center = at("u_view.center");
  u->view_ndc_scale = at("u_view.ndc_scale");
  u->half_size = at("u_half_size");
  u->point_size = at("u_point_size");
  u->r1 = at("u_shading.r1");
  u->r2 = at("u_shading.r2");
  u->ambient = at("u_shading.ambient");
  u->specular = at("u_shading.specular");
  u->silhouette = at("u_shading.silhouette");
  u->boundary = at("u_shading.boundary");
  u->range_lo = at("u_shading.range_lo");
  u->range_scale = at("u_shading.range_scale");
  u->domain_colouring = at("u_shading.domain_colouring");
  u->colormap = at("u_colormap");
  u->surfel = at("u_surfel");
  u->weighted = at("u_weighted");
  u->surfel_scale = at("u_surfel_scale");
  return program;
}

}  // namespace surf4::gl
