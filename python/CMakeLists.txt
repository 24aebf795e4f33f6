# The Python API: the extension surf4._surf4 (pybind11, src/) and the package surf4/ around it,
# laid out in <build>/python/surf4/ so that PYTHONPATH=<build>/python imports it, installed
# into site-packages by `cmake --install`, and tested by pytest (tests/, ctest label python).
surf4_layer(python DIR python DEPS pipeline scene gl raster render boundary sample eval shade view io expr geom util)

set(SURF4_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/surf4)
file(GLOB surf4_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(surf4_python MODULE NO_EXTRAS ${surf4_python_sources})
target_link_libraries(surf4_python PRIVATE surf4_pipeline surf4_core TBB::tbb)
target_include_directories(surf4_python PRIVATE ${Python3_NumPy_INCLUDE_DIRS})
# NO_EXTRAS: no link-time optimisation (its link of every static library is slow and warns in
# libstdc++ as the compile does not); the module exports its init function alone.
set_target_properties(surf4_python PROPERTIES OUTPUT_NAME _surf4 LIBRARY_OUTPUT_DIRECTORY ${SURF4_PYTHON_PACKAGE_DIR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

# The package's Python files beside the extension (copied on every build that changes them).
file(GLOB surf4_python_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/surf4/*.py)
set(surf4_python_copies "")
foreach(f IN LISTS surf4_python_files)
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${SURF4_PYTHON_PACKAGE_DIR}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${SURF4_PYTHON_PACKAGE_DIR}/${name}
    DEPENDS ${f} VERBATIM)
  list(APPEND surf4_python_copies ${SURF4_PYTHON_PACKAGE_DIR}/${name})
endforeach()
add_custom_target(surf4_python_package ALL DEPENDS ${surf4_python_copies})
add_dependencies(surf4_python surf4_python_package)

# The C++ side of python/bench/eval_bench.py: the batched evaluator on as many distinct points
# as Map.eval is given (bench/eval_bench.cpp cycles through 1024).
if(SURF4_BUILD_BENCH)
  add_executable(eval_reference bench/eval_reference.cpp)
  target_link_libraries(eval_reference PRIVATE surf4_core)
endif()

# site-packages relative to the install prefix: the interpreter's own (lib/python3.11/dist-packages
# under Debian's /usr/local), else its posix_prefix scheme's (lib/python3.X/site-packages).
if(NOT DEFINED SURF4_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
    "import os, sysconfig, sys; p = sysconfig.get_path('platlib'); pre = sys.argv[1].rstrip('/'); print(os.path.relpath(p, pre) if p.startswith(pre + '/') else sysconfig.get_path('platlib', 'posix_prefix', vars={'platbase': '/', 'base': '/'}).lstrip('/'))"
    "${CMAKE_INSTALL_PREFIX}"
    OUTPUT_VARIABLE surf4_site OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(SURF4_PYTHON_INSTALL_DIR "${surf4_site}" CACHE STRING "Where `cmake --install` puts the package surf4, relative to the prefix")
endif()
install(TARGETS surf4_python LIBRARY DESTINATION ${SURF4_PYTHON_INSTALL_DIR}/surf4)
install(FILES ${surf4_python_files} DESTINATION ${SURF4_PYTHON_INSTALL_DIR}/surf4)

# pytest on the build tree's package, with the program it compares against.
if(SURF4_BUILD_TESTS AND BUILD_TESTING)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE surf4_no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(surf4_no_pytest EQUAL 0)
    add_test(NAME Python.Pytest
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(Python.Pytest PROPERTIES LABELS python TIMEOUT 300
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};SURF4_EXE=$<TARGET_FILE:surf4>;SURF4_OIIO_MODULE=$<TARGET_FILE:surf4_oiio>")
    add_test(NAME Python.InstalledPackageWorks
             COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_test
                     -DPYTHON=${Python3_EXECUTABLE} -DSITE=${SURF4_PYTHON_INSTALL_DIR}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/install_test.cmake)
    set_tests_properties(Python.InstalledPackageWorks PROPERTIES LABELS "python;install" TIMEOUT 120)
    if(TARGET eval_reference)
      add_test(NAME Python.EvalReferencePrintsNsPerPoint COMMAND eval_reference f 1024 1)
      set_tests_properties(Python.EvalReferencePrintsNsPerPoint PROPERTIES LABELS python TIMEOUT 60
        PASS_REGULAR_EXPRESSION "^[0-9]+\\.[0-9]+\n$")
    endif()
  else()
    message(STATUS "surf4: pytest (python3-pytest) not found for ${Python3_EXECUTABLE}: the Python tests are not registered")
  endif()
endif()
