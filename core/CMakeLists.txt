# surf4_core: expressions, interval and point evaluation, sampling, view and shading math, I/O.
find_package(glm CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)
# Debian's OpenImageIO CMake package names /usr/include/opencv4 (absent without OpenCV), which
# CMake rejects; its pkg-config file is clean.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
file(GLOB_RECURSE SURF4_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(surf4_core STATIC ${SURF4_CORE_SOURCES})
target_include_directories(surf4_core PUBLIC ${PROJECT_SOURCE_DIR})
# Embree answers the boundary-distance queries (core/boundary); it stays private to the one
# .cpp that wraps it.
find_package(embree 3 REQUIRED)
target_link_libraries(surf4_core PUBLIC TBB::tbb Threads::Threads glm::glm
  PRIVATE embree PkgConfig::OIIO tomlplusplus::tomlplusplus)
# Point files record the version that wrote them.
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/io/point_io.cpp APPEND PROPERTY
  COMPILE_DEFINITIONS SURF4_VERSION="${PROJECT_VERSION}")
