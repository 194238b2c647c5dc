// Subcommands of the `ubsrl` command-line tool. Each returns the process exit code:
// 0 done, 2 bad input (one error line on stderr), 1 a failure while running.
#ifndef UBSRL_SERVER_TOOL_COMMANDS_H_
#define UBSRL_SERVER_TOOL_COMMANDS_H_

#include <string>
#include <vector>

namespace ubsrl::tool {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

// `ubsrl scenarios [--json]`
int ScenariosCommand(const std::vector<std::string>& args);
// `ubsrl sim --scenario NAME [--robots I] [--seed S] [--episodes N]
//            [--policy random|scripted|zero] [--render FILE] [--json]`
int SimCommand(const std::vector<std::string>& args);

// `ubsrl eval --run DIR [--episodes N] [--seed S] [--render FILE] [--json]`: deterministic
// episodes of a trained run's checkpointed policy.
int EvalCommand(const std::vector<std::string>& args);

// Prints "ubsrl: <message>" on stderr.
void PrintError(const std::string& message);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_COMMANDS_H_
