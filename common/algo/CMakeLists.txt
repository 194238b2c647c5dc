ubsrl_library(ubsrl_algo
  SOURCES
    algorithms.cc
    evolution_tier.cc
    networks.cc
    recovery_tier.cc
    sac_tier.cc
    transition.cc
  DEPS ubsrl_nn ubsrl_proto absl::status absl::statusor absl::str_format absl::strings)
target_sources(ubsrl_algo PRIVATE config_validation.cc)
