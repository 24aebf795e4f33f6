# surf4_module(<name> DIR <dir> [DEPS <module>...] [LIBS <external target>...]
#              [PRIVATE_LIBS <target>...] [EXCLUDE <regex>])
# One static library per module, surf4_<name>, from the .cpp files of <dir> (not its
# subfolders), position-independent (the Python module links them), with the modules it
# depends on linked PUBLIC. The declared DEPS are also the layering rule: the layering check
# (cmake/check_layering.cmake, run by every build) fails on any #include of another
# module's header that the DEPS, followed transitively, do not allow.
# Headers: the .h (and .glsl) files directly in <dir> are the module's public headers,
# installed under include/surf4/<dir>/; those under <dir>/detail/ are private to the module
# (only its own files may include them, and none of its public headers: the layering check
# enforces both) and are not installed.
function(surf4_module name)
  cmake_parse_arguments(M "" "DIR;EXCLUDE" "DEPS;LIBS;PRIVATE_LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${M_DIR}/*.cpp)
  if(M_EXCLUDE)
    list(FILTER sources EXCLUDE REGEX "${M_EXCLUDE}")
  endif()
  if(sources)
    add_library(surf4_${name} STATIC ${sources})
    set_target_properties(surf4_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_include_directories(surf4_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
    set(scope PUBLIC)
  else()
    add_library(surf4_${name} INTERFACE)
    target_include_directories(surf4_${name} INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
    set(scope INTERFACE)
  endif()
  set_target_properties(surf4_${name} PROPERTIES EXPORT_NAME ${name})
  foreach(d IN LISTS M_DEPS)
    target_link_libraries(surf4_${name} ${scope} surf4_${d})
  endforeach()
  if(M_LIBS)
    target_link_libraries(surf4_${name} ${scope} ${M_LIBS})
  endif()
  if(M_PRIVATE_LIBS)
    target_link_libraries(surf4_${name} PRIVATE ${M_PRIVATE_LIBS})
  endif()
  string(JOIN " " deps ${M_DEPS})
  set_property(GLOBAL APPEND PROPERTY SURF4_LAYERS "${name} ${M_DIR} ${deps}")
  set_property(GLOBAL APPEND PROPERTY SURF4_LAYER_DIRS "${M_DIR}")
  set_property(GLOBAL APPEND PROPERTY SURF4_LIBRARY_MODULES "${name}")
  set_property(GLOBAL PROPERTY SURF4_MODULE_DIR_${name} "${M_DIR}")
endfunction()

# A module that is not a library (the program, the GL backend's generated parts...): only its
# layering rule.
function(surf4_layer name)
  cmake_parse_arguments(M "" "DIR" "DEPS" ${ARGN})
  string(JOIN " " deps ${M_DEPS})
  set_property(GLOBAL APPEND PROPERTY SURF4_LAYERS "${name} ${M_DIR} ${deps}")
  set_property(GLOBAL APPEND PROPERTY SURF4_LAYER_DIRS "${M_DIR}")
endfunction()

# The build rule of the layering check, once every module is declared: the table of modules
# is written at configure time, and the check re-runs whenever a module's file changes.
function(surf4_layering_check)
  get_property(rows GLOBAL PROPERTY SURF4_LAYERS)
  get_property(dirs GLOBAL PROPERTY SURF4_LAYER_DIRS)
  string(JOIN "\n" table ${rows})
  file(WRITE ${CMAKE_BINARY_DIR}/layering.txt "${table}\n")
  set(files "")
  foreach(d IN LISTS dirs)
    file(GLOB_RECURSE f CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${d}/*.h ${PROJECT_SOURCE_DIR}/${d}/*.cpp
         ${PROJECT_SOURCE_DIR}/${d}/*.inc ${PROJECT_SOURCE_DIR}/${d}/*.glsl)
    list(APPEND files ${f})
  endforeach()
  set(stamp ${CMAKE_BINARY_DIR}/layering.stamp)
  add_custom_command(OUTPUT ${stamp}
    COMMAND ${CMAKE_COMMAND} -DTABLE=${CMAKE_BINARY_DIR}/layering.txt -DROOT=${PROJECT_SOURCE_DIR}
            -DSTAMP=${stamp} -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake
    DEPENDS ${files} ${CMAKE_BINARY_DIR}/layering.txt ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake
    COMMENT "Checking the module layering (cmake/check_layering.cmake)" VERBATIM)
  add_custom_target(surf4_layering ALL DEPENDS ${stamp})
endfunction()
