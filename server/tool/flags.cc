#include "server/tool/flags.h"

#include "absl/flags/flag.h"

ABSL_FLAG(std::string, scenario, "", "scenario name (see `ubsrl scenarios`)");
ABSL_FLAG(int, robots, 0, "robot count for multi-robot scenarios (0 = the scenario's default)");
ABSL_FLAG(uint64_t, seed, 1, "seed of the first episode; episode k uses seed + k");
ABSL_FLAG(int, episodes, 10, "number of episodes");
ABSL_FLAG(std::string, policy, "random", "random | scripted | zero");
ABSL_FLAG(std::string, render, "", "write an SVG picture of the episodes to this file");
ABSL_FLAG(bool, json, false, "print machine-readable JSON instead of text");
