ubsrl_library(ubsrl_replay
  SOURCES sum_tree.cc replay_config.cc beta_schedule.cc prioritized_replay.cc
          replay_checkpoint.cc
  DEPS ubsrl_io ubsrl_common)

if(UBSRL_BUILD_BENCHMARKS)
  ubsrl_benchmark(ubsrl-bench-replay SOURCES bench/bench_replay.cc bench/bench_sum_tree.cc
                  DEPS ubsrl_replay)
endif()
