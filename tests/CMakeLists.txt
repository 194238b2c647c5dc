# Counts heap allocations (operator new and malloc) in the test binaries that link it.
add_library(ubsrl_test_alloc_counter STATIC ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cc)
target_include_directories(ubsrl_test_alloc_counter PUBLIC ${PROJECT_SOURCE_DIR})
# Runs the project's binaries as processes (tests/support/cli_harness.h, header-only).
add_library(ubsrl_test_cli INTERFACE)
target_include_directories(ubsrl_test_cli INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(ubsrl_test_cli INTERFACE ubsrl_common)


add_subdirectory(sim)
foreach(dir common common/concurrency common/io common/net common/nn common/policy common/algo server/replay server/trainer server/tool server/learner actors clients)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT dir IN_LIST UBSRL_SKIP_DIRS)
    add_subdirectory(${dir})
  endif()
endforeach()
