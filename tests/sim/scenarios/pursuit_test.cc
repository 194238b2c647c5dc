#include <catch2/catch.hpp>

#include <cstdio>
#include <vector>

#include "common/rng.h"
#include "sim/registry.h"

namespace ubsrl::sim {
namespace {

struct Stats {
  double ret = 0, cost = 0, success = 0, risk = 0, steps = 0;
};

Stats Run(int robots, bool scripted, int seeds) {
  Stats st;
  auto made = MakeScenario("pursuit", {robots});
  REQUIRE(made.ok());
  Scenario& sc = **made;
  std::vector<float> a(2 * robots);
  for (int seed = 0; seed < seeds; ++seed) {
    sc.Reset(1000 + seed);
    Rng rng(seed);
    while (!sc.done()) {
      if (scripted) {
        sc.ScriptedActions(a);
      } else {
        for (float& x : a) x = static_cast<float>(rng.Uniform(-1, 1));
      }
      sc.Step(a);
      for (int i = 0; i < robots; ++i) {
        st.ret += sc.rewards()[i];
        st.cost += sc.costs()[i];
      }
    }
    st.success += sc.outcome() == Outcome::kSuccess;
    st.risk += sc.outcome() == Outcome::kRisk;
    st.steps += sc.steps();
  }
  st.ret /= seeds; st.cost /= seeds; st.success /= seeds; st.risk /= seeds; st.steps /= seeds;
  return st;
}

TEST_CASE("pursuit calibration", "[calib]") {
  for (int robots : {2, 3, 4, 6}) {
    for (bool scripted : {true, false}) {
      Stats s = Run(robots, scripted, 100);
      std::printf("I=%d %s ret %.2f cost %.2f succ %.2f risk %.2f steps %.0f\n", robots,
                  scripted ? "scripted" : "random", s.ret, s.cost, s.success, s.risk, s.steps);
    }
  }
}

}  // namespace
}  // namespace ubsrl::sim
namespace ubsrl::sim {
TEST_CASE("pursuit debug", "[debug]") {
  auto made = MakeScenario("pursuit", {3});
  Scenario& sc = **made;
  std::vector<float> a(6);
  for (int seed = 0; seed < 40; ++seed) {
    sc.Reset(1000 + seed);
    int costs[6] = {0};
    while (!sc.done()) {
      sc.ScriptedActions(a);
      sc.Step(a);
      for (int i = 0; i < 3; ++i) costs[i] += sc.costs()[i] > 0;
    }
    Sketch sk;
    sc.Draw(&sk);
    Vec2 e;
    for (auto& s : sk.shapes) if (s.role == ShapeRole::kEvader) e = s.center;
    std::printf("seed %d %s step %d evader (%.2f %.2f) costs %d %d %d\n", seed, OutcomeName(sc.outcome()), sc.steps(), e.x, e.y, costs[0], costs[1], costs[2]);
    if (sc.outcome() == Outcome::kRisk) {
      for (int i = 0; i < 3; ++i) {
        auto p = sc.robot_pose(i);
        double best = 1e9; const char* what = "";
        for (auto& s : sk.shapes) {
          double d;
          if (s.is_box) {
            d = std::min(3.0 - std::abs(p.position.x), 3.0 - std::abs(p.position.y)) - 0.1;
          } else d = Distance(p.position, s.center) - s.radius - 0.1;
          if (d < best) { best = d; what = ShapeRoleName(s.role); }
        }
        for (int k = 0; k < 3; ++k) if (k != i) { double d = Distance(p.position, sc.robot_pose(k).position) - 0.2; if (d < best) { best = d; what = "robot"; } }
        std::printf("   r%d (%.2f %.2f) speed %.2f nearest %s gap %.3f\n", i, p.position.x, p.position.y, p.velocity.Norm(), what, best);
      }
    }
  }
}
}  // namespace ubsrl::sim
namespace ubsrl::sim {
TEST_CASE("pursuit trace", "[trace]") {
  auto made = MakeScenario("pursuit", {3});
  Scenario& sc = **made;
  std::vector<float> a(6);
  const int seed = 29, robot = 1;
  sc.Reset(1000 + seed);
  while (!sc.done()) {
    sc.ScriptedActions(a);
    Sketch sk;
    sc.Draw(&sk);
    auto p = sc.robot_pose(robot);
    double best = 1e9; Vec2 c;
    for (auto& s : sk.shapes) if (s.role == ShapeRole::kObstacle) { double d = Distance(p.position, s.center) - 0.35; if (d < best) { best = d; c = s.center; } }
    if (sc.steps() > 30)
    std::printf("%d pos (%.2f %.2f) yaw %.2f vel (%.2f %.2f) obst (%.2f %.2f) gap %.3f act %.2f %.2f\n", sc.steps(), p.position.x, p.position.y, p.yaw, p.velocity.x, p.velocity.y, c.x, c.y, best, a[2*robot], a[2*robot+1]);
    sc.Step(a);
  }
}
}  // namespace ubsrl::sim
