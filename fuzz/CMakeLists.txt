# The parser fuzzer: compile_map (and the evaluators it feeds) under libFuzzer, ASan and UBSan,
# built with clang whatever compiler builds the rest, and run briefly by CTest (label fuzz).
set(SURF4_FUZZ_SECONDS 20 CACHE STRING "How long the parser_fuzz test fuzzes, in seconds")
option(SURF4_FUZZ_CHECK_INTERVALS
       "parser_fuzz also checks that interval enclosures contain the point values" ON)

find_program(SURF4_CLANGXX NAMES clang++ clang++-14 clang++-15 clang++-16)
set(fuzz_runtime "")
if(SURF4_CLANGXX)
  execute_process(COMMAND ${SURF4_CLANGXX} -print-file-name=libclang_rt.fuzzer-x86_64.a
                  OUTPUT_VARIABLE fuzz_runtime OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(NOT SURF4_CLANGXX OR NOT IS_ABSOLUTE "${fuzz_runtime}" OR NOT EXISTS "${fuzz_runtime}")
  add_test(NAME parser_fuzz COMMAND ${CMAKE_COMMAND} -E echo
           "parser_fuzz: SKIPPED: needs clang++ with libFuzzer (Debian: clang libclang-rt-14-dev)")
  set_tests_properties(parser_fuzz PROPERTIES LABELS fuzz SKIP_REGULAR_EXPRESSION "SKIPPED")
  return()
endif()

# What compile_map needs, plus the evaluators the target runs on accepted maps; no TBB.
file(GLOB fuzz_expr_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/core/expr/*.cpp)
set(fuzz_sources
  ${CMAKE_CURRENT_SOURCE_DIR}/parser_fuzz.cpp
  ${fuzz_expr_sources}
  ${PROJECT_SOURCE_DIR}/core/eval/interval_ops.cpp
  ${PROJECT_SOURCE_DIR}/core/eval/interval_evaluator.cpp
  ${PROJECT_SOURCE_DIR}/core/eval/point_program.cpp
  ${PROJECT_SOURCE_DIR}/core/eval/point_evaluator.cpp
  ${PROJECT_SOURCE_DIR}/core/eval/gradient_evaluator.cpp)
set(fuzz_flags -std=c++20 -O1 -gline-tables-only -fno-omit-frame-pointer -ffp-contract=off
  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -I${PROJECT_SOURCE_DIR})
if(SURF4_FUZZ_CHECK_INTERVALS)
  list(APPEND fuzz_flags -DSURF4_FUZZ_CHECK_INTERVALS)
endif()

file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/obj ${CMAKE_CURRENT_BINARY_DIR}/bin)
set(fuzz_objects "")
foreach(src ${fuzz_sources})
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${src})
  string(REPLACE "/" "_" obj ${rel})
  set(obj ${CMAKE_CURRENT_BINARY_DIR}/obj/${obj}.o)
  add_custom_command(OUTPUT ${obj}
    COMMAND ${SURF4_CLANGXX} ${fuzz_flags} -MD -MF ${obj}.d -c ${src} -o ${obj}
    DEPENDS ${src} DEPFILE ${obj}.d
    COMMENT "Building (clang, libFuzzer) ${rel}" VERBATIM)
  list(APPEND fuzz_objects ${obj})
endforeach()
set(fuzz_binary ${CMAKE_CURRENT_BINARY_DIR}/bin/parser_fuzz)
add_custom_command(OUTPUT ${fuzz_binary}
  COMMAND ${SURF4_CLANGXX} ${fuzz_flags} ${fuzz_objects} -o ${fuzz_binary}
  DEPENDS ${fuzz_objects} COMMENT "Linking parser_fuzz" VERBATIM)
# Not part of ALL: the test below builds it (the first run pays for the clang build).
add_custom_target(parser_fuzz DEPENDS ${fuzz_binary})

add_test(NAME parser_fuzz_build
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target parser_fuzz)
set_tests_properties(parser_fuzz_build PROPERTIES LABELS fuzz FIXTURES_SETUP parser_fuzz_binary
                     TIMEOUT 600)

# New inputs go to the work corpus in the build tree; the seeds in fuzz/corpus are only read.
# A crash, leak, UB report or an input running over 10 s fails the test; libFuzzer prints
# the input and saves it under artifacts/.
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
add_test(NAME parser_fuzz
         COMMAND ${fuzz_binary} ${CMAKE_CURRENT_BINARY_DIR}/corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus
                 -dict=${CMAKE_CURRENT_SOURCE_DIR}/parser.dict -max_total_time=${SURF4_FUZZ_SECONDS}
                 -timeout=10 -rss_limit_mb=2048 -max_len=1024 -print_final_stats=1
                 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/)
set_tests_properties(parser_fuzz PROPERTIES LABELS fuzz FIXTURES_REQUIRED parser_fuzz_binary
  TIMEOUT 120 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
