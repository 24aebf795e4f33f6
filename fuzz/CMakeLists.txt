# The fuzz targets: libFuzzer with ASan and UBSan, built with clang whatever compiler builds
# the rest, each run briefly by CTest (label fuzz) and at length on request (label fuzz_long,
# which the test presets leave out: `ctest --preset fuzz-long` runs those).
#   parser_fuzz        compile_map and the evaluators it feeds
#   complex_parser_fuzz  compile_complex_value (complex input) and the same evaluators
#   point_reader_fuzz  read_points on PLY and CSV files
#   scene_fuzz         read_scene and its round trip through scene_to_toml
set(SURF4_FUZZ_SECONDS 20 CACHE STRING "How long each fuzz test (label fuzz) fuzzes, in seconds")
set(SURF4_FUZZ_LONG_SECONDS 300 CACHE STRING "How long each fuzz_long test fuzzes, in seconds")
option(SURF4_FUZZ_CHECK_INTERVALS
       "parser_fuzz also checks that interval enclosures contain the point values" ON)

set(fuzz_targets parser_fuzz point_reader_fuzz scene_fuzz complex_parser_fuzz)

find_program(SURF4_CLANGXX NAMES clang++ clang++-14 clang++-15 clang++-16)
set(fuzz_runtime "")
if(SURF4_CLANGXX)
  execute_process(COMMAND ${SURF4_CLANGXX} -print-file-name=libclang_rt.fuzzer-x86_64.a
                  OUTPUT_VARIABLE fuzz_runtime OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(NOT SURF4_CLANGXX OR NOT IS_ABSOLUTE "${fuzz_runtime}" OR NOT EXISTS "${fuzz_runtime}")
  foreach(name ${fuzz_targets})
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -E echo
             "${name}: SKIPPED: needs clang++ with libFuzzer (Debian: clang libclang-rt-14-dev)")
    set_tests_properties(${name} PROPERTIES LABELS fuzz SKIP_REGULAR_EXPRESSION "SKIPPED")
  endforeach()
  return()
endif()

set(fuzz_common_flags -std=c++20 -O1 -gline-tables-only -fno-omit-frame-pointer -ffp-contract=off
  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -I${PROJECT_SOURCE_DIR})

# surf4_add_fuzzer(<name> SOURCES <files...> [FLAGS <flags...>] [DICT <file>]
#                  [SEEDS <dir>] [MAX_LEN <bytes>])
# Builds bin/<name> from fuzz/<name>.cpp and SOURCES outside the CMake targets, with clang
# (objects under obj/<name>/, so that targets with different FLAGS share none), and adds the
# tests <name>_build (label fuzz; the fixture the other two need), <name> (label fuzz, for
# SURF4_FUZZ_SECONDS) and <name>_long (label fuzz_long, for SURF4_FUZZ_LONG_SECONDS). The
# seeds in SEEDS are only read: new inputs go to the work corpus <build>/fuzz/corpus/<name>/,
# which the next run starts from. A crash, leak, UB report or an input running over 10 s
# fails the test; libFuzzer prints the input and saves it under <build>/fuzz/artifacts/<name>/.
function(surf4_add_fuzzer name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "DICT;MAX_LEN;SEEDS" "SOURCES;FLAGS")
  if(NOT arg_MAX_LEN)
    set(arg_MAX_LEN 4096)
  endif()
  set(flags ${fuzz_common_flags} ${arg_FLAGS})
  set(objdir ${CMAKE_CURRENT_BINARY_DIR}/obj/${name})
  set(workdir ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  set(artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name})
  file(MAKE_DIRECTORY ${objdir} ${CMAKE_CURRENT_BINARY_DIR}/bin ${workdir} ${artifacts})
  set(objects "")
  foreach(src ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp ${arg_SOURCES})
    file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${src})
    string(REPLACE "/" "_" obj ${rel})
    set(obj ${objdir}/${obj}.o)
    add_custom_command(OUTPUT ${obj}
      COMMAND ${SURF4_CLANGXX} ${flags} -MD -MF ${obj}.d -c ${src} -o ${obj}
      DEPENDS ${src} DEPFILE ${obj}.d
      COMMENT "Building (clang, libFuzzer) ${rel} for ${name}" VERBATIM)
    list(APPEND objects ${obj})
  endforeach()
  set(binary ${CMAKE_CURRENT_BINARY_DIR}/bin/${name})
  add_custom_command(OUTPUT ${binary}
    COMMAND ${SURF4_CLANGXX} ${flags} ${objects} -o ${binary}
    DEPENDS ${objects} COMMENT "Linking ${name}" VERBATIM)
  # Not part of ALL: the <name>_build test builds it (the first run pays for the clang build).
  add_custom_target(${name} DEPENDS ${binary})

  add_test(NAME ${name}_build COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target ${name})
  set_tests_properties(${name}_build PROPERTIES LABELS fuzz FIXTURES_SETUP ${name}_binary
                       TIMEOUT 600)
  set(args ${workdir} ${arg_SEEDS} -timeout=10 -rss_limit_mb=2048 -max_len=${arg_MAX_LEN}
           -print_final_stats=1 -artifact_prefix=${artifacts}/)
  if(arg_DICT)
    list(APPEND args -dict=${arg_DICT})
  endif()
  set(env "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
  add_test(NAME ${name} COMMAND ${binary} ${args} -max_total_time=${SURF4_FUZZ_SECONDS})
  set_tests_properties(${name} PROPERTIES LABELS fuzz FIXTURES_REQUIRED ${name}_binary
                       TIMEOUT 120 ENVIRONMENT "${env}")
  add_test(NAME ${name}_long COMMAND ${binary} ${args} -max_total_time=${SURF4_FUZZ_LONG_SECONDS})
  math(EXPR long_timeout "${SURF4_FUZZ_LONG_SECONDS} + 120")
  set_tests_properties(${name}_long PROPERTIES LABELS fuzz_long FIXTURES_REQUIRED ${name}_binary
                       TIMEOUT ${long_timeout} ENVIRONMENT "${env}")
endfunction()

# What compile_map needs, plus the evaluators the target runs on accepted maps; no TBB.
file(GLOB fuzz_expr_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/core/expr/*.cpp)
set(fuzz_parser_sources ${fuzz_expr_sources}
    ${PROJECT_SOURCE_DIR}/core/ops/interval_ops.cpp
    ${PROJECT_SOURCE_DIR}/core/eval/interval_evaluator.cpp
    ${PROJECT_SOURCE_DIR}/core/eval/interval_plan.cpp
    ${PROJECT_SOURCE_DIR}/core/eval/point_program.cpp
    ${PROJECT_SOURCE_DIR}/core/eval/point_evaluator.cpp
    ${PROJECT_SOURCE_DIR}/core/eval/gradient_evaluator.cpp)
set(parser_flags "")
if(SURF4_FUZZ_CHECK_INTERVALS)
  set(parser_flags -DSURF4_FUZZ_CHECK_INTERVALS)
endif()
surf4_add_fuzzer(parser_fuzz
  SOURCES ${fuzz_parser_sources}
  FLAGS ${parser_flags}
  DICT ${CMAKE_CURRENT_SOURCE_DIR}/parser.dict
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus
  MAX_LEN 1024)
surf4_add_fuzzer(complex_parser_fuzz
  SOURCES ${fuzz_parser_sources}
  FLAGS ${parser_flags}
  DICT ${CMAKE_CURRENT_SOURCE_DIR}/complex.dict
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus_complex
  MAX_LEN 1024)

# The point readers and writers with what they include, one source per line: a file split
# out of point_io.cpp is one more line here (a missing one shows as an undefined symbol when
# the target links).
set(point_io_sources
  ${PROJECT_SOURCE_DIR}/core/io/point_io.cpp
  ${PROJECT_SOURCE_DIR}/core/os/atomic_file.cpp
  ${PROJECT_SOURCE_DIR}/core/util/memory_budget.cpp
  ${PROJECT_SOURCE_DIR}/core/geom/bulk_allocator.cpp)
surf4_add_fuzzer(point_reader_fuzz
  SOURCES ${point_io_sources}
  DICT ${CMAKE_CURRENT_SOURCE_DIR}/points.dict
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus_points)

# toml++ compiled into the target (its header-only mode), so the fuzzer instruments and
# sanitizes the parser too instead of calling Debian's uninstrumented libtomlplusplus.so.
# Without float-cast-overflow: Debian's toml++ 3.3 estimates an array's printed width with
# static_cast<size_t>(log10(v)) (toml_formatter.inl, toml_formatter_count_inline_columns),
# undefined for 0 < |v| <= 0.1, NaN and infinities, so every scene with angles = [0.05, ...]
# stopped the fuzzer inside the library. On x86 the cast yields a huge width, which only
# makes the array print on several lines; core/scene itself casts no float to an integer.
# With NDEBUG, as Debian builds libtomlplusplus.so: toml++'s internal assertions are stricter
# than its error paths (parse_key asserts on "[,x]", which the library built without
# assertions rejects as a parse error, the case that matters); core/scene has no assert.
surf4_add_fuzzer(scene_fuzz
  SOURCES ${PROJECT_SOURCE_DIR}/core/scene/scene.cpp ${PROJECT_SOURCE_DIR}/core/scene/scene_toml.cpp
          ${PROJECT_SOURCE_DIR}/core/os/atomic_file.cpp ${PROJECT_SOURCE_DIR}/core/util/number_text.cpp
          # what the schema's checks name: presets and expressions, colormaps
          ${fuzz_expr_sources} ${PROJECT_SOURCE_DIR}/core/ops/interval_ops.cpp ${PROJECT_SOURCE_DIR}/core/shade/colormap.cpp
  FLAGS -DTOML_HEADER_ONLY=1 -DNDEBUG -fno-sanitize=float-cast-overflow
  DICT ${CMAKE_CURRENT_SOURCE_DIR}/scene.dict
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus_scene)
