#include <catch2/catch.hpp>
#include <sstream>

#include "sim/registry.h"
#include "sim/rollout.h"

namespace ubsrl::sim {

TEST_CASE("eval", "[eval]") {
  for (int robots : {2, 3, 5, 8}) {
    for (PolicyKind kind : {PolicyKind::kScripted, PolicyKind::kRandom}) {
      auto s = MakeScenario("crowd_search", {robots});
      REQUIRE(s.ok());
      HandPolicy pol(kind);
      std::vector<float> a;
      double ret = 0, cost = 0, steps = 0;
      int succ = 0, risk = 0;
      const int n = 50;
      std::ostringstream riskseeds;
      for (int seed = 0; seed < n; ++seed) {
        EpisodeStats st = RunEpisode(**s, pol, seed, a);
        ret += st.episode_return; cost += st.episode_cost; steps += st.steps;
        succ += st.outcome == Outcome::kSuccess;
        if (st.outcome == Outcome::kRisk) { ++risk; riskseeds << seed << " "; }
        if (st.outcome == Outcome::kTimeout && kind == PolicyKind::kScripted) {
          auto stt = (**s).state();
          riskseeds << "T" << seed << ":";
          for (int i = 0; i < robots; ++i) {
            Vec2 g{stt[robots * 7 + 2 * i] * 3.0, stt[robots * 7 + 2 * i + 1] * 3.0};
            if ((**s).observations()[i * 35 + 34] < 0.5f) riskseeds << static_cast<int>(10 * Distance(g, (**s).robot_pose(i).position)) << ",";
          }
          riskseeds << " ";
        }
      }
      WARN("I=" << robots << (kind == PolicyKind::kScripted ? " scripted" : " random")
                << " ret " << ret / n << " cost " << cost / n << " success " << succ << "/" << n
                << " risk " << risk << " steps " << steps / n << " riskseeds " << riskseeds.str());
    }
  }
}

}  // namespace ubsrl::sim

namespace ubsrl::sim {
TEST_CASE("diag", "[diag]") {
  for (auto [nr, seed] : {std::pair{3, 38}, {3, 6}}) {
  auto s = MakeScenario("crowd_search", {nr});
  auto& sc = **s;
  sc.Reset(seed);
  Sketch sk; sc.Draw(&sk);
  std::ostringstream os;
  os.precision(2); os << std::fixed;
  for (auto& sh : sk.shapes) if (sh.role != ShapeRole::kWall && sh.role != ShapeRole::kPedestrian) os << ShapeRoleName(sh.role) << "(" << sh.center.x << "," << sh.center.y << ") ";
  std::vector<float> a(2 * nr);
  os << "\n";
  while (!sc.done()) {
    sc.ScriptedActions(a); sc.Step(a);
    if (sc.steps() % 20 == 0 || sc.done()) {
      os << sc.steps() << ": ";
      for (int i = 0; i < nr; ++i) os << "(" << sc.robot_pose(i).position.x << "," << sc.robot_pose(i).position.y << " v" << sc.robot_pose(i).velocity.Norm() << " d" << sc.observations()[i * 35 + 34] << ") ";
      sc.Draw(&sk);
      for (auto& sh : sk.shapes) if (sh.role == ShapeRole::kPedestrian) os << "P(" << sh.center.x << "," << sh.center.y << ") ";
      os << "\n";
    }
  }
  os << OutcomeName(sc.outcome());
  WARN(os.str());
  }
}
}
