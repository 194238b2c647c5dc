// Every scenario by name. Scenarios register by existing: each file
// sim/scenarios/<name>.cc defines ubsrl::sim::scenarios::<name>::Make, and the build lists
// them (sim/CMakeLists.txt generates scenario_list.inc).
#ifndef UBSRL_SIM_REGISTRY_H_
#define UBSRL_SIM_REGISTRY_H_

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "sim/scenario.h"

namespace ubsrl::sim {

// Names in docs/design.md §5 order (single-robot ports first).
const std::vector<std::string>& ScenarioNames();

// The scenario, or InvalidArgument naming the unknown scenario / bad robot count.
absl::StatusOr<std::unique_ptr<Scenario>> MakeScenario(std::string_view name,
                                                       const ScenarioOptions& options = {});

}  // namespace ubsrl::sim

#endif  // UBSRL_SIM_REGISTRY_H_
