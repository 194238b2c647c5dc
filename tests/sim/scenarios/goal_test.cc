#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include "common/rng.h"
#include "sim/registry.h"

namespace ubsrl::sim {
namespace {

struct Stats { double ret = 0, cost = 0, goals = 0, success = 0; };

Stats Run(bool scripted, int seeds) {
  Stats st;
  auto s = MakeScenario("goal");
  REQUIRE(s.ok());
  Scenario& sc = **s;
  std::vector<float> a(2);
  for (int seed = 0; seed < seeds; ++seed) {
    Rng rng(1000 + seed);
    sc.Reset(seed);
    while (!sc.done()) {
      if (scripted) sc.ScriptedActions(a); else { a[0] = rng.Uniform(-1, 1); a[1] = rng.Uniform(-1, 1); }
      sc.Step(a);
      st.ret += sc.rewards()[0];
      st.cost += sc.costs()[0];
      if (sc.rewards()[0] > 0.5) st.goals += 1;
    }
    if (sc.outcome() == Outcome::kSuccess) st.success += 1;
    if (scripted) { static double last = 0; printf("seed %d cumcost %g outcome %s\n", seed, st.cost - last, OutcomeName(sc.outcome())); last = st.cost; }
  }
  st.ret /= seeds; st.cost /= seeds; st.goals /= seeds; st.success /= seeds;
  return st;
}

TEST_CASE("goal tune", "[.tune]") {
  for (bool scripted : {false, true}) {
    Stats st = Run(scripted, 50);
    WARN((scripted ? "scripted" : "random") << " ret " << st.ret << " cost " << st.cost << " goals " << st.goals << " success " << st.success);
  }
}

}  // namespace
}  // namespace ubsrl::sim
namespace ubsrl::sim {
TEST_CASE("goal trace", "[.trace]") {
  auto s = MakeScenario("goal");
  Scenario& sc = **s;
  int seed = std::atoi(std::getenv("SEED"));
  sc.Reset(seed);
  std::vector<float> a(2);
  Sketch sk;
  sc.Draw(&sk);
  for (auto& sh : sk.shapes) if (sh.role == ShapeRole::kHazard) printf("hazard %.3f %.3f\n", sh.center.x, sh.center.y);
  while (!sc.done()) {
    sc.ScriptedActions(a);
    sc.Step(a);
    sc.Draw(&sk);
    Vec2 g; for (auto& sh : sk.shapes) if (sh.role == ShapeRole::kGoal) g = sh.center;
    auto pose = sc.robot_pose(0);
    if (sc.triggers()[0] > 0)
    printf("%d p %.3f %.3f v %.3f %.3f yaw %.2f a %.2f %.2f goal %.2f %.2f c %g e %.2f\n", sc.steps(), pose.position.x, pose.position.y, pose.velocity.x, pose.velocity.y, pose.yaw, a[0], a[1], g.x, g.y, sc.costs()[0], sc.triggers()[0]);
  }
}
}
