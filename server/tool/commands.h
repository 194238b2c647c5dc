// Subcommands of the `ubsrl` command-line tool. Each Add*Command registers one CLI11
// subcommand on the tool's app with only its own flags; when the parse selects it, its
// callback runs the command and stores the exit code in `*exit_code`:
//   0 done, 1 a failure while running, 2 bad input (one "ubsrl: ..." line on stderr),
//   3 (`train`, `compare`) stopped early by SIGINT/SIGTERM after writing its checkpoint.
#ifndef UBSRL_SERVER_TOOL_COMMANDS_H_
#define UBSRL_SERVER_TOOL_COMMANDS_H_

#include <CLI/CLI.hpp>
#include <string>

#include "common/cli/cli_app.h"

namespace ubsrl::tool {

using cli::kExitFailure;
using cli::kExitOk;
using cli::kExitUsage;
constexpr int kExitStopped = 3;

// `ubsrl scenarios [--json]`
void AddScenariosCommand(CLI::App& app, int* exit_code);
// `ubsrl sim --scenario NAME [--robots I] [--seed S] [--episodes N]
//            [--policy random|scripted|zero] [--render FILE.svg] [--json]`
void AddSimCommand(CLI::App& app, int* exit_code);
// `ubsrl train --local --out DIR [--config FILE.pbtxt] [--scenario NAME] [--algo A]
//              [--steps N] [--seed S] [--robots I] [--resume]` (train_command.cc)
void AddTrainCommand(CLI::App& app, int* exit_code);
// `ubsrl eval --run DIR [--episodes N] [--seed S] [--best] [--render FILE.svg] [--json]
//             [--critic] [--trace FILE.csv]`: deterministic episodes of a trained policy.
void AddEvalCommand(CLI::App& app, int* exit_code);
// `ubsrl status [--learner ADDR] [--json] [--watch] [--interval S] [--timeout S]`
void AddStatusCommand(CLI::App& app, int* exit_code);
// `ubsrl plot --run DIR [--run DIR ...] [--out FILE.svg] [--title T]`: learning curves of
// training runs as an SVG (plot_command.cc, curve_plot.h).
void AddPlotCommand(CLI::App& app, int* exit_code);
// `ubsrl compare --scenarios A,B --algos X,Y [--seeds K] [--steps N] [--budget ALGO=N ...]
//                [--config-dir DIR] [--out DIR] [--eval-episodes E] [--eval-seed S] [--dry-run]`:
// trains every scenario x algorithm x seed, evaluates on held-out episodes and writes the
// comparison tables; resumable, 3 when stopped by SIGINT/SIGTERM (compare_command.cc).
void AddCompareCommand(CLI::App& app, int* exit_code);

// Prints "ubsrl: <message>" as one line on stderr.
void PrintError(const std::string& message);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_COMMANDS_H_
