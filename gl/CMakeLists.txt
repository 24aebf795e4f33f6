# surf4_gl: the OSMesa/OpenGL 4.5 backend that mirrors the CPU splatter, and the image
# comparison that `surf4 diff` and the GL tests use (OpenImageIO's, through core's module).
find_package(PkgConfig REQUIRED)
# libOSMesa is opened at run time (gl/gl_context.cpp), not linked: it brings libLLVM, whose
# loading would cost every command. Its headers are still needed. Never link libGL or libOpenGL
# either: GL calls would then go to a dispatch table with no context and silently do nothing.
pkg_check_modules(OSMESA REQUIRED osmesa)

# The shared shading source, pasted into the shaders at build time.
set(SURF4_SHADING_GLSL ${PROJECT_SOURCE_DIR}/core/shade/shading.glsl)
set(SURF4_GL_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${SURF4_GL_GENERATED}/gl/shading_glsl.h
  COMMAND ${CMAKE_COMMAND} -DINPUT=${SURF4_SHADING_GLSL} -DOUTPUT=${SURF4_GL_GENERATED}/gl/shading_glsl.h
          -DNAME=kShadingGlsl -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  DEPENDS ${SURF4_SHADING_GLSL} ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  COMMENT "Pasting core/shade/shading.glsl into the GL shaders"
  VERBATIM)

# libdl: libOSMesa and libEGL are opened at run time, so surf4 starts without them. The renderer
# draws to core/render's contract; raster is here for make_renderer (gl/renderer_factory.h) alone.
surf4_module(gl DIR gl DEPS render raster shade view geom io util PRIVATE_LIBS ${CMAKE_DL_LIBS})
target_sources(surf4_gl PRIVATE ${SURF4_GL_GENERATED}/gl/shading_glsl.h)
target_include_directories(surf4_gl PRIVATE ${SURF4_GL_GENERATED} ${OSMESA_INCLUDE_DIRS})
target_compile_definitions(surf4_gl PRIVATE GL_GLEXT_PROTOTYPES)
