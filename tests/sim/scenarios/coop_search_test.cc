#include <catch2/catch.hpp>
#include <sstream>

#include "sim/registry.h"
#include "sim/rollout.h"

namespace ubsrl::sim {

TEST_CASE("eval", "[eval]") {
  for (int robots : {2, 3, 5, 8}) {
    for (PolicyKind kind : {PolicyKind::kScripted, PolicyKind::kRandom}) {
      auto s = MakeScenario("coop_search", {robots});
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
          auto stt = (**s).state(); int c = 0;
          for (int t = 0; t < 6; ++t) c += stt[robots * 7 + 3 * t + 2] > 0.5f;
          riskseeds << "T" << seed << ":" << c << " ";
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
  for (auto [nr, seed] : {std::pair{2, 3}, {2, 8}}) {
  auto s = MakeScenario("coop_search", {nr});
  auto& sc = **s;
  sc.Reset(seed);
  Sketch sk; sc.Draw(&sk);
  std::ostringstream os;
  for (auto& sh : sk.shapes) if (sh.role != ShapeRole::kWall) os << ShapeRoleName(sh.role) << "(" << sh.center.x << "," << sh.center.y << ") ";
  std::vector<float> a(2 * nr);
  os << "\n";
  while (!sc.done()) {
    sc.ScriptedActions(a); sc.Step(a);
    if (sc.steps() % 50 == 0) { os << sc.steps() << ": "; for (int i = 0; i < nr; ++i) os << "(" << sc.robot_pose(i).position.x << "," << sc.robot_pose(i).position.y << ") "; os << "\n"; }
  }
  sc.Draw(&sk);
  for (auto& sh : sk.shapes) if (sh.role == ShapeRole::kTarget) os << "left (" << sh.center.x << "," << sh.center.y << ") ";
  WARN(os.str());
  }
}
}
