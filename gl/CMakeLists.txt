# surf4_gl: the OSMesa/OpenGL 4.5 backend that mirrors the CPU splatter, and the image
# comparison that `surf4 diff` and the GL tests use (OpenImageIO's, through core's module).
find_package(PkgConfig REQUIRED)
# Only libOSMesa: linking libGL or libOpenGL as well would route GL calls to a dispatch table
# with no context, and every call would silently do nothing.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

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

# libdl: the EGL path opens libEGL at run time, so surf4 runs where it is absent. The renderer
# draws to core/render's contract; raster is here for make_renderer (gl/renderer_factory.h) alone.
surf4_module(gl DIR gl DEPS render raster shade view geom io util PRIVATE_LIBS PkgConfig::OSMESA ${CMAKE_DL_LIBS})
target_sources(surf4_gl PRIVATE ${SURF4_GL_GENERATED}/gl/shading_glsl.h)
target_include_directories(surf4_gl PRIVATE ${SURF4_GL_GENERATED})
target_compile_definitions(surf4_gl PRIVATE GL_GLEXT_PROTOTYPES)
