# What a program must export for a module that binds to the program's own code
# (app/view/CMakeLists.txt: the window module). Run as
#   cmake -DNM=<nm> -DMODULE=<module.so> -DDYNAMIC_LIST=<out> -DUNDEFINED=<out> [-DSTAMP=<file>]
#         -P module_exports.cmake
# DYNAMIC_LIST: a --dynamic-list of every symbol the module names, defined or not, so that the
# program exports its definition of each (the module's own copies of inline functions, templates
# and their static data then bind to the program's too: one of each in the process). Names the
# program does not define are ignored by the linker.
# UNDEFINED: a response file of --undefined=<symbol> for each symbol the module needs, so that
# the program's link pulls in every member of its static libraries that the module calls, even
# where the program itself calls none of it. Names defined nowhere stay undefined, harmlessly.
cmake_minimum_required(VERSION 3.25)
foreach(v NM MODULE DYNAMIC_LIST UNDEFINED)
  if(NOT ${v})
    message(FATAL_ERROR "module_exports.cmake: ${v} must be set")
  endif()
endforeach()
execute_process(COMMAND ${NM} -D --format=posix ${MODULE} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} -D ${MODULE} failed (${rc}): ${err}")
endif()
string(REPLACE "\n" ";" lines "${out}")
set(all "")
set(undefined "")
foreach(line IN LISTS lines)
  # "name type [value size]"; a versioned name is name@VERSION (or @@).
  if(NOT line MATCHES "^([^ @]+)(@[^ ]*)? ([A-Za-z])")
    continue()
  endif()
  set(name ${CMAKE_MATCH_1})
  set(type ${CMAKE_MATCH_3})
  if(type STREQUAL "w" OR type STREQUAL "v")
    continue()  # weak undefined (__gmon_start__, ...): nobody's to supply
  endif()
  list(APPEND all ${name})
  if(type STREQUAL "U")
    list(APPEND undefined "--undefined=${name}")
  endif()
endforeach()
list(REMOVE_DUPLICATES all)
list(REMOVE_DUPLICATES undefined)
list(LENGTH undefined n_undefined)
if(n_undefined EQUAL 0)
  message(FATAL_ERROR "module_exports.cmake: ${MODULE} needs no symbol at all: not a module of this project?")
endif()
set(body "")
foreach(name IN LISTS all)
  string(APPEND body "  \"${name}\";\n")
endforeach()
string(JOIN "\n" rsp ${undefined})
# Written only when changed, so that an unchanged module does not relink the program.
file(CONFIGURE OUTPUT ${DYNAMIC_LIST} CONTENT "{\n${body}};\n" @ONLY)
file(CONFIGURE OUTPUT ${UNDEFINED} CONTENT "${rsp}\n" @ONLY)
if(STAMP)
  file(TOUCH ${STAMP})
endif()
