# ubsrl_library(name SOURCES ... DEPS ...): a static library of our own code, warnings on.
function(ubsrl_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ubsrl_warnings)
endfunction()

# ubsrl_binary(name SOURCES ... DEPS ...): an executable in build/bin.
function(ubsrl_binary name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} ubsrl_warnings)
endfunction()

# ubsrl_benchmark(name SOURCES ... DEPS ...): a Google Benchmark binary in build/bin, with
# the shared main (common/bench/benchmark_main.cc: malloc tuning, then the benchmarks).
function(ubsrl_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  ubsrl_binary(${name} SOURCES ${ARG_SOURCES} ${PROJECT_SOURCE_DIR}/common/bench/benchmark_main.cc
               DEPS ${ARG_DEPS} ubsrl_common benchmark::benchmark)
endfunction()

# ubsrl_test(name SOURCES ... DEPS ...): one Catch2 binary, each TEST_CASE a ctest entry.
# Tests run from the build tree with UBSRL_BIN pointing at build/bin. `--warn NoTests` fails an
# entry whose name matches no test case (a name with ';' is cut there by CMake's lists, and the
# entry would otherwise pass without running anything).
function(ubsrl_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} Catch2::Catch2WithMain ubsrl_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  catch_discover_tests(${name} EXTRA_ARGS --warn NoTests
                       PROPERTIES ENVIRONMENT "UBSRL_BIN=${CMAKE_BINARY_DIR}/bin")
endfunction()
