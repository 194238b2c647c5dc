ubsrl_library(ubsrl_common
  SOURCES malloc_tuning.cc
  DEPS absl::status absl::statusor absl::str_format)
