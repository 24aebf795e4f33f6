# surf4_core: expressions, interval and point evaluation, sampling, view and shading math, I/O.
file(GLOB_RECURSE SURF4_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(surf4_core STATIC ${SURF4_CORE_SOURCES})
target_include_directories(surf4_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(surf4_core PUBLIC TBB::tbb Threads::Threads)
