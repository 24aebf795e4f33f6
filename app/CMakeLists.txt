# The surf4 command-line program: thin subcommands over the libraries.
file(GLOB SURF4_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The program's operator new (huge pages for large blocks) would hide allocations from the
# sanitizers' own: left out of their build.
if(SURF4_SANITIZE)
  list(REMOVE_ITEM SURF4_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/large_allocations.cpp)
endif()
add_executable(surf4 ${SURF4_APP_SOURCES})
surf4_layer(app DIR app DEPS viewer pipeline scene gl raster render io boundary shade view sample geom eval expr util)
add_subdirectory(view)
target_link_libraries(surf4 PRIVATE surf4_viewer surf4_core surf4_raster surf4_gl surf4_pipeline CLI11::CLI11)
