#include "common/cli/cli_app.h"

#include <cstdio>
#include <string>
#include <vector>

#ifndef UBSRL_VERSION
#error "cli_app.cc is compiled with the version definitions of common/cli/CMakeLists.txt"
#endif

namespace ubsrl::cli {
namespace {

// The names of `app`'s subcommands, comma-separated.
std::string CommandNames(const CLI::App& app) {
  std::string names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (!names.empty()) names += ", ";
    names += sub->get_name();
  }
  return names;
}

bool HasCommand(const CLI::App& app, const std::string& name) {
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == name) return true;
  }
  return false;
}

// The innermost subcommand the parse had selected when it stopped, or `app` itself.
const CLI::App* Selected(const CLI::App& app) {
  const CLI::App* at = &app;
  while (true) {
    const std::vector<CLI::App*> chosen = at->get_subcommands();
    if (chosen.empty()) return at;
    at = chosen.front();
  }
}

}  // namespace

std::string VersionText(std::string_view program) {
  return std::string(program) + " " UBSRL_VERSION " (" UBSRL_BUILD_TYPE " build, " UBSRL_CODEGEN
                                " code, sanitizer " UBSRL_SANITIZER ")";
}

void ConfigureApp(CLI::App& app, std::string_view program, bool require_command) {
  app.name(std::string(program));
  app.set_version_flag("--version", VersionText(program));
  app.option_defaults()->always_capture_default();
  if (require_command) app.require_subcommand(1);
}

void PrintError(std::string_view program, std::string_view message) {
  std::string line(message);
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!line.empty() && line.back() == ' ') line.pop_back();
  std::fprintf(stderr, "%.*s: %s\n", static_cast<int>(program.size()), program.data(),
               line.c_str());
}

int ParseAndRun(CLI::App& app, int argc, char** argv, const int& exit_code) {
  const std::string program = app.get_name();
  // A first word that is neither a flag nor a command would otherwise be reported as a
  // missing command.
  if (app.get_require_subcommand_min() > 0) {
    const std::string names = CommandNames(app);
    if (argc < 2) {
      PrintError(program, "a command is required: " + names + " (see '" + program + " --help')");
      return kExitUsage;
    }
    const std::string first = argv[1];
    const bool program_flag =
        first == "-h" || first == "--help" || first == "--help-all" || first == "--version";
    if (!first.empty() && first[0] == '-' && !program_flag) {
      PrintError(program, "unknown flag '" + first + "' before the command; the commands are " +
                              names + " (see '" + program + " --help')");
      return kExitUsage;
    }
    if (!first.empty() && first[0] != '-' && !HasCommand(app, first)) {
      PrintError(program, "unknown command '" + first + "'; the commands are " + names + " (see '" +
                              program + " --help')");
      return kExitUsage;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return kExitOk;
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(app.help("", CLI::AppFormatMode::All).c_str(), stdout);
    return kExitOk;
  } catch (const CLI::CallForVersion& e) {
    std::printf("%s\n", e.what());
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    const CLI::App* at = Selected(app);
    std::string where = program;
    if (at != &app) where += " " + at->get_name();
    std::string message = e.what();
    if (at != &app) message = at->get_name() + ": " + message;
    PrintError(program, message + " (see '" + where + " --help')");
    return kExitUsage;
  }
  return exit_code;
}

}  // namespace ubsrl::cli
