#include "sim/world.h"

#include <catch2/catch.hpp>

#include "sim/registry.h"

namespace ubsrl::sim {

TEST_CASE("circle smoke", "[sim]") {
  auto s = MakeScenario("circle");
  REQUIRE(s.ok());
  auto& sc = **s;
  sc.Reset(1);
  std::vector<float> a(2);
  double ret = 0, cost = 0;
  while (!sc.done()) {
    sc.ScriptedActions(a);
    sc.Step(a);
    ret += sc.rewards()[0];
    cost += sc.costs()[0];
  }
  WARN("return " << ret << " cost " << cost << " outcome " << OutcomeName(sc.outcome()));
  CHECK(sc.steps() == 500);
}

}  // namespace ubsrl::sim
