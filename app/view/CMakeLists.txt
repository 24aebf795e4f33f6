# surf4_viewer: `surf4 view`'s window (GLFW, Dear ImGui, OpenGL 3.3) over the pipeline, and its
# 4-D navigation math. A part of the program, not of the installed libraries. Without GLFW or
# Dear ImGui the window is left out (viewer_none.cpp says so at run time) and the rest of surf4
# builds unchanged.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SURF4_GLFW IMPORTED_TARGET glfw3)
pkg_check_modules(SURF4_IMGUI IMPORTED_TARGET imgui)
# Debian's libimgui.a holds the GLFW and OpenGL 3 backends already (imgui_impl_glfw.o,
# imgui_impl_opengl3.o; headers in <imgui/backends/>): they are linked from there, not rebuilt.
if(SURF4_GLFW_FOUND AND SURF4_IMGUI_FOUND AND EXISTS "${SURF4_IMGUI_INCLUDEDIR}/backends/imgui_impl_opengl3.h")
  set(window ON)
  add_library(surf4_viewer STATIC rotation.cpp viewer_window.cpp)
  target_link_libraries(surf4_viewer PRIVATE PkgConfig::SURF4_IMGUI PkgConfig::SURF4_GLFW ${CMAKE_DL_LIBS})
  message(STATUS "surf4 view: with the window (GLFW ${SURF4_GLFW_VERSION}, Dear ImGui ${SURF4_IMGUI_VERSION})")
else()
  set(window OFF)
  add_library(surf4_viewer STATIC rotation.cpp viewer_none.cpp)
  message(STATUS "surf4 view: left out (needs pkg-config glfw3 and imgui: Debian's libglfw3-dev, libimgui-dev)")
endif()
target_include_directories(surf4_viewer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(surf4_viewer PUBLIC surf4_pipeline surf4_gl surf4_raster surf4_core)
surf4_layer(viewer DIR app/view DEPS pipeline gl raster render io scene shade view sample geom eval expr util)
set(SURF4_VIEWER_WINDOW ${window} CACHE INTERNAL "surf4 view has its window")
# The program's tests (tests/app, made later by tests/CMakeLists.txt) test the navigation math
# and the window: they link this library once every folder is read.
function(surf4_viewer_link_tests)
  if(TARGET surf4_app_tests)
    target_link_libraries(surf4_app_tests PRIVATE surf4_viewer)
    target_compile_definitions(surf4_app_tests PRIVATE SURF4_VIEWER_WINDOW=$<BOOL:${SURF4_VIEWER_WINDOW}>)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL surf4_viewer_link_tests)
