// `ubsrl train --local [--scenario NAME] [--algo A] [--steps N] [--seed S] [--robots I]
//                      --out DIR [--config FILE.pbtxt] [--resume]`
// The run's config is the --config file (else, with --resume, the checkpoint's; else the
// TrainConfig defaults) with the flags given on the command line applied on top. Exit codes
// as in commands.h: 2 for bad flags, a bad config or an unusable --out, 1 for a failure
// while training. A stop by SIGINT/SIGTERM writes the checkpoint and exits 0.
#ifndef UBSRL_SERVER_TOOL_TRAIN_COMMAND_H_
#define UBSRL_SERVER_TOOL_TRAIN_COMMAND_H_

#include <string>
#include <vector>

namespace ubsrl::tool {

int TrainCommand(const std::vector<std::string>& args);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_TRAIN_COMMAND_H_
