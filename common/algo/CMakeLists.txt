ubsrl_library(ubsrl_algo
  SOURCES
    algorithms.cc
    evolution_tier.cc
    lagrangian.cc
    networks.cc
    recovery_tier.cc
    sac_tier.cc
    transition.cc
  DEPS ubsrl_nn ubsrl_proto absl::cleanup absl::status absl::statusor absl::str_format
       absl::strings)
target_sources(ubsrl_algo PRIVATE config_validation.cc)

if(UBSRL_BUILD_BENCHMARKS)
  ubsrl_binary(ubsrl-bench-learner SOURCES bench/bench_learner.cc
               DEPS ubsrl_algo absl::flags absl::flags_parse absl::flags_usage)
endif()
