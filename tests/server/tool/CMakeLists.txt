# The ubsrl tool through its built binary.
ubsrl_test(tool_cli_test SOURCES cli_test.cc DEPS absl::strings)
add_dependencies(tool_cli_test ubsrl)
