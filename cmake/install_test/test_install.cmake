# Installs the build, moves the installed prefix elsewhere, and renders a PNG with the moved
# program: it must load the moved prefix's OpenImageIO module (lib/surf4/), not the build
# tree's. Then SURF4_OIIO_MODULE must still win over both. Run as
#   cmake -DBUILD_DIR=<build> -DWORK=<scratch dir> [-DCONFIG=<config>] -P test_install.cmake
# Leaves the moved prefix at <WORK>/moved for the package test.
cmake_minimum_required(VERSION 3.25)
if(NOT BUILD_DIR OR NOT WORK)
  message(FATAL_ERROR "test_install.cmake: BUILD_DIR and WORK must be set")
endif()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

set(config_args "")
if(CONFIG)
  set(config_args --config ${CONFIG})
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK}/staged ${config_args}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc}):\n${out}\n${err}")
endif()
foreach(f bin/surf4 lib/surf4/libsurf4_oiio.so lib/libsurf4_util.a lib/cmake/surf4/surf4Config.cmake
          include/surf4/core/util/error.h)
  if(NOT EXISTS ${WORK}/staged/${f})
    message(FATAL_ERROR "cmake --install did not install ${f}")
  endif()
endforeach()
file(GLOB_RECURSE private_headers ${WORK}/staged/include/*/detail/*)
if(private_headers)
  message(FATAL_ERROR "private (detail/) headers were installed: ${private_headers}")
endif()

# Relocate: the prefix the install wrote is gone.
file(RENAME ${WORK}/staged ${WORK}/moved)
set(surf4 ${WORK}/moved/bin/surf4)
set(png ${WORK}/x.png)

# LD_DEBUG=files,libs makes the dynamic loader name every library it opens (on stderr): the
# module's path given to dlopen, or (sanitizer builds, which link it) the path its RUNPATH led to.
# A TIFF needs the module (surf4 writes PNG files itself, core/io/detail/png_encoder.h).
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=SURF4_OIIO_MODULE LD_DEBUG=files,libs
                        ${surf4} render --preset a --depth 16 --size 64x64 -o ${WORK}/x.tif
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the moved surf4 failed to render (${rc}):\n${out}\n${err}")
endif()
string(REGEX MATCHALL "file=/[^ \t\n]*libsurf4_oiio[^ \t\n]*" loaded "${err}")
list(REMOVE_DUPLICATES loaded)
list(LENGTH loaded n)
if(NOT n EQUAL 1 OR NOT loaded MATCHES "/moved/bin/\\.\\./lib/surf4/libsurf4_oiio\\.so$")
  message(FATAL_ERROR "the moved surf4 loaded '${loaded}', not its own lib/surf4/libsurf4_oiio.so")
endif()

# A valid 64x64 PNG: the signature, an IHDR of 64 x 64 first, an IEND chunk last.
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=SURF4_OIIO_MODULE
                        ${surf4} render --preset a --depth 16 --size 64x64 -o ${png}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the moved surf4 failed to render a PNG (${rc}):\n${out}\n${err}")
endif()
if(NOT EXISTS ${png})
  message(FATAL_ERROR "no ${png}")
endif()
file(READ ${png} head LIMIT 24 HEX)
if(NOT head MATCHES "^89504e470d0a1a0a0000000d494844520000004000000040$")
  message(FATAL_ERROR "${png} is not a 64x64 PNG (first bytes ${head})")
endif()
file(SIZE ${png} size)
math(EXPR tail_at "${size} - 12")
file(READ ${png} tail OFFSET ${tail_at} HEX)
if(NOT tail STREQUAL "0000000049454e44ae426082")
  message(FATAL_ERROR "${png} does not end with an IEND chunk (last bytes ${tail})")
endif()

# SURF4_OIIO_MODULE keeps priority over the installed module.
execute_process(COMMAND ${CMAKE_COMMAND} -E env SURF4_OIIO_MODULE=${WORK}/nonexistent/libsurf4_oiio.so
                        ${surf4} render --preset a --depth 16 --size 64x64 -o ${WORK}/y.tif
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "${WORK}/nonexistent/libsurf4_oiio.so")
  message(FATAL_ERROR "SURF4_OIIO_MODULE did not take priority (status ${rc}):\n${err}")
endif()
# The window module (where the build has one): `surf4 view` without a display loads the moved
# prefix's lib/surf4/surf4_window.so, which then says there is no display.
if(WINDOW_MODULE)
  if(NOT EXISTS ${WORK}/moved/lib/surf4/surf4_window.so)
    message(FATAL_ERROR "cmake --install did not install lib/surf4/surf4_window.so")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY --unset=WAYLAND_DISPLAY --unset=SURF4_WINDOW_MODULE
                          LD_DEBUG=files ${surf4} view --preset a --depth 16
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(REGEX MATCHALL "file=/[^ \t\n]*surf4_window[^ \t\n]*" window "${err}")
  list(REMOVE_DUPLICATES window)
  list(LENGTH window n)
  if(NOT rc EQUAL 2 OR NOT err MATCHES "no display" OR NOT n EQUAL 1
     OR NOT window MATCHES "/moved/bin/\\.\\./lib/surf4/surf4_window\\.so$")
    message(FATAL_ERROR "the moved surf4 view (status ${rc}) loaded '${window}', not its own lib/surf4/surf4_window.so")
  endif()
  set(loaded "${loaded} ${window}")
endif()
message(STATUS "installed, moved, rendered ${png} (${size} bytes) with ${loaded}")
