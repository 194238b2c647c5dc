# The one log of every binary: spdlog to stderr, gRPC's log routed into it.
ubsrl_library(ubsrl_log SOURCES log.cc DEPS spdlog::spdlog gRPC::grpc absl::str_format)
