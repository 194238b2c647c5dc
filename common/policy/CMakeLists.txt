# The acting-only policy (actors, local trainer, `ubsrl eval`): nothing of the learner.
ubsrl_library(ubsrl_policy
  SOURCES policy.cc
  DEPS ubsrl_nn ubsrl_proto ubsrl_common absl::status absl::statusor absl::str_format
       absl::strings)
