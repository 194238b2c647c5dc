#include <cstdio>
#include <string>

#include "absl/flags/flag.h"
#include "absl/strings/str_format.h"
#include "google/protobuf/util/json_util.h"
#include "server/tool/commands.h"
#include "server/tool/flags.h"
#include "server/tool/scenario_info.h"
#include "sim/registry.h"

namespace ubsrl::tool {

void PrintError(const std::string& message) {
  std::fprintf(stderr, "ubsrl: %s\n", message.c_str());
}

int ScenariosCommand(const std::vector<std::string>& args) {
  if (!args.empty()) {
    PrintError("'scenarios' takes no arguments; got '" + args.front() + "'");
    return kExitUsage;
  }
  proto::ScenarioList list;
  for (const std::string& name : sim::ScenarioNames()) {
    auto scenario = sim::MakeScenario(name);
    if (!scenario.ok()) {
      PrintError(std::string(scenario.status().message()));
      return kExitFailure;
    }
    *list.add_scenarios() = ToProto((*scenario)->spec());
  }
  if (absl::GetFlag(FLAGS_json)) {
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

}  // namespace ubsrl::tool
