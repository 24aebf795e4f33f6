# surf4: sampling and rendering implicit surfaces F^-1(0,0) in R4.
# Top level: core/ (expressions, intervals, sampling, view, shading, I/O), raster/ (CPU splatter),
# gl/ (OSMesa/OpenGL mirror), app/ (the surf4 program), tests/, bench/, fuzz/.
cmake_minimum_required(VERSION 3.25)
project(surf4 VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SURF4_NATIVE "Compile for the host CPU (-march=native)" ON)
option(SURF4_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SURF4_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(SURF4_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SURF4_WERROR "Treat compiler warnings as errors (CI: the ci preset and .ci/run)" OFF)

# Warnings on everywhere; no FMA contraction anywhere: the interval code relies on each
# operation rounding once, and the raster backend must reproduce GL's float arithmetic.
# No errno from libm: it changes no value, and lets loops with sqrt vectorise.
add_compile_options(-Wall -Wextra -ffp-contract=off -fno-math-errno)
# GCC 12's late (after-inlining) access warnings fire inside libstdc++ on correct code, so they
# are off by name for GCC; every other warning stays on:
#   -Wrestrict           std::string assigned a one-character literal (`dir = "."` in
#                        core/os/process.cpp): "accessing 9223372036854775810 or more bytes ...
#                        may overlap" in char_traits::copy, GCC PR 105329;
#   -Wstringop-overflow  std::vector<uint8_t>::insert(end(), {...}) into an empty vector
#                        (core/io/gif_encoder.cpp): "writing 1 or more bytes into a region of
#                        size 0" in __copy_move, GCC PR 106199 / PR 100366.
# Clang has neither warning's false positives.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
  add_compile_options(-Wno-restrict -Wno-stringop-overflow)
endif()
# And with the sanitizers, GCC 12 reports -Wmaybe-uninitialized in std::function's move
# constructor inside std::regex's NFA (regex_automaton.h, from the tests' std::regex): the
# instrumentation hides the initialisation from the warning's flow analysis.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND SURF4_SANITIZE)
  add_compile_options(-Wno-maybe-uninitialized)
endif()
# Clang (14 and later, in -Wall): -Wbitwise-instead-of-logical flags `is_empty(a) | is_empty(b)`
# on bools; the interval kernels (core/ops/interval_ops.cpp) combine conditions with | and &
# on purpose, both sides evaluated and branch-free, so that the batched loops vectorise.
# -Wunknown-pragmas: raster/splatter.cpp's `#pragma GCC ivdep` is GCC's, which clang ignores.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_compile_options(-Wno-bitwise-instead-of-logical -Wno-unknown-pragmas)
endif()
# Warnings as errors for every target of this project (external headers are system headers,
# whose warnings the compilers do not report).
if(SURF4_WERROR)
  add_compile_options(-Werror)
endif()
if(SURF4_NATIVE)
  add_compile_options(-march=native)
else()
  # Without -march=native the lane types (GCC vectors of 32 and 64 bytes: the sampler's, the
  # splatter's and the surfel code's) are wider than the target's registers, and GCC warns that
  # passing them by value changes the ABI. Every such function is internal and built with the
  # same flags, so no ABI is crossed.
  add_compile_options(-Wno-psabi)
endif()
if(SURF4_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)

include(CTest)
include(GNUInstallDirs)
# Where `cmake --install` puts the OpenImageIO module (beside nothing else of surf4's) and the
# public headers (include/surf4/core/util/error.h, ...: #include "core/util/error.h").
set(SURF4_INSTALL_MODULEDIR ${CMAKE_INSTALL_LIBDIR}/surf4)
set(SURF4_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/surf4)
include(cmake/surf4_module.cmake)

add_subdirectory(core)
add_subdirectory(raster)
add_subdirectory(gl)
add_subdirectory(pipeline)
add_subdirectory(app)
# The Python API (python/), when pybind11, Python 3's headers and NumPy are found.
include(cmake/surf4_python.cmake)
if(SURF4_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(SURF4_BUILD_TESTS AND BUILD_TESTING)
  add_subdirectory(tests)
  add_subdirectory(fuzz)
  include(cmake/surf4_build_tests.cmake)
endif()
if(SURF4_BUILD_BENCH)
  add_subdirectory(bench)
endif()
surf4_layering_check()
include(cmake/surf4_install.cmake)
