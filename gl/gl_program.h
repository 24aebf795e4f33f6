// The splatting program: vertex and fragment shaders assembled around the shared shading
// source (core/shade/shading.glsl, pasted at build time), compiled and linked. Private to gl/.
#pragma once

#include <string>

#include "gl/gl_api.h"

namespace surf4::gl {

// Vertex attribute locations, and the record the vertex buffer holds per point: the paper's
// 12 floats (position, v1, v2), then the transfer value t and the boundary distance D. The
// surfel radius and weight come from a second buffer, filled at the first surfel frame.
inline constexpr GLuint kAttribPosition = 0, kAttribV1 = 1, kAttribV2 = 2, kAttribT = 3, kAttribD = 4, kAttribRadius = 5;
inline constexpr int kFloatsPerPoint = 14;  // kAttribRadius (radius, weight) has a buffer of its own

// The complete GLSL of each stage (exposed for tests and for error messages).
std::string vertex_shader_source();
std::string fragment_shader_source();

// Uniform locations of the linked program, by what they hold.
struct ProgramUniforms {
  GLint view_m1, view_m2, view_center, view_ndc_scale, half_size, point_size;
  GLint r1, r2, ambient, specular, silhouette, boundary, range_lo, range_scale, domain_colouring, colormap;
  GLint surfel, weighted, surfel_scale;  // surfels: docs/DESIGN.md §5
};

// Compiles and links both stages in the current context; throws GlError with the driver's
// log (line numbers refer to core/shade/shading.glsl for source string 1).
GLuint build_program(const GlApi& gl, ProgramUniforms* uniforms);

}  // namespace surf4::gl
