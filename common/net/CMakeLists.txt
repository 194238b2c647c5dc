# TLS and the shared token for the gRPC endpoints: flags, credentials, the server's check.
ubsrl_library(ubsrl_net SOURCES security.cc token.cc
  DEPS ubsrl_cli ubsrl_io gRPC::grpc++ absl::status absl::statusor absl::strings absl::str_format)
