# The transition row layout (transition.h): what actors pack and the stores hold. A library
# of its own so the actor links it without the learner code of ubsrl_algo.
ubsrl_library(ubsrl_transition SOURCES transition.cc DEPS ubsrl_common Eigen3::Eigen)
# When the policy changes (update_schedule.h): the learning loop and a lockstep actor.
ubsrl_library(ubsrl_update_schedule SOURCES update_schedule.cc DEPS ubsrl_proto)

ubsrl_library(ubsrl_algo
  SOURCES
    algorithms.cc
    conjugate_gradient.cc
    cpo_step.cc
    cvpo_dual.cc
    cvpo_tier.cc
    evolution_tier.cc
    gae.cc
    lagrangian.cc
    networks.cc
    on_policy_tier.cc
    recovery_tier.cc
    sac_tier.cc
  DEPS ubsrl_nn ubsrl_policy ubsrl_transition ubsrl_update_schedule ubsrl_proto absl::cleanup absl::status
       absl::statusor absl::str_format absl::strings)
target_sources(ubsrl_algo PRIVATE config_validation.cc)

if(UBSRL_BUILD_BENCHMARKS)
  ubsrl_binary(ubsrl-bench-learner SOURCES bench/bench_learner.cc
               DEPS ubsrl_algo absl::flags absl::flags_parse absl::flags_usage)
endif()
