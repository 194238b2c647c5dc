ubsrl_library(ubsrl_common
  SOURCES child_process.cc malloc_tuning.cc process_setup.cc stop_signal.cc worker_thread.cc
  DEPS absl::status absl::statusor absl::str_format absl::strings absl::synchronization
       Threads::Threads)

add_subdirectory(concurrency)
add_subdirectory(io)

add_subdirectory(cli)
add_subdirectory(net)
add_subdirectory(log)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/nn/CMakeLists.txt AND NOT "common/nn" IN_LIST UBSRL_SKIP_DIRS)
  add_subdirectory(nn)
endif()

if(TARGET ubsrl_nn)
  add_subdirectory(policy)
  add_subdirectory(algo)
endif()
