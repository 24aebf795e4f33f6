# The core modules, bottom to top. Each is a static library surf4_<module> whose DEPS are
# also the layering rule the build checks (cmake/surf4_module.cmake):
#   util      small shared utilities: the error model, thread counts, the memory budget,
#             printable text, timing, WxH sizes
#   os        what talks to the operating system: atomic output files, signal-safe cleanup,
#             finding and starting programs
#   geom      the shared geometric types: Box (domains, KD-tree cells) and PointSet
#   ops       the operations: opcodes, their point semantics and rigorous interval kernels
#             (what expr folds constants with and eval runs), below both
#   expr      expressions: parser, graph, tape, presets
#   eval      the point, gradient and interval evaluators of a tape
#   sample    KD-tree exploration, projection, refinement
#   view      4-D views, paths, fitting
#   shade     illumination, colormaps, transfer values
#   boundary  distances to S on the facets of the domain (Embree)
#   io        point, image and animation files (OpenImageIO in a loaded module)
#   render    the frame contract every backend draws to (composite modes, settings, uniforms,
#             the splat planes), the Renderer interface and the backends' names, and the
#             resolve both backends share
#   scene     the scene schema (scene_fields.h): the typed Scene every front end fills, its
#             validation, text forms and TOML file
# surf4_core links them all, for the programs, tests and benches.
find_package(glm CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)
find_package(embree 3 REQUIRED)
# Debian's OpenImageIO CMake package names /usr/include/opencv4 (absent without OpenCV), which
# CMake rejects; its pkg-config file is clean.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

surf4_module(util DIR core/util LIBS TBB::tbb Threads::Threads)
surf4_module(os DIR core/os DEPS util)
surf4_module(geom DIR core/geom DEPS util)
surf4_module(ops DIR core/ops DEPS util)
surf4_module(expr DIR core/expr DEPS ops util)
surf4_module(eval DIR core/eval DEPS expr ops util)
surf4_module(sample DIR core/sample DEPS geom eval expr util)
surf4_module(view DIR core/view DEPS geom util)
surf4_module(shade DIR core/shade DEPS view geom eval expr util LIBS glm::glm)
# Embree answers the boundary-distance queries; it stays private to the module, which loads it
# with dlopen when the first index is built (core/boundary/detail/embree_api.h): its headers
# only are used here, so that commands without a boundary distance do not load it.
surf4_module(boundary DIR core/boundary DEPS sample geom eval expr util PRIVATE_LIBS ${CMAKE_DL_LIBS})
target_include_directories(surf4_boundary SYSTEM PRIVATE $<TARGET_PROPERTY:embree,INTERFACE_INCLUDE_DIRECTORIES>)
find_package(ZLIB REQUIRED)
surf4_module(io DIR core/io DEPS geom os util PRIVATE_LIBS ${CMAKE_DL_LIBS} ZLIB::ZLIB)
# Below both backends (raster/, gl/), so that neither includes the other for the contract.
surf4_module(render DIR core/render DEPS shade view geom io util)
# Above what its enums and checks name (render's backends and composites, sample's projectors,
# shade's colormaps, expr's presets and transfer expressions).
# toml++ compiled in (header-only) rather than Debian's libtomlplusplus.so: core/scene/detail/toml.h
# replaces one of its functions, which reaches undefined behaviour on some scene files.
surf4_module(scene DIR core/scene DEPS render sample shade expr geom os util)
target_compile_definitions(surf4_scene PRIVATE TOML_HEADER_ONLY=1)

# surf4_oiio: every use of OpenImageIO, as a module that core/io/oiio_module.cpp loads on first
# use, so that commands without image files do not load OpenImageIO's ~260 libraries (~0.5 s).
file(GLOB SURF4_OIIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/oiio/*.cpp)
add_library(surf4_oiio SHARED ${SURF4_OIIO_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/io/image.cpp)
target_include_directories(surf4_oiio PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(surf4_oiio PROPERTIES CXX_VISIBILITY_PRESET hidden)
target_link_libraries(surf4_oiio PRIVATE PkgConfig::OIIO)
target_link_options(surf4_oiio PRIVATE -Wl,--no-undefined)
add_dependencies(surf4_io surf4_oiio)
set_target_properties(surf4_oiio PROPERTIES EXPORT_NAME oiio)
# Where the module is: SURF4_OIIO_MODULE_PATH in the build tree, SURF4_OIIO_MODULE_RELPATH from
# the folder of the installed program (bin/ -> lib/surf4/, cmake/surf4_install.cmake), which
# oiio_module.cpp tries first, so that an installed prefix can be moved.
cmake_path(SET surf4_bin NORMALIZE "/${CMAKE_INSTALL_BINDIR}")
cmake_path(SET surf4_moddir NORMALIZE "/${SURF4_INSTALL_MODULEDIR}")
cmake_path(RELATIVE_PATH surf4_moddir BASE_DIRECTORY "${surf4_bin}" OUTPUT_VARIABLE surf4_module_rel)
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/io/oiio_module.cpp APPEND PROPERTY
  COMPILE_DEFINITIONS SURF4_OIIO_MODULE_PATH="$<TARGET_FILE:surf4_oiio>"
  SURF4_OIIO_MODULE_RELPATH="${surf4_module_rel}/$<TARGET_FILE_NAME:surf4_oiio>")
# Point files record the version that wrote them.
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/io/point_io.cpp APPEND PROPERTY
  COMPILE_DEFINITIONS SURF4_VERSION="${PROJECT_VERSION}")

add_library(surf4_core INTERFACE)
set_target_properties(surf4_core PROPERTIES EXPORT_NAME core)
target_link_libraries(surf4_core INTERFACE surf4_util surf4_os surf4_geom surf4_ops surf4_expr surf4_eval surf4_sample surf4_view
  surf4_shade surf4_boundary surf4_io surf4_render surf4_scene)
