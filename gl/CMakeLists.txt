# surf4_gl: the OSMesa/OpenGL backend that mirrors the CPU splatter (filled by the GL issue).
file(GLOB_RECURSE SURF4_GL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(SURF4_GL_SOURCES)
  add_library(surf4_gl STATIC ${SURF4_GL_SOURCES})
  target_link_libraries(surf4_gl PUBLIC surf4_core)
else()
  add_library(surf4_gl INTERFACE)
  target_link_libraries(surf4_gl INTERFACE surf4_core)
endif()
