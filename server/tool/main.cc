// `ubsrl`: the command-line tool. The first positional argument names the subcommand.
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "common/malloc_tuning.h"
#include "server/tool/commands.h"
#include "server/tool/flags.h"
#include "server/tool/train_command.h"

namespace {

constexpr const char* kUsage =
    "ubsrl <command> [flags]\n"
    "commands:\n"
    "  scenarios [--json]                      list the scenarios and their sizes\n"
    "  sim --scenario NAME [--robots I] [--seed S] [--episodes N]\n"
    "      [--policy random|scripted|zero] [--render FILE.svg] [--json]\n"
    "                                          run episodes with a hand-made policy\n"
    "  train --local --out DIR [--scenario NAME] [--algo ubsrl|simplified_ubsrl|td3|sac|\n"
    "      td3_lag|sac_lag] [--steps N] [--seed S] [--robots I] [--config FILE.pbtxt]\n"
    "      [--resume]                          train in one process (flags override the\n"
    "                                          config file; --resume continues DIR)\n"
    "  eval --run DIR [--episodes N] [--seed S] [--render FILE.svg] [--json] [--best]\n"
    "      [--critic] [--trace FILE.csv]       deterministic episodes of a trained policy\n"
    "                                          (--best: the run's best safe one, best.pb;\n"
    "                                          --trace: every robot-step as a CSV row)\n"
    "Run `ubsrl --help` for every flag.";

}  // namespace

int main(int argc, char** argv) {
  ubsrl::TuneMallocForThroughput();
  absl::SetProgramUsageMessage(kUsage);
  ubsrl::tool::RecordGivenFlags(argc, argv);
  std::vector<char*> positional = absl::ParseCommandLine(argc, argv);
  std::vector<std::string> args(positional.begin() + 1, positional.end());
  if (args.empty()) {
    std::fprintf(stderr, "%s\n", kUsage);
    return ubsrl::tool::kExitUsage;
  }
  const std::string command = args.front();
  args.erase(args.begin());
  if (command == "scenarios") return ubsrl::tool::ScenariosCommand(args);
  if (command == "sim") return ubsrl::tool::SimCommand(args);
  if (command == "train") return ubsrl::tool::TrainCommand(args);
  if (command == "eval") return ubsrl::tool::EvalCommand(args);
  ubsrl::tool::PrintError("unknown command '" + command + "'; known: scenarios, sim, train, eval");
  return ubsrl::tool::kExitUsage;
}
