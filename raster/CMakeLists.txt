# surf4_raster: the multithreaded CPU point splatter (the reference renderer).
file(GLOB_RECURSE SURF4_RASTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(SURF4_RASTER_SOURCES)
  add_library(surf4_raster STATIC ${SURF4_RASTER_SOURCES})
  target_link_libraries(surf4_raster PUBLIC surf4_core)
else()
  add_library(surf4_raster INTERFACE)
  target_link_libraries(surf4_raster INTERFACE surf4_core)
endif()
