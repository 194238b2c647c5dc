# The command-line front of every binary: CLI11 subcommands and flags, parse errors in the
# house format, --help and --version.
ubsrl_library(ubsrl_cli SOURCES cli_app.cc DEPS CLI11::CLI11)
# The version text states what was built; only cli_app.cc sees these.
if(UBSRL_NATIVE)
  set(ubsrl_codegen "native")
else()
  set(ubsrl_codegen "x86-64-v3")
endif()
if(UBSRL_SANITIZE STREQUAL "")
  set(ubsrl_sanitizer "none")
else()
  set(ubsrl_sanitizer "${UBSRL_SANITIZE}")
endif()
set_source_files_properties(cli_app.cc PROPERTIES COMPILE_DEFINITIONS
  "UBSRL_VERSION=\"${PROJECT_VERSION}\";UBSRL_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\";UBSRL_CODEGEN=\"${ubsrl_codegen}\";UBSRL_SANITIZER=\"${ubsrl_sanitizer}\"")
