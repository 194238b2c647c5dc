#include "server/tool/flags.h"

#include "absl/flags/flag.h"

ABSL_FLAG(std::string, scenario, "", "scenario name (see `ubsrl scenarios`)");
ABSL_FLAG(int, robots, 0, "robot count for multi-robot scenarios (0 = the scenario's default)");
ABSL_FLAG(uint64_t, seed, 1,
          "sim: seed of the first episode (episode k uses seed + k); train: the run's seed, "
          "from which every random stream derives");
ABSL_FLAG(int, episodes, 10, "number of episodes");
ABSL_FLAG(std::string, policy, "random", "random | scripted | zero");
ABSL_FLAG(std::string, render, "", "write an SVG picture of the episodes to this file");
ABSL_FLAG(bool, json, false, "print machine-readable JSON instead of text");

ABSL_FLAG(bool, local, false, "train: learn in this process (the only mode for now)");
ABSL_FLAG(std::string, algo, "", "train: ubsrl | simplified_ubsrl | td3 | sac | td3_lag | sac_lag");
ABSL_FLAG(int64_t, steps, 0, "train: env steps of the whole run (joint transitions)");
ABSL_FLAG(std::string, out, "", "train: output directory (config, CSV logs, checkpoint)");
ABSL_FLAG(std::string, config, "", "train: experiment config in protobuf text format");
ABSL_FLAG(bool, resume, false, "train: continue the run checkpointed in --out");
