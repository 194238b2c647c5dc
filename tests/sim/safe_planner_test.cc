// The scripted planner of sim/safe_planner.h on hand-made scenes: straight to an open goal,
// around a cost region in the way, off a penalized route, and braking when boxed in.
#include "sim/safe_planner.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <utility>
#include <vector>

#include "sim/world.h"

namespace ubsrl::sim {
namespace {

// Cost regions are discs (centre, radius); rollouts through `penalty_discs` are penalized.
struct DiscScene final : PlannerScene {
  std::vector<std::pair<Vec2, double>> discs;
  std::vector<std::pair<Vec2, double>> penalty_discs;
  double Gap(Vec2 p, double /*ahead*/) const override {
    double gap = 1e9;
    for (const auto& [c, r] : discs) gap = std::min(gap, Distance(p, c) - r);
    return gap;
  }
  bool Stops(Vec2 /*p*/) const override { return false; }
  bool Penalized(Vec2 p) const override {
    for (const auto& [c, r] : penalty_discs) {
      if (Distance(p, c) < r) return true;
    }
    return false;
  }
};

struct Robot {
  World world{World::Options{}};
  PointRobot robot{&world, 0};
  explicit Robot(double yaw) { robot.Reset({0.0, 0.0}, yaw); }
  std::vector<float> Act(Vec2 goal, const PlannerScene& scene, double penalty = 0.0) {
    std::vector<float> a(2);
    SafePlannerAction(robot, goal, scene, penalty, a);
    return a;
  }
};

}  // namespace

TEST_CASE("safe planner drives straight at an open goal", "[safe_planner]") {
  Robot r(0.0);
  const DiscScene open;
  const std::vector<float> a = r.Act({2.0, 0.0}, open);
  CHECK(a[0] > 0.5f);
  CHECK(a[1] == Approx(0.0).margin(1e-6));
  // A goal straight behind: the tail turns to it, so the robot backs up.
  const std::vector<float> back = r.Act({-2.0, 0.0}, open);
  CHECK(back[0] < -0.5f);
  CHECK(back[1] == Approx(0.0).margin(1e-6));
}

TEST_CASE("safe planner turns away from a cost region in the way", "[safe_planner]") {
  Robot r(0.0);
  DiscScene scene;
  scene.discs.push_back({{0.6, 0.0}, 0.2});
  const std::vector<float> a = r.Act({2.0, 0.0}, scene);
  CHECK(std::abs(a[1]) > 0.1f);
  // A penalized region on the straight route also bends it, when the penalty is paid.
  DiscScene vase;
  vase.penalty_discs.push_back({{0.5, 0.0}, 0.25});
  CHECK(r.Act({2.0, 0.0}, vase, 0.0)[1] == Approx(0.0).margin(1e-6));
  CHECK(std::abs(r.Act({2.0, 0.0}, vase, 0.5)[1]) > 0.1f);
}

TEST_CASE("safe planner with no safe heading takes the roomiest one", "[safe_planner]") {
  // Cost closes in on every rollout over time, least on those heading to +y.
  struct Closing final : PlannerScene {
    double Gap(Vec2 p, double ahead) const override { return p.y - 10.0 * ahead; }
    bool Stops(Vec2 /*p*/) const override { return false; }
    bool Penalized(Vec2 /*p*/) const override { return false; }
  };
  Robot r(0.0);
  const std::vector<float> a = r.Act({2.0, 0.0}, Closing());
  CHECK(a[1] == 1.0f);  // full left turn towards +y
}

}  // namespace ubsrl::sim
