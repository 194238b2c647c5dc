// Flags of the `ubsrl` tool (Abseil flags), shared by the subcommands that take them.
#ifndef UBSRL_SERVER_TOOL_FLAGS_H_
#define UBSRL_SERVER_TOOL_FLAGS_H_

#include <cstdint>
#include <string>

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

#endif  // UBSRL_SERVER_TOOL_FLAGS_H_
