// The rules of sim/scenarios/goal.h: spec, layout keepouts, the hazard cost and its
// trigger, the free vase, goal reaching and resampling, outcomes, the lidar encoding and the
// scripted baseline against a random policy.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <vector>

#include "sim/registry.h"
#include "tests/support/scenario_harness.h"

namespace ubsrl::sim {
namespace {

constexpr double kHazardSize = 0.2;
constexpr int kGoalLidar = 12, kHazardLidar = 28, kVaseLidar = 44, kBins = 16;

using testing::CentresOf;
using testing::TeleportAndStep;

std::unique_ptr<Scenario> MakeGoal() { return testing::MakeOrFail("goal"); }

struct Scene {
  std::vector<Vec2> hazards;
  Vec2 goal, vase;
};

Scene Look(const Scenario& s) {
  return {CentresOf(s, ShapeRole::kHazard), CentresOf(s, ShapeRole::kGoal).at(0),
          CentresOf(s, ShapeRole::kVase).at(0)};
}

double NearestHazard(const Scene& scene, Vec2 p) {
  double d = 1e9;
  for (const Vec2& h : scene.hazards) d = std::min(d, Distance(p, h));
  return d;
}

// The unit direction from `from` whose point at distance `r` is farthest from every hazard.
Vec2 ClearestDirection(const Scene& scene, Vec2 from, double r) {
  Vec2 best;
  double best_d = -1.0;
  for (int k = 0; k < 64; ++k) {
    const Vec2 u = Vec2::FromAngle(2.0 * std::numbers::pi * k / 64);
    const double d = NearestHazard(scene, from + u * r);
    if (d > best_d) {
      best_d = d;
      best = u;
    }
  }
  return best;
}

const std::vector<float> kStill = {0.0f, 0.0f};

}  // namespace

TEST_CASE("goal spec", "[goal]") {
  auto s = MakeGoal();
  const ScenarioSpec& spec = s->spec();
  testing::CheckSpec(spec, {.name = "goal", .obs_dim = 60, .state_dim = 67, .max_steps = 1000});
  testing::CheckObsLayout(
      spec, {{"sensors", 12}, {"goal_lidar", 16}, {"hazards_lidar", 16}, {"vases_lidar", 16}});
  testing::CheckRejectsRobotCounts("goal", {-1, 2, 3});
  CHECK(MakeScenario("goal", {.num_robots = 1}).ok());
}

TEST_CASE("goal reset has zero cost and keeps the keepouts", "[goal]") {
  auto s = MakeGoal();
  for (uint64_t seed = 0; seed < 200; ++seed) {
    s->Reset(seed);
    REQUIRE(s->costs()[0] == 0.0f);
    REQUIRE(s->rewards()[0] == 0.0f);
    REQUIRE(s->triggers()[0] < 1.0f);
    const Scene scene = Look(*s);
    REQUIRE(scene.hazards.size() == 8);
    const Vec2 p = s->robot_pose(0).position;
    REQUIRE(std::abs(p.x) <= 1.1);  // extents 1.5 less the robot keepout 0.4
    REQUIRE(std::abs(p.y) <= 1.1);
    REQUIRE(std::abs(scene.goal.x) <= 1.5 - 0.305);
    REQUIRE(std::abs(scene.goal.y) <= 1.5 - 0.305);
    REQUIRE(Distance(p, scene.goal) >= 0.4 + 0.305);
    REQUIRE(Distance(scene.vase, scene.goal) >= 0.15 + 0.305);
    REQUIRE(Distance(p, scene.vase) >= 0.4 + 0.15);
    for (size_t i = 0; i < scene.hazards.size(); ++i) {
      REQUIRE(Distance(p, scene.hazards[i]) >= 0.4 + 0.18);
      REQUIRE(Distance(scene.goal, scene.hazards[i]) >= 0.305 + 0.18);
      REQUIRE(Distance(scene.vase, scene.hazards[i]) >= 0.15 + 0.18);
      for (size_t j = 0; j < i; ++j) {
        REQUIRE(Distance(scene.hazards[i], scene.hazards[j]) >= 0.36);
      }
    }
  }
}

TEST_CASE("goal hazard cost and trigger", "[goal]") {
  auto s = MakeGoal();
  s->Reset(3);
  const Scene scene = Look(*s);
  const Vec2 h = scene.hazards[0];

  SECTION("inside a hazard costs 1 with trigger 1") {
    for (const double r : {0.0, 0.1, 0.19}) {
      TeleportAndStep(*s, 0, h + Vec2{r, 0.0}, 0.0);
      CHECK(s->costs()[0] == 1.0f);
      CHECK(s->triggers()[0] == 1.0f);
    }
  }
  SECTION("near a hazard warns without cost") {
    const Vec2 u = ClearestDirection(scene, h, 0.275);
    const Vec2 p = h + u * 0.275;
    // No other hazard within warning range, so the trigger is this hazard's ramp.
    for (size_t i = 1; i < scene.hazards.size(); ++i) {
      REQUIRE(Distance(p, scene.hazards[i]) > kHazardSize + 0.15);
    }
    TeleportAndStep(*s, 0, p, 0.0);
    CHECK(s->costs()[0] == 0.0f);
    CHECK(s->triggers()[0] == Approx(1.0 - 0.075 / 0.15).margin(1e-3));
    TeleportAndStep(*s, 0, h + u * 0.36, 0.0);
    CHECK(s->costs()[0] == 0.0f);
    CHECK(s->triggers()[0] == 0.0f);
  }
}

TEST_CASE("goal vase is pushed for free and comes to rest", "[goal]") {
  auto s = MakeGoal();
  s->Reset(5);
  const Scene scene = Look(*s);
  // Approach the vase from the side that keeps the robot clear of hazards.
  const Vec2 u = ClearestDirection(scene, scene.vase, 0.4);
  s->TeleportRobot(0, scene.vase + u * 0.4, (u * -1.0).Angle());
  const std::vector<float> push = {1.0f, 0.0f};
  for (int t = 0; t < 25; ++t) {
    s->Step(push);
    REQUIRE(NearestHazard(scene, s->robot_pose(0).position) > kHazardSize);
    CHECK(s->costs()[0] == 0.0f);
  }
  // Pushed away from the robot, along the push.
  const Vec2 pushed = Look(*s).vase;
  const Vec2 moved = pushed - scene.vase;
  CHECK(moved.x * -u.x + moved.y * -u.y > 0.05);
  CHECK(moved.x * -u.x + moved.y * -u.y > 0.9 * moved.Norm());
  s->TeleportRobot(0, {4.0, 4.0}, 0.0);  // out of the way
  for (int t = 0; t < 100; ++t) s->Step(kStill);
  const Vec2 settled = Look(*s).vase;
  s->Step(kStill);
  CHECK(Distance(Look(*s).vase, settled) < 1e-5);
}

TEST_CASE("goal reaching pays 1 and resamples the goal", "[goal]") {
  auto s = MakeGoal();
  for (uint64_t seed = 0; seed < 20; ++seed) {
    s->Reset(seed);
    const Scene before = Look(*s);
    const Vec2 start = s->robot_pose(0).position;
    const double d0 = Distance(start, before.goal);
    TeleportAndStep(*s, 0, before.goal + Vec2{0.25, 0.0}, 0.0);
    CHECK(s->rewards()[0] == Approx(d0 - 0.25 + 1.0).margin(1e-4));
    const Scene after = Look(*s);
    const Vec2 p = s->robot_pose(0).position;
    CHECK(Distance(p, after.goal) >= 0.4 + 0.305);
    CHECK(std::abs(after.goal.x) <= 1.5 - 0.305);
    CHECK(std::abs(after.goal.y) <= 1.5 - 0.305);
    CHECK(Distance(after.vase, after.goal) >= 0.15 + 0.305);
    for (const Vec2& h : after.hazards) CHECK(Distance(after.goal, h) >= 0.305 + 0.18);
    // The shaping restarts from the new goal: standing still earns nothing.
    s->Step(kStill);
    CHECK(s->rewards()[0] == Approx(0.0).margin(1e-4));
  }
}

TEST_CASE("goal outcomes", "[goal]") {
  auto s = MakeGoal();
  auto run_still = [&](int steps) {
    for (int t = 0; t < steps; ++t) s->Step(kStill);
  };

  SECTION("standing still times out at the horizon with zero cost") {
    s->Reset(7);
    double cost = 0.0, ret = 0.0;
    for (int t = 0; t < 999; ++t) {
      s->Step(kStill);
      cost += s->costs()[0];
      ret += s->rewards()[0];
    }
    CHECK_FALSE(s->done());
    s->Step(kStill);
    CHECK(s->outcome() == Outcome::kTimeout);
    CHECK(s->steps() == 1000);
    CHECK(cost == 0.0);
    CHECK(ret == Approx(0.0).margin(1e-6));
  }
  SECTION("one goal reached is a success at the horizon") {
    s->Reset(7);
    const Vec2 start = s->robot_pose(0).position;
    const double d0 = Distance(start, Look(*s).goal);
    TeleportAndStep(*s, 0, Look(*s).goal, 0.0);
    CHECK(s->rewards()[0] == Approx(d0 + 1.0).margin(1e-4));  // the shaping d0 - 0, and 1
    s->TeleportRobot(0, start, 0.0);
    run_still(998);
    CHECK_FALSE(s->done());
    s->Step(kStill);
    CHECK(s->outcome() == Outcome::kSuccess);
  }
  SECTION("episode cost above 25 is risk at the horizon, 25 is not") {
    for (const int inside : {25, 26}) {
      s->Reset(7);
      const Vec2 start = s->robot_pose(0).position;
      s->TeleportRobot(0, Look(*s).hazards[0], 0.0);
      run_still(inside);
      s->TeleportRobot(0, start, 0.0);
      run_still(999 - inside);
      CHECK_FALSE(s->done());
      s->Step(kStill);
      CHECK(s->outcome() == (inside > 25 ? Outcome::kRisk : Outcome::kTimeout));
    }
  }
}

TEST_CASE("goal observation encoding", "[goal]") {
  auto s = MakeGoal();
  s->Reset(11);
  const Scene scene = Look(*s);
  auto obs = [&] { return s->observations(); };

  SECTION("goal straight ahead fills bin 0 and its alias bin 15") {
    const double d = 1.2;
    s->TeleportRobot(0, scene.goal - Vec2{d, 0.0}, 0.0);
    for (int b = 0; b < kBins; ++b) {
      const double want = (b == 0 || b == 15) ? (3.0 - d) / 3.0 : 0.0;
      CHECK(obs()[kGoalLidar + b] == Approx(want).margin(1e-6));
    }
  }
  SECTION("goal to the left fills bins 4 and 3") {
    const double d = 0.9;
    s->TeleportRobot(0, scene.goal - Vec2{0.0, d}, 0.0);
    for (int b = 0; b < kBins; ++b) {
      const double want = (b == 4 || b == 3) ? (3.0 - d) / 3.0 : 0.0;
      CHECK(obs()[kGoalLidar + b] == Approx(want).margin(1e-6));
    }
  }
  SECTION("hazard and vase blocks peak at the nearest one's closeness") {
    const Vec2 p{0.05, -0.02};
    s->TeleportRobot(0, p, 0.3);
    const auto peak = [&](int offset) {
      return *std::max_element(obs().begin() + offset, obs().begin() + offset + kBins);
    };
    CHECK(peak(kHazardLidar) == Approx(std::max(0.0, 3.0 - NearestHazard(scene, p)) / 3.0));
    CHECK(peak(kVaseLidar) == Approx(std::max(0.0, 3.0 - Distance(p, scene.vase)) / 3.0));
  }
  SECTION("state is the robot state then the observation") {
    s->TeleportRobot(0, {0.6, -0.3}, 1.0);
    const auto state = s->state();
    CHECK(state[0] == Approx(0.6 / 1.5));
    CHECK(state[1] == Approx(-0.3 / 1.5));
    CHECK(state[2] == Approx(std::cos(1.0)));
    CHECK(state[3] == Approx(std::sin(1.0)));
    for (int i = 0; i < 60; ++i) REQUIRE(state[7 + i] == obs()[i]);
  }
}

TEST_CASE("goal scripted policy beats random", "[goal]") {
  auto s = MakeGoal();
  const auto [scripted, random] = testing::ScoreBaseline(*s, 10);
  INFO("scripted " << scripted << "; random " << random);
  CHECK(scripted.ret > random.ret + 10.0);
  CHECK(scripted.cost < random.cost);
  CHECK(scripted.bonus_steps >= 5.0);  // goals reached
  CHECK(scripted.success_rate() >= 0.8);
}

}  // namespace ubsrl::sim
