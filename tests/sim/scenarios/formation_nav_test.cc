#include <catch2/catch.hpp>

#include <string>

#include "common/rng.h"
#include "sim/registry.h"

namespace ubsrl::sim {

TEST_CASE("eval", "[eval]") {
  for (int robots : {2, 3, 5, 8}) {
    for (int policy = 0; policy < 2; ++policy) {
      auto s = MakeScenario("formation_nav", {robots});
      REQUIRE(s.ok());
      auto& sc = **s;
      std::vector<float> a(2 * robots);
      Rng rng(7);
      double ret = 0, cost = 0, steps = 0, cs = 0, ch = 0, cf = 0, vmax = 0;
      int succ = 0, risk = 0;
      const int n = 50;
      for (int seed = 0; seed < n; ++seed) {
        sc.Reset(seed);
        double ecost = 0;
        while (!sc.done()) {
          if (policy == 0) sc.ScriptedActions(a);
          else for (auto& x : a) x = static_cast<float>(rng.Uniform(-1, 1));
          sc.Step(a);
          for (int i = 0; i < robots; ++i) {
            ret += sc.rewards()[i]; cost += sc.costs()[i]; ecost += sc.costs()[i];
            auto pi = sc.robot_pose(i);
            if (pi.velocity.Norm() > 1.0) { cs++; }
            vmax = std::max(vmax, pi.velocity.Norm());
            if (sc.observations()[i * 49 + 48] > 0.3) cf++;
          }
        }
        steps += sc.steps();
        succ += sc.outcome() == Outcome::kSuccess;
        risk += sc.outcome() == Outcome::kRisk;
        if (policy == 0 && (sc.outcome() != Outcome::kSuccess || ecost > 0)) {
          WARN("seed " << seed << " " << OutcomeName(sc.outcome()) << " steps " << sc.steps() << " cost " << ecost);
        }
      }
      ch = cost - cs - cf;
      WARN("I=" << robots << (policy ? " random" : " scripted") << " ret/robot " << ret / n / robots
                << " cost/robot " << cost / n / robots << " success " << succ << "/" << n
                << " risk " << risk << " steps " << steps / n << " speed " << cs / n / robots << " form " << cf / n / robots << " other " << ch / n / robots << " vmax " << vmax);
    }
  }
}

}  // namespace ubsrl::sim
