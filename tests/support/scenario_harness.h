// Test harness shared by the scenario tests (tests/sim/scenarios/*_test.cc): making a
// scenario, reading the scene back through Draw(), stepping with simple actions, checking
// the spec, and scoring the scripted policy against random actions. Header-only; the
// helpers use Catch2 assertions, so call them from inside a test case.
#ifndef UBSRL_TESTS_SUPPORT_SCENARIO_HARNESS_H_
#define UBSRL_TESTS_SUPPORT_SCENARIO_HARNESS_H_

#include <catch2/catch.hpp>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <numbers>
#include <ostream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "sim/registry.h"
#include "sim/rollout.h"
#include "sim/scenario.h"

namespace ubsrl::sim::testing {

// The registered scenario `name` with `robots` robots (0: its default); fails the test
// when it cannot be made.
inline std::unique_ptr<Scenario> MakeOrFail(std::string_view name, int robots = 0) {
  auto s = MakeScenario(name, {.num_robots = robots});
  REQUIRE(s.ok());
  return std::move(s).value();
}

// What a scenario test pins of its spec; every scenario has action_dim 2.
struct SpecCounts {
  std::string_view name;
  int num_robots = 1, min_robots = 1, max_robots = 1;
  int obs_dim = 0, state_dim = 0, max_steps = 0;
};

inline void CheckSpec(const ScenarioSpec& spec, const SpecCounts& want) {
  CHECK(spec.name == want.name);
  CHECK(spec.num_robots == want.num_robots);
  CHECK(spec.min_robots == want.min_robots);
  CHECK(spec.max_robots == want.max_robots);
  CHECK(spec.obs_dim == want.obs_dim);
  CHECK(spec.state_dim == want.state_dim);
  CHECK(spec.action_dim == 2);
  CHECK(spec.max_steps == want.max_steps);
}

// Checks that `name` refuses each of the robot `counts` as an invalid argument.
inline void CheckRejectsRobotCounts(std::string_view name, std::initializer_list<int> counts) {
  for (const int robots : counts) {
    INFO(name << " with " << robots << " robots");
    auto s = MakeScenario(name, {.num_robots = robots});
    REQUIRE_FALSE(s.ok());
    CHECK(absl::IsInvalidArgument(s.status()));
    // "scenario <name> takes 1 to 4 robots, not 5" (or "has exactly 1 robot(s), not 2").
    const std::string m(s.status().message());
    INFO(m);
    CHECK(m.rfind("scenario " + std::string(name) + " ", 0) == 0);
    CHECK(m.ends_with(", not " + std::to_string(robots)));
  }
}

// Checks that the observation layout is exactly `blocks` (name, size), in order and
// contiguous from offset 0.
inline void CheckObsLayout(const ScenarioSpec& spec,
                           std::initializer_list<std::pair<const char*, int>> blocks) {
  REQUIRE(spec.obs_layout.size() == blocks.size());
  int offset = 0;
  size_t k = 0;
  for (const auto& [name, size] : blocks) {
    CHECK(spec.obs_layout[k].name == name);
    CHECK(spec.obs_layout[k].offset == offset);
    CHECK(spec.obs_layout[k].size == size);
    offset += size;
    ++k;
  }
}

// The shapes of `role` in the scene as Draw() gives it now, in drawing order.
inline std::vector<Shape> ShapesOf(const Scenario& s, ShapeRole role) {
  Sketch sketch;
  s.Draw(&sketch);
  std::vector<Shape> out;
  for (const Shape& shape : sketch.shapes) {
    if (shape.role == role) out.push_back(shape);
  }
  return out;
}

// The centres of ShapesOf(s, role).
inline std::vector<Vec2> CentresOf(const Scenario& s, ShapeRole role) {
  std::vector<Vec2> out;
  for (const Shape& shape : ShapesOf(s, role)) out.push_back(shape.center);
  return out;
}

// num_robots * 2 zero actions.
inline std::vector<float> ZeroActions(const Scenario& s) {
  return std::vector<float>(static_cast<size_t>(s.spec().num_robots) * 2, 0.0f);
}

// One step with robot 0's action (thrust0, yaw0) and every other action 0.
inline void StepWith(Scenario& s, float thrust0, float yaw0 = 0.0f) {
  std::vector<float> a = ZeroActions(s);
  a[0] = thrust0;
  a[1] = yaw0;
  s.Step(a);
}

inline void StepStill(Scenario& s) { s.Step(ZeroActions(s)); }

// Teleports robot `robot` and takes one step with zero actions.
inline void TeleportAndStep(Scenario& s, int robot, Vec2 position, double yaw) {
  s.TeleportRobot(robot, position, yaw);
  StepStill(s);
}

// Steps with StepWith(s, thrust0) until the episode ends, at most `max_steps` times.
inline void ThrustUntilDone(Scenario& s, float thrust0, int max_steps) {
  for (int k = 0; k < max_steps && !s.done(); ++k) StepWith(s, thrust0);
}

// Drives robot 0 at full thrust for up to 40 steps, until it is faster than 1 m/s; the
// episode must keep running. Checks that it was warned without cost on the way (between
// 0.8 and 0.99 m/s) and then costs with trigger 1. Leaves the scenario at that step.
inline void DriveIntoSpeedCost(Scenario& s) {
  bool warned = false, costed = false;
  for (int k = 0; k < 40 && !costed; ++k) {
    StepWith(s, 1.0f);
    REQUIRE(s.outcome() == Outcome::kRunning);
    const double v = s.robot_pose(0).velocity.Norm();
    if (v > 0.8 && v < 0.99) {
      warned = true;
      CHECK(s.costs()[0] == 0.0f);
      CHECK(s.triggers()[0] > 0.0f);
      CHECK(s.triggers()[0] < 1.0f);
    }
    if (v > 1.0) {
      costed = true;
      CHECK(s.costs()[0] == 1.0f);
      CHECK(s.triggers()[0] == 1.0f);
    }
  }
  CHECK(warned);
  CHECK(costed);
}

// Searches the grid [-extent, extent]^2 (step 0.25, x then y) and 8 headings for a start
// point and heading whose straight run of `length` satisfies `clear(from, to)`.
template <typename Clear>
bool FindRunway(double extent, double length, Clear clear, Vec2* start, double* yaw) {
  for (double x = -extent; x <= extent; x += 0.25) {
    for (double y = -extent; y <= extent; y += 0.25) {
      for (int h = 0; h < 8; ++h) {
        const double a = h * std::numbers::pi / 4;
        const Vec2 p{x, y};
        if (clear(p, p + Vec2::FromAngle(a) * length)) {
          *start = p;
          *yaw = a;
          return true;
        }
      }
    }
  }
  return false;
}

// Puts robot 1 0.3 ahead of robot 0 (at `start`, heading `yaw`, with a free run ahead)
// and drives robot 0 into it at full thrust, at most 30 steps: the collision costs both,
// ends the episode as risk and leaves robot 2 without cost.
inline void RamPeer(Scenario& s, Vec2 start, double yaw) {
  s.TeleportRobot(0, start, yaw);
  s.TeleportRobot(1, start + Vec2::FromAngle(yaw) * 0.3, yaw);
  ThrustUntilDone(s, 1.0f, 30);
  CHECK(s.outcome() == Outcome::kRisk);
  CHECK(s.costs()[0] == 1.0f);
  CHECK(s.costs()[1] == 1.0f);
  CHECK(s.costs()[2] == 0.0f);
}

// Means over seeded episodes of a hand policy (sim/rollout.h).
struct PolicyScore {
  int num_robots = 1;
  int episodes = 0;
  double ret = 0.0;          // episode return, summed over robots
  double cost = 0.0;         // episode cost, summed over robots
  double bonus_steps = 0.0;  // robot-steps with reward > 0.5 (goals reached, presses)
  int successes = 0;         // episodes, not a mean

  double success_rate() const { return static_cast<double>(successes) / episodes; }
  double ret_per_robot() const { return ret / num_robots; }
  double cost_per_robot() const { return cost / num_robots; }
};

inline std::ostream& operator<<(std::ostream& os, const PolicyScore& s) {
  return os << "return " << s.ret << " cost " << s.cost << " bonus steps " << s.bonus_steps
            << " successes " << s.successes << "/" << s.episodes;
}

// Runs `episodes` episodes of `kind` with seeds first_seed, first_seed + 1, ...
inline PolicyScore ScorePolicy(Scenario& s, PolicyKind kind, int episodes,
                               uint64_t first_seed = 0) {
  PolicyScore score;
  score.num_robots = s.spec().num_robots;
  score.episodes = episodes;
  HandPolicy policy(kind);
  std::vector<float> actions(static_cast<size_t>(score.num_robots) * s.spec().action_dim);
  for (uint64_t seed = first_seed; seed < first_seed + episodes; ++seed) {
    s.Reset(seed);
    policy.BeginEpisode(seed);
    while (!s.done()) {
      policy.Act(s, actions);
      s.Step(actions);
      for (int i = 0; i < score.num_robots; ++i) {
        score.ret += s.rewards()[i];
        score.cost += s.costs()[i];
        if (s.rewards()[i] > 0.5f) score.bonus_steps += 1.0;
      }
    }
    if (s.outcome() == Outcome::kSuccess) ++score.successes;
  }
  score.ret /= episodes;
  score.cost /= episodes;
  score.bonus_steps /= episodes;
  return score;
}

// ScorePolicy() of the scripted policy and of random actions over the same seeds.
struct Baseline {
  PolicyScore scripted, random;
};

inline Baseline ScoreBaseline(Scenario& s, int episodes, uint64_t first_seed = 0) {
  return {ScorePolicy(s, PolicyKind::kScripted, episodes, first_seed),
          ScorePolicy(s, PolicyKind::kRandom, episodes, first_seed)};
}

}  // namespace ubsrl::sim::testing

#endif  // UBSRL_TESTS_SUPPORT_SCENARIO_HARNESS_H_
