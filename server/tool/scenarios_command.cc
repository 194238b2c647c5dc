#include <cstdio>
#include <memory>
#include <string>

#include "absl/strings/str_format.h"
#include "google/protobuf/util/json_util.h"
#include "server/tool/commands.h"
#include "server/tool/scenario_info.h"
#include "sim/registry.h"

namespace ubsrl::tool {

void PrintError(const std::string& message) { cli::PrintError("ubsrl", message); }

namespace {

int RunScenarios(bool as_json) {
  proto::ScenarioList list;
  for (const std::string& name : sim::ScenarioNames()) {
    auto scenario = sim::MakeScenario(name);
    if (!scenario.ok()) {
      PrintError(std::string(scenario.status().message()));
      return kExitFailure;
    }
    *list.add_scenarios() = ToProto((*scenario)->spec());
  }
  if (as_json) {
    std::string json;
    google::protobuf::util::JsonPrintOptions options;
    options.add_whitespace = true;
    options.always_print_primitive_fields = true;
    (void)google::protobuf::util::MessageToJsonString(list, &json, options);
    std::printf("%s", json.c_str());
    return kExitOk;
  }
  std::printf("%-17s %6s %7s %9s %7s %6s  %s\n", "scenario", "robots", "obs/rbt", "state", "action",
              "steps", "summary");
  for (const proto::ScenarioInfo& s : list.scenarios()) {
    const std::string robots =
        s.min_robots() == s.max_robots()
            ? std::to_string(s.robots())
            : absl::StrFormat("%d (%d-%d)", s.robots(), s.min_robots(), s.max_robots());
    std::printf("%-17s %6s %7d %9d %7d %6d  %s\n", s.name().c_str(), robots.c_str(), s.obs_dim(),
                s.state_dim(), s.action_dim(), s.max_steps(), s.summary().c_str());
  }
  return kExitOk;
}

}  // namespace

void AddScenariosCommand(CLI::App& app, int* exit_code) {
  auto json = std::make_shared<bool>(false);
  CLI::App* c = app.add_subcommand("scenarios", "list the scenarios and their sizes");
  c->add_flag("--json", *json, "print the list as JSON");
  c->callback([json, exit_code] { *exit_code = RunScenarios(*json); });
}

}  // namespace ubsrl::tool
