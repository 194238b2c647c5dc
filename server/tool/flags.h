// Flags of the `ubsrl` tool (Abseil flags), shared by the subcommands that take them.
#ifndef UBSRL_SERVER_TOOL_FLAGS_H_
#define UBSRL_SERVER_TOOL_FLAGS_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/flags/declare.h"

ABSL_DECLARE_FLAG(std::string, scenario);
ABSL_DECLARE_FLAG(int, robots);
ABSL_DECLARE_FLAG(uint64_t, seed);
ABSL_DECLARE_FLAG(int, episodes);
ABSL_DECLARE_FLAG(std::string, policy);
ABSL_DECLARE_FLAG(std::string, render);
ABSL_DECLARE_FLAG(bool, json);
// `ubsrl train`
ABSL_DECLARE_FLAG(bool, local);
ABSL_DECLARE_FLAG(std::string, algo);
ABSL_DECLARE_FLAG(int64_t, steps);
ABSL_DECLARE_FLAG(std::string, out);
ABSL_DECLARE_FLAG(std::string, config);
ABSL_DECLARE_FLAG(bool, resume);
ABSL_DECLARE_FLAG(std::string, run);
ABSL_DECLARE_FLAG(bool, best);
ABSL_DECLARE_FLAG(bool, critic);
ABSL_DECLARE_FLAG(std::string, trace);

namespace ubsrl::tool {

// Remembers which flags argv names (`--name`, `-name`, `--name=value`; up to a lone "--"), so
// that a flag given with its default value still overrides a config file. Call once in main()
// with the unparsed arguments.
void RecordGivenFlags(int argc, char** argv);
// Whether flag `name` was on the command line recorded by RecordGivenFlags().
bool FlagGiven(std::string_view name);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_FLAGS_H_
