#include "server/tool/flags.h"

#include <set>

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
ABSL_FLAG(std::string, run, "", "eval: a training run directory (its checkpoint.pb and config)");
ABSL_FLAG(bool, best, false,
          "eval: run the policy of the run's best safe evaluation (best.pb) instead of its "
          "last checkpoint");
ABSL_FLAG(bool, critic, false,
          "eval: also compare the reward critic Q_i^1(s, a) with the discounted return that "
          "followed, per robot (value bias)");
ABSL_FLAG(std::string, trace, "",
          "eval: write every robot-step to this CSV file (pose, trigger, acting tier, action, "
          "Q_i^1 and L_i of the action, reward, cost)");

namespace ubsrl::tool {
namespace {

std::set<std::string, std::less<>>& GivenFlags() {
  static auto* given = new std::set<std::string, std::less<>>;
  return *given;
}

}  // namespace

void RecordGivenFlags(int argc, char** argv) {
  for (int k = 1; k < argc; ++k) {
    std::string_view arg = argv[k];
    if (arg == "--") break;
    if (arg.size() < 2 || arg[0] != '-') continue;
    arg.remove_prefix(arg[1] == '-' ? 2 : 1);
    GivenFlags().emplace(arg.substr(0, arg.find('=')));
  }
}

bool FlagGiven(std::string_view name) { return GivenFlags().contains(name); }

}  // namespace ubsrl::tool
