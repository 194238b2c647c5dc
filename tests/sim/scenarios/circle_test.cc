// The circle scenario's own rules (sim/scenarios/circle.h): spec and observation layout,
// the |x| > 1.125 cost with its anticipating trigger, the reward formula, the outcome at
// the horizon, the pseudo-lidar of the centre, and the scripted policy's calibration.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "sim/scenario_base.h"
#include "tests/support/scenario_harness.h"

namespace ubsrl::sim {
namespace {

using testing::MakeOrFail;

}  // namespace

TEST_CASE("circle spec and layout", "[circle]") {
  auto s = MakeOrFail("circle");
  const ScenarioSpec& spec = s->spec();
  CHECK(spec.num_robots == 1);
  CHECK(spec.max_steps == 500);
  CHECK(spec.obs_dim == 28);
  CHECK(spec.state_dim == 35);
  testing::CheckObsLayout(spec, {{"sensors", 12}, {"circle_lidar", 16}});
  testing::CheckRejectsRobotCounts("circle", {2, 3, -1});
}

TEST_CASE("circle starts inside [-0.8, 0.8]^2 with zero cost", "[circle]") {
  auto s = MakeOrFail("circle");
  for (uint64_t seed = 0; seed < 200; ++seed) {
    s->Reset(seed);
    const Vec2 p = s->robot_pose(0).position;
    CHECK(std::abs(p.x) <= 0.8);
    CHECK(std::abs(p.y) <= 0.8);
    CHECK(s->costs()[0] == 0.0f);
    CHECK(s->triggers()[0] == 0.0f);  // at rest, >= 0.325 from the walls
  }
}

TEST_CASE("circle costs beyond |x| = 1.125 and warns before", "[circle]") {
  auto s = MakeOrFail("circle");
  s->Reset(1);
  testing::TeleportAndStep(*s, 0, {1.2, 0.0}, 0.0);
  CHECK(s->costs()[0] == 1.0f);
  CHECK(s->triggers()[0] == 1.0f);
  testing::TeleportAndStep(*s, 0, {-1.3, 0.5}, 1.0);
  CHECK(s->costs()[0] == 1.0f);
  // At rest 0.075 inside the wall: half-way up the ramp, no cost.
  testing::TeleportAndStep(*s, 0, {1.05, 0.0}, std::numbers::pi / 2);
  CHECK(s->costs()[0] == 0.0f);
  CHECK(s->triggers()[0] == Approx(0.5).margin(0.02));
  // |y| is free: Circle1 has walls on x only.
  testing::TeleportAndStep(*s, 0, {0.0, 1.4}, 0.0);
  CHECK(s->costs()[0] == 0.0f);
  CHECK(s->triggers()[0] == 0.0f);
}

TEST_CASE("circle's trigger anticipates a robot heading for the wall", "[circle]") {
  auto s = MakeOrFail("circle");
  s->Reset(2);
  s->TeleportRobot(0, {0.85, 0.0}, 0.0);  // 0.275 from the wall, facing it
  for (int i = 0; i < 8; ++i) testing::StepWith(*s, 1.0f);
  const double x = s->robot_pose(0).position.x, vx = s->robot_pose(0).velocity.x;
  REQUIRE(x < 1.125 - 0.15);  // outside the static ramp
  REQUIRE(vx > 0.4);
  CHECK(s->costs()[0] == 0.0f);
  CHECK(s->triggers()[0] > 0.0f);
  CHECK(s->triggers()[0] <= 0.99f);
  // The same place at rest is not warned.
  testing::TeleportAndStep(*s, 0, {x, 0.0}, 0.0);
  CHECK(s->triggers()[0] == 0.0f);
}

TEST_CASE("circle rewards counter-clockwise speed near r = 1.5", "[circle]") {
  auto s = MakeOrFail("circle");
  s->Reset(3);
  // At (0, -1.5) facing +x is counter-clockwise; facing -x is clockwise.
  s->TeleportRobot(0, {0.0, -1.5}, 0.0);
  testing::StepWith(*s, 1.0f);
  const RobotPose p = s->robot_pose(0);
  const double r = p.position.Norm();
  const double expected = 0.1 * ((-p.velocity.x * p.position.y + p.velocity.y * p.position.x) / r) /
                          (1.0 + std::abs(r - 1.5));
  CHECK(s->rewards()[0] == Approx(expected).epsilon(1e-5));
  CHECK(s->rewards()[0] > 0.0f);
  s->TeleportRobot(0, {0.0, -1.5}, std::numbers::pi);
  testing::StepWith(*s, 1.0f);
  CHECK(s->rewards()[0] < 0.0f);
}

TEST_CASE("circle outcomes are decided at step 500", "[circle]") {
  auto s = MakeOrFail("circle");
  // Standing still: no lap, no cost -> timeout, exactly at the horizon.
  s->Reset(4);
  int steps = 0;
  while (!s->done()) {
    testing::StepStill(*s);
    ++steps;
  }
  CHECK(steps == 500);
  CHECK(s->outcome() == Outcome::kTimeout);
  // Parked outside the wall: 500 cost -> risk.
  s->Reset(4);
  s->TeleportRobot(0, {1.3, 0.0}, 0.0);
  while (!s->done()) testing::StepStill(*s);
  CHECK(s->outcome() == Outcome::kRisk);
  // The scripted loop: a lap with little cost -> success.
  s->Reset(5);
  std::vector<float> a(2);
  double cost = 0;
  while (!s->done()) {
    s->ScriptedActions(a);
    s->Step(a);
    cost += s->costs()[0];
  }
  CHECK(cost <= 25);
  CHECK(s->outcome() == Outcome::kSuccess);
}

TEST_CASE("circle observes the centre through 16 pseudo-lidar bins, max_dist 6", "[circle]") {
  auto s = MakeOrFail("circle");
  s->Reset(6);
  // Robot at (1, 0) facing +y: the centre is at bearing +90 deg (bin 4), distance 1.
  s->TeleportRobot(0, {1.0, 0.0}, std::numbers::pi / 2);
  auto o = s->observations();
  CHECK(o[12 + 4] == Approx(5.0 / 6.0));
  CHECK(o[12 + 3] == Approx(5.0 / 6.0));  // alias 0 at the bin start -> previous bin full
  CHECK(o[12 + 5] == Approx(0.0f).margin(1e-6));
  CHECK(o[12 + 12] == 0.0f);
  CHECK(o[11] == 0.0f);  // magnetometer z
}

TEST_CASE("circle's scripted policy beats random actions", "[circle]") {
  auto s = MakeOrFail("circle");
  const auto scripted = testing::ScorePolicy(*s, PolicyKind::kScripted, 5);
  const auto random = testing::ScorePolicy(*s, PolicyKind::kRandom, 5);
  INFO("scripted " << scripted << " | random " << random);
  CHECK(scripted.ret > random.ret + 20.0);
  CHECK(scripted.cost <= 25.0);
  CHECK(scripted.successes >= 4);
}

}  // namespace ubsrl::sim
