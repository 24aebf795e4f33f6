# surf4_viewer: `surf4 view`'s window (GLFW, Dear ImGui, OpenGL 3.3) over the pipeline, and its
# 4-D navigation math. A part of the program, not of the installed libraries. Without GLFW or
# Dear ImGui the window is left out (viewer_none.cpp says so at run time) and the rest of surf4
# builds unchanged.
# The window itself is a module, surf4_window.so beside the program (installed in lib/surf4/),
# that viewer_module.cpp loads with dlopen when `surf4 view` opens a window: no other command
# loads GLFW, X11 and xcb (~4 ms of every start, bench/RESULTS.md). The module links GLFW and
# Dear ImGui only; for everything of surf4's it binds to the program's own code, which the
# program exports for it (cmake/module_exports.cmake), so the process holds one copy of every
# global (app/view/detail/window_module.h).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SURF4_GLFW IMPORTED_TARGET glfw3)
pkg_check_modules(SURF4_IMGUI IMPORTED_TARGET imgui)
# Debian's libimgui.a holds the GLFW and OpenGL 3 backends already (imgui_impl_glfw.o,
# imgui_impl_opengl3.o; headers in <imgui/backends/>): they are linked from there, not rebuilt.
if(SURF4_GLFW_FOUND AND SURF4_IMGUI_FOUND AND EXISTS "${SURF4_IMGUI_INCLUDEDIR}/backends/imgui_impl_opengl3.h")
  set(window ON)
  add_library(surf4_viewer STATIC rotation.cpp viewer_module.cpp)
  target_link_libraries(surf4_viewer PRIVATE ${CMAKE_DL_LIBS})
  set(surf4_window_name surf4_window.so)
  cmake_path(SET surf4_bin NORMALIZE "/${CMAKE_INSTALL_BINDIR}")
  cmake_path(SET surf4_moddir NORMALIZE "/${SURF4_INSTALL_MODULEDIR}")
  cmake_path(RELATIVE_PATH surf4_moddir BASE_DIRECTORY "${surf4_bin}" OUTPUT_VARIABLE surf4_window_rel)
  set_property(SOURCE viewer_module.cpp APPEND PROPERTY COMPILE_DEFINITIONS
    SURF4_WINDOW_MODULE_NAME="${surf4_window_name}" SURF4_WINDOW_MODULE_RELPATH="${surf4_window_rel}/${surf4_window_name}")
  add_library(surf4_window MODULE viewer_window.cpp)
  # Default visibility on purpose: the module's references to surf4's inline functions and
  # templates must stay preemptible, to bind to the program's definitions. Dear ImGui's
  # (static) symbols stay inside the module.
  set_target_properties(surf4_window PROPERTIES PREFIX "" OUTPUT_NAME surf4_window SUFFIX .so
    LIBRARY_OUTPUT_DIRECTORY "$<TARGET_FILE_DIR:surf4>")
  target_include_directories(surf4_window PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(surf4_window PRIVATE PkgConfig::SURF4_IMGUI PkgConfig::SURF4_GLFW ${CMAKE_DL_LIBS})
  target_link_options(surf4_window PRIVATE -Wl,--exclude-libs,ALL)
  install(TARGETS surf4_window LIBRARY DESTINATION ${SURF4_INSTALL_MODULEDIR})
  # What the program exports for the module and pulls in from its static libraries for it.
  set(exports ${CMAKE_CURRENT_BINARY_DIR}/surf4_window.dynamic-list)
  set(undefined ${CMAKE_CURRENT_BINARY_DIR}/surf4_window.undefined.rsp)
  set(stamp ${CMAKE_CURRENT_BINARY_DIR}/surf4_window.exports.stamp)
  add_custom_command(OUTPUT ${stamp} BYPRODUCTS ${exports} ${undefined}
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DMODULE=$<TARGET_FILE:surf4_window> -DDYNAMIC_LIST=${exports}
            -DUNDEFINED=${undefined} -DSTAMP=${stamp} -P ${PROJECT_SOURCE_DIR}/cmake/module_exports.cmake
    DEPENDS surf4_window ${PROJECT_SOURCE_DIR}/cmake/module_exports.cmake
    COMMENT "Listing what surf4 exports for surf4_window.so" VERBATIM)
  add_custom_target(surf4_window_exports DEPENDS ${stamp})
  add_dependencies(surf4 surf4_window_exports)
  target_link_options(surf4 PRIVATE "LINKER:--dynamic-list=${exports}" "LINKER:@${undefined}")
  set_property(TARGET surf4 APPEND PROPERTY LINK_DEPENDS ${exports} ${undefined})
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
