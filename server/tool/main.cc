// `ubsrl`: the command-line tool. Each subcommand takes only its own flags (commands.h);
// `ubsrl --help`, `ubsrl CMD --help` and `ubsrl --version` print to stdout and exit 0.
#include "common/cli/cli_app.h"
#include "common/log/log.h"
#include "common/process_setup.h"
#include "server/tool/commands.h"

int main(int argc, char** argv) {
  ubsrl::SetUpProcess();
  ubsrl::log::Init("ubsrl");  // gRPC's own lines (e.g. a failed TLS handshake) in the log format
  CLI::App app(
      "Train and evaluate UBSRL (Sun et al., Sci. Rep. 2025) and its baselines on the ODE "
      "scenarios.");
  ubsrl::cli::ConfigureApp(app, "ubsrl", /*require_command=*/true);
  int exit_code = ubsrl::tool::kExitOk;
  ubsrl::tool::AddScenariosCommand(app, &exit_code);
  ubsrl::tool::AddSimCommand(app, &exit_code);
  ubsrl::tool::AddTrainCommand(app, &exit_code);
  ubsrl::tool::AddEvalCommand(app, &exit_code);
  ubsrl::tool::AddStatusCommand(app, &exit_code);
  ubsrl::tool::AddPlotCommand(app, &exit_code);
  ubsrl::tool::AddCompareCommand(app, &exit_code);
  return ubsrl::cli::ParseAndRun(app, argc, argv, exit_code);
}
