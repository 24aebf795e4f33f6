# Configures, builds and runs cmake/install_test/consumer against the moved install that
# test_install.cmake left at <WORK>/moved: find_package(surf4) and its targets must work from
# wherever the prefix lies. Run as
#   cmake -DWORK=<scratch dir> -DSOURCE=<consumer source> -DCXX=<compiler> -P test_package.cmake
cmake_minimum_required(VERSION 3.25)
set(bin ${WORK}/consumer-build)
file(REMOVE_RECURSE ${bin})
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE} -B ${bin} -DCMAKE_BUILD_TYPE=Release
                        -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_PREFIX_PATH=${WORK}/moved
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the consumer failed:\n${out}\n${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${bin} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the consumer failed:\n${out}\n${err}")
endif()
execute_process(COMMAND ${bin}/consumer RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "consumer: [1-9][0-9]* points")
  message(FATAL_ERROR "the consumer failed (${rc}):\n${out}\n${err}")
endif()
message(STATUS "${out}")
