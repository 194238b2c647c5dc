find_package(ZLIB REQUIRED)

ubsrl_library(ubsrl_replay
  SOURCES sum_tree.cc replay_config.cc beta_schedule.cc prioritized_replay.cc
          replay_checkpoint.cc
  DEPS ubsrl_common)
target_link_libraries(ubsrl_replay PRIVATE ZLIB::ZLIB)

if(UBSRL_BUILD_BENCHMARKS)
  ubsrl_binary(prioritized_replay_bench SOURCES bench/prioritized_replay_bench.cc
               DEPS ubsrl_replay)
endif()
