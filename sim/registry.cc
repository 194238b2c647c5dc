#include "sim/registry.h"

#include <algorithm>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace ubsrl::sim {

#define UBSRL_SCENARIO(name)                                                      \
  namespace scenarios::name {                                                     \
  absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options); \
  }
#include "scenario_list.inc"
#undef UBSRL_SCENARIO

namespace {

using Factory = absl::StatusOr<std::unique_ptr<Scenario>> (*)(const ScenarioOptions&);
struct Entry {
  const char* name;
  Factory make;
};

constexpr const char* kOrder[] = {"circle",           "goal",        "button",
                                  "formation_circle", "coop_search", "formation_nav",
                                  "crowd_search",     "pursuit"};

const std::vector<Entry>& Entries() {
  static const std::vector<Entry> entries = [] {
    std::vector<Entry> e = {
#define UBSRL_SCENARIO(name) {#name, &scenarios::name::Make},
#include "scenario_list.inc"
#undef UBSRL_SCENARIO
    };
    auto rank = [](const char* n) {
      const auto* it = std::find_if(std::begin(kOrder), std::end(kOrder),
                                    [n](const char* o) { return std::string_view(o) == n; });
      return it - std::begin(kOrder);
    };
    std::stable_sort(e.begin(), e.end(),
                     [&](const Entry& a, const Entry& b) { return rank(a.name) < rank(b.name); });
    return e;
  }();
  return entries;
}

}  // namespace

const std::vector<std::string>& ScenarioNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Entry& e : Entries()) n.emplace_back(e.name);
    return n;
  }();
  return names;
}

absl::StatusOr<std::unique_ptr<Scenario>> MakeScenario(std::string_view name,
                                                       const ScenarioOptions& options) {
  for (const Entry& e : Entries()) {
    if (name == e.name) return e.make(options);
  }
  return absl::InvalidArgumentError(absl::StrFormat("unknown scenario '%s'; known: %s", name,
                                                    absl::StrJoin(ScenarioNames(), ", ")));
}

}  // namespace ubsrl::sim
