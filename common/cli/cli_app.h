// The command-line front shared by the project's binaries (`ubsrl`, and the learner and actor
// processes): CLI11 subcommands, each with only its own flags, and one way of ending a parse.
//
// Contract of ParseAndRun (the house format, README "The command-line tool"):
//   --help / CMD --help   the usage of the program or of that command, with every flag and
//                         its default, on stdout; exit 0
//   --version             VersionText() on stdout; exit 0
//   a parse error         (unknown flag or command, missing or malformed value, a value out
//                         of its range, a missing required flag): one line
//                         "<program>: [CMD: ]<what>" on stderr; exit 2
//   otherwise             the selected command's callback runs; the exit code it stored.
#ifndef UBSRL_COMMON_CLI_CLI_APP_H_
#define UBSRL_COMMON_CLI_CLI_APP_H_

#include <CLI/CLI.hpp>
#include <string>
#include <string_view>

namespace ubsrl::cli {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

// "<program> <version> (<build type> build, <native|x86-64-v3> code, sanitizer <name>)",
// from the values CMake configured this build with.
std::string VersionText(std::string_view program);

// A CLI::App for `program` with --version and help that shows every default.
// `require_command`: the program needs one of its subcommands.
void ConfigureApp(CLI::App& app, std::string_view program, bool require_command);

// Parses argv and runs the chosen command (see the contract above). `exit_code` is the
// variable the command callbacks store their exit code in; it is read after they ran.
int ParseAndRun(CLI::App& app, int argc, char** argv, const int& exit_code);

// Prints "<program>: <message>" as one line on stderr (newlines in `message` become spaces).
void PrintError(std::string_view program, std::string_view message);

}  // namespace ubsrl::cli

#endif  // UBSRL_COMMON_CLI_CLI_APP_H_
