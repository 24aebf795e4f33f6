# Benchmarks: one executable per bench/*.cpp (Google Benchmark or a table-printing program).
find_package(benchmark REQUIRED)
file(GLOB SURF4_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${SURF4_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE surf4_core surf4_raster surf4_gl surf4_pipeline benchmark::benchmark)
endforeach()
