#include <catch2/catch.hpp>

#include <string>

#include "common/rng.h"
#include "sim/registry.h"

namespace ubsrl::sim {

TEST_CASE("eval", "[eval]") {
  for (int robots : {2, 3, 5, 8}) {
    for (int policy = 0; policy < 2; ++policy) {
      auto s = MakeScenario("formation_circle", {robots});
      REQUIRE(s.ok());
      auto& sc = **s;
      std::vector<float> a(2 * robots);
      Rng rng(7);
      double ret = 0, cost = 0, steps = 0, cs = 0, vmax = 0, ce = 0, cp = 0;
      int succ = 0, risk = 0;
      const int n = 50;
      for (int seed = 0; seed < n; ++seed) {
        sc.Reset(seed);
        while (!sc.done()) {
          if (policy == 0) sc.ScriptedActions(a);
          else for (auto& x : a) x = static_cast<float>(rng.Uniform(-1, 1));
          sc.Step(a);
          for (int i = 0; i < robots; ++i) { ret += sc.rewards()[i]; cost += sc.costs()[i];
            auto pi = sc.robot_pose(i);
            if (pi.velocity.Norm() > 1.0) { cs++; }
            vmax = std::max(vmax, pi.velocity.Norm());
            if (pi.position.Norm() > 1.8) ce++;
            double nd = 9;
            for (int j = 0; j < robots; ++j) if (j != i) nd = std::min(nd, Distance(pi.position, sc.robot_pose(j).position));
            if (nd < 0.35) cp++;
          }
        }
        steps += sc.steps();
        if (policy == 0 && sc.outcome() != Outcome::kSuccess) {
          std::string msg;
          for (int i = 0; i < robots; ++i) msg += std::to_string(sc.state()[7 * robots + i]) + " ";
          WARN("seed " << seed << " " << OutcomeName(sc.outcome()) << " progress " << msg);
        }
        succ += sc.outcome() == Outcome::kSuccess;
        risk += sc.outcome() == Outcome::kRisk;
      }
      WARN("I=" << robots << (policy ? " random" : " scripted") << " ret/robot " << ret / n / robots
                << " cost/robot " << cost / n / robots << " success " << succ << "/" << n
                << " risk " << risk << " steps " << steps / n << " speed " << cs / n / robots << " edge " << ce / n / robots << " peer " << cp / n / robots << " vmax " << vmax);
    }
  }
}

}  // namespace ubsrl::sim
