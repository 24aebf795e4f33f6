# `cmake --install <build> [--prefix P]`:
#   bin/surf4                              the program
#   lib/surf4/libsurf4_oiio.so             its OpenImageIO module, which an installed surf4
#                                          finds relative to itself (core/io/oiio_module.cpp),
#                                          so the prefix can be moved
#   lib/libsurf4_<module>.a                the libraries (static, position-independent)
#   include/surf4/<module dir>/*.h         their public headers (not the detail/ ones)
#   lib/cmake/surf4/surf4Config.cmake      the CMake package: find_package(surf4) gives
#                                          surf4::core (every core module), surf4::raster,
#                                          surf4::gl, surf4::pipeline, surf4::<module>
# A program other than bin/surf4 that links the libraries finds the module at
# $SURF4_OIIO_MODULE, else where the build tree put it.
include(CMakePackageConfigHelpers)

install(TARGETS surf4 RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

get_property(surf4_modules GLOBAL PROPERTY SURF4_LIBRARY_MODULES)
set(surf4_targets surf4_core surf4_oiio)
foreach(m IN LISTS surf4_modules)
  list(APPEND surf4_targets surf4_${m})
  get_property(dir GLOBAL PROPERTY SURF4_MODULE_DIR_${m})
  # Public headers: the module folder's own .h files (and shading.glsl, which shading.h
  # includes); detail/ and other subfolders stay behind.
  file(GLOB headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${dir}/*.h ${PROJECT_SOURCE_DIR}/${dir}/*.glsl)
  if(headers)
    install(FILES ${headers} DESTINATION ${SURF4_INSTALL_INCLUDEDIR}/${dir})
  endif()
endforeach()
install(TARGETS ${surf4_targets} EXPORT surf4Targets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${SURF4_INSTALL_MODULEDIR}
  INCLUDES DESTINATION ${SURF4_INSTALL_INCLUDEDIR})
install(EXPORT surf4Targets NAMESPACE surf4:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/surf4)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/surf4Config.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/surf4Config.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/surf4)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/surf4ConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/surf4Config.cmake ${CMAKE_CURRENT_BINARY_DIR}/surf4ConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/surf4)
