# Tests of the build itself (not of a module): the private-header rule of the layering check,
# and the install (relocated program, CMake package). Labels: core (the layering fixtures),
# install.

# The layering check's private-header rule, on the fixture tests/layering/private: bad/c.cpp
# includes low's detail/ header (another module's private header) and bad/d.h, a public
# header, includes bad's own detail/ header (it would not be installed); low's own .cpp
# including its detail/ header passes.
set(surf4_fixture ${PROJECT_SOURCE_DIR}/tests/layering/private)
add_test(NAME LayeringCheck.RefusesAnotherModulesPrivateHeader
         COMMAND ${CMAKE_COMMAND} -DTABLE=${surf4_fixture}/forbidden.txt -DROOT=${surf4_fixture}
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)
set_tests_properties(LayeringCheck.RefusesAnotherModulesPrivateHeader PROPERTIES LABELS core
  PASS_REGULAR_EXPRESSION "bad/c.cpp: #include \"low/detail/impl.h\": .*private header of module 'low'.*bad/d.h: #include \"bad/detail/e.h\": .*public header.*2 forbidden include")
add_test(NAME LayeringCheck.AcceptsAModulesOwnPrivateHeader
         COMMAND ${CMAKE_COMMAND} -DTABLE=${surf4_fixture}/allowed.txt -DROOT=${surf4_fixture}
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)
set_tests_properties(LayeringCheck.AcceptsAModulesOwnPrivateHeader PROPERTIES LABELS core)

# `cmake --install` into a scratch prefix, moved elsewhere: the moved surf4 renders a PNG with
# its own OpenImageIO module (and `surf4 view` loads its own window module); then a program
# outside the tree builds against the moved
# package (find_package(surf4)) and runs.
set(surf4_install_work ${CMAKE_BINARY_DIR}/install_test)
add_test(NAME Install.RelocatedPrefixRenders
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DWORK=${surf4_install_work} -DCONFIG=$<CONFIG>
                 -DWINDOW_MODULE=$<BOOL:${SURF4_VIEWER_WINDOW}>
                 -P ${PROJECT_SOURCE_DIR}/cmake/install_test/test_install.cmake)
set_tests_properties(Install.RelocatedPrefixRenders PROPERTIES LABELS install FIXTURES_SETUP surf4_installed
  TIMEOUT 120)
# (Not in sanitizer builds: the consumer would need their link flags.)
if(NOT SURF4_SANITIZE)
  add_test(NAME Install.PackageConsumerBuilds
           COMMAND ${CMAKE_COMMAND} -DWORK=${surf4_install_work} -DSOURCE=${PROJECT_SOURCE_DIR}/cmake/install_test/consumer
                   -DCXX=${CMAKE_CXX_COMPILER} -P ${PROJECT_SOURCE_DIR}/cmake/install_test/test_package.cmake)
  set_tests_properties(Install.PackageConsumerBuilds PROPERTIES LABELS install FIXTURES_REQUIRED surf4_installed
    TIMEOUT 300)
endif()
