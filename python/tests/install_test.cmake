# `cmake --install` into a scratch prefix, then the installed package imports (without the
# build tree on the path) and samples and renders. Run as
#   cmake -DBUILD_DIR=<build> -DWORK=<scratch> -DPYTHON=<interpreter> -DSITE=<site dir relative to the prefix> -P install_test.cmake
file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK}/prefix"
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
string(CONCAT script "import surf4, sys; p = surf4.__file__; assert p.startswith(sys.argv[1]), p; "
           "ps = surf4.sample(surf4.Map.preset('a'), depth=12); img = surf4.render(ps, size=(32, 32)); "
           "assert len(ps) > 0 and img.shape == (32, 32, 4) and img[..., :3].any(); print('installed surf4 at', p)")
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=SURF4_OIIO_MODULE "PYTHONPATH=${WORK}/prefix/${SITE}"
                        ${PYTHON} -c "${script}" "${WORK}/prefix/"
                WORKING_DIRECTORY "${WORK}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the installed package does not work (${rc})")
endif()
