# surf4_core: expressions, interval and point evaluation, sampling, view and shading math, I/O.
find_package(glm CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)
# Debian's OpenImageIO CMake package names /usr/include/opencv4 (absent without OpenCV), which
# CMake rejects; its pkg-config file is clean.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
file(GLOB_RECURSE SURF4_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER SURF4_CORE_SOURCES EXCLUDE REGEX "/io/oiio/")

# surf4_oiio: every use of OpenImageIO, as a module that core/io/oiio_module.cpp loads on first
# use, so that commands without image files do not load OpenImageIO's ~260 libraries (~0.5 s).
file(GLOB SURF4_OIIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/oiio/*.cpp)
add_library(surf4_oiio SHARED ${SURF4_OIIO_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/io/image.cpp)
target_include_directories(surf4_oiio PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(surf4_oiio PROPERTIES CXX_VISIBILITY_PRESET hidden)
target_link_libraries(surf4_oiio PRIVATE PkgConfig::OIIO)
target_link_options(surf4_oiio PRIVATE -Wl,--no-undefined)

add_library(surf4_core STATIC ${SURF4_CORE_SOURCES})
add_dependencies(surf4_core surf4_oiio)
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/io/oiio_module.cpp APPEND PROPERTY
  COMPILE_DEFINITIONS SURF4_OIIO_MODULE_PATH="$<TARGET_FILE:surf4_oiio>")
if(SURF4_SANITIZE)
  # GCC 12's LeakSanitizer crashes at exit ("Tracer caught signal 11", a stale DTLS entry) in
  # processes that dlopen a library with thread-local storage, as OpenImageIO has: sanitizer
  # builds link the module instead, so it loads at start-up (SURF4_OIIO_MODULE still works).
  target_link_libraries(surf4_core PUBLIC surf4_oiio)
  set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/io/oiio_module.cpp APPEND PROPERTY
    COMPILE_DEFINITIONS SURF4_OIIO_LINKED)
endif()
target_include_directories(surf4_core PUBLIC ${PROJECT_SOURCE_DIR})
# Embree answers the boundary-distance queries (core/boundary); it stays private to the one
# .cpp that wraps it.
find_package(embree 3 REQUIRED)
target_link_libraries(surf4_core PUBLIC TBB::tbb Threads::Threads glm::glm
  PRIVATE embree tomlplusplus::tomlplusplus ${CMAKE_DL_LIBS})
# Point files record the version that wrote them.
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/io/point_io.cpp APPEND PROPERTY
  COMPILE_DEFINITIONS SURF4_VERSION="${PROJECT_VERSION}")
