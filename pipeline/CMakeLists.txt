# surf4_pipeline: a Scene rendered as a library (prepare_scene, render_scene), above every
# backend and the boundary distance, for the program, the tests and the benchmarks.
# FreeType sets the text of the picture aids (pipeline/overlay.h): its headers give the types,
# and the library itself is loaded with dlopen when text is first drawn
# (pipeline/detail/freetype_api.h), so that nothing links it.
find_package(Freetype REQUIRED)
surf4_module(pipeline DIR pipeline DEPS scene gl raster render boundary sample shade view io expr geom util
             PRIVATE_LIBS ${CMAKE_DL_LIBS})
target_include_directories(surf4_pipeline SYSTEM PRIVATE ${FREETYPE_INCLUDE_DIRS})
