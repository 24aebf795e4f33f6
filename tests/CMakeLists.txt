# One GoogleTest executable per folder under tests/ (tests/core -> surf4_core_tests, ...), from
# every .cpp below it: tests/core/<module>/ mirrors core/<module>/. tests/support holds headers
# only (shared helpers, the conformance suites that backend folders instantiate).
find_package(GTest REQUIRED)
include(GoogleTest)
find_library(MPFI_LIBRARY mpfi REQUIRED)
find_library(MPFR_LIBRARY mpfr REQUIRED)
find_library(GMP_LIBRARY gmp REQUIRED)

file(GLOB SURF4_TEST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${SURF4_TEST_DIRS})
  get_filename_component(module ${dir} NAME)
  # tests/layering holds source trees for the layering check (below), not tests to compile.
  if(IS_DIRECTORY ${dir} AND NOT module STREQUAL "layering")
    file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(sources)
      set(target surf4_${module}_tests)
      add_executable(${target} ${sources})
      target_link_libraries(${target} PRIVATE surf4_core surf4_raster surf4_gl surf4_pipeline
        GTest::gtest GTest::gtest_main ${MPFI_LIBRARY} ${MPFR_LIBRARY} ${GMP_LIBRARY})
      target_compile_definitions(${target} PRIVATE SURF4_BINARY="$<TARGET_FILE:surf4>"
        SURF4_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
      add_dependencies(${target} surf4)
      gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
    endif()
  endif()
endforeach()

# The layering check itself (cmake/check_layering.cmake, which every build runs on the real
# modules): on a fixture where a low module includes a high one's header it names the include
# and fails; with the dependency declared it passes.
add_test(NAME LayeringCheck.RefusesAnUndeclaredDependency
         COMMAND ${CMAKE_COMMAND} -DTABLE=${CMAKE_CURRENT_SOURCE_DIR}/layering/forbidden.txt
                 -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/layering -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)
set_tests_properties(LayeringCheck.RefusesAnUndeclaredDependency PROPERTIES LABELS core
  PASS_REGULAR_EXPRESSION "low/a.h: #include \"high/b.h\": module 'low' may not use module 'high'.*1 forbidden include")
add_test(NAME LayeringCheck.AcceptsADeclaredDependency
         COMMAND ${CMAKE_COMMAND} -DTABLE=${CMAKE_CURRENT_SOURCE_DIR}/layering/allowed.txt
                 -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/layering -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)
set_tests_properties(LayeringCheck.AcceptsADeclaredDependency PROPERTIES LABELS core)
