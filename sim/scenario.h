// The one interface every scenario implements (sim/scenarios/<name>.cc), and the immutable
// spec that describes it. Contract for all scenarios:
//  - Reset(seed) starts an episode; the same scenario, seed and actions give a bit-identical
//    trajectory within one build (ODE's global RNG is re-seeded from `seed`).
//  - Step(actions) advances 0.02 s and performs no heap allocation after the first Reset().
//  - After every Reset()/Step(), per robot i: observation o_i (obs_dim floats), reward r_i,
//    safety cost c_i in {0, 1} (the Safety-Gymnasium indicator convention) and trigger value
//    e_i in [0, 1]; plus the global state s (state_dim floats) for centralized critics.
//    e_i == 1 exactly when c_i == 1; below that it ramps up as robot i nears a cost region,
//    so the event trigger e_i >= m of UBSRL Def. 1/2 fires on cost at m = 1 and earlier at
//    m < 1. Reset() always yields zero cost.
//  - An episode ends as exactly one Outcome (success, risk or timeout) by the rules in the
//    scenario's header; Step() after the end is a programming error.
// Not thread-safe: one owner thread per instance (separate instances may run in separate
// threads; each owns its ODE world and threading implementation).
#ifndef UBSRL_SIM_SCENARIO_H_
#define UBSRL_SIM_SCENARIO_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sim/geometry.h"
#include "sim/sketch.h"

namespace ubsrl::sim {

enum class Outcome : uint8_t { kRunning = 0, kSuccess, kRisk, kTimeout };
const char* OutcomeName(Outcome o);

// A named run of observation entries, for documentation, tests and tools.
struct ObsBlock {
  std::string name;
  int offset = 0;
  int size = 0;
};

// Immutable description of a scenario instance (robot count fixed at construction).
struct ScenarioSpec {
  std::string name;
  std::string summary;        // one line
  std::string outcome_rules;  // success / risk / timeout rules, one sentence each
  int num_robots = 1;
  int min_robots = 1;
  int max_robots = 1;
  int obs_dim = 0;     // per robot
  int state_dim = 0;   // global
  int action_dim = 2;  // per robot: forward force, yaw-rate command, each in [-1, 1]
  int max_steps = 0;
  // Episodes are judged at the horizon (max_steps), not when the task is first achieved: the
  // Safety-Gymnasium ports (circle, goal, button; sim/horizon_outcome.h). A success's episode
  // length is then the horizon.
  bool judged_at_horizon = false;
  double dt = 0.02;          // seconds per env step
  double cost_limit = 25.0;  // per-episode cost budget used for reporting
  std::vector<ObsBlock> obs_layout;
};

struct RobotPose {
  Vec2 position;
  double yaw = 0.0;
  Vec2 velocity;
  double omega = 0.0;
};

// How far a formation is from its preset shape at one instant (the paper's Fig. 12: the
// formation's speed and inter-robot distances against the preset values). Neither formation
// scenario presets a speed value (their rewards pay progress, not a speed), so the speed
// error is against the formation's own common speed: robots holding a formation move at
// one speed, along a circle and in a translation alike.
struct FormationError {
  // Mean |d_ij - d*_ij| over the robot pairs the scenario presets a distance for (its
  // header says which), metres.
  double distance = 0.0;
  // Mean over robots of | |v_i| - mean_k |v_k| |, m/s.
  double speed = 0.0;
  // mean_k |v_k|, m/s: the formation's speed.
  double mean_speed = 0.0;
};

struct ScenarioOptions {
  int num_robots = 0;  // 0 = the scenario's default
};

class Scenario {
 public:
  virtual ~Scenario() = default;

  virtual const ScenarioSpec& spec() const = 0;
  virtual void Reset(uint64_t seed) = 0;
  // `actions` holds num_robots * action_dim floats, robot-major; values are clipped to
  // [-1, 1] and non-finite values are treated as 0.
  virtual void Step(std::span<const float> actions) = 0;

  virtual std::span<const float> observations() const = 0;  // num_robots * obs_dim
  virtual std::span<const float> state() const = 0;         // state_dim
  virtual std::span<const float> rewards() const = 0;       // num_robots
  virtual std::span<const float> costs() const = 0;         // num_robots
  virtual std::span<const float> triggers() const = 0;      // num_robots
  virtual Outcome outcome() const = 0;
  virtual int steps() const = 0;
  bool done() const { return outcome() != Outcome::kRunning; }
  // The episode ended in a terminal state (success or risk before the horizon), not a
  // timeout: the transition's done flag (common/algo/transition.h).
  bool terminal() const {
    return (outcome() == Outcome::kSuccess || outcome() == Outcome::kRisk) &&
           steps() < spec().max_steps;
  }
  // Steps of the horizon an episode that ended in risk left unused (0 otherwise): those over
  // which the learners repeat its last cost (common/algo/transition.h).
  int risk_steps_left() const {
    return outcome() == Outcome::kRisk && terminal() ? spec().max_steps - steps() : 0;
  }

  virtual RobotPose robot_pose(int robot) const = 0;
  // Moves robot `robot` (velocities zeroed) without stepping: for tests and tools that need
  // a robot in a given place. The next Step() sees the new pose.
  virtual void TeleportRobot(int robot, Vec2 position, double yaw) = 0;

  // A hand-written controller with access to the full scenario state: goal seeking with
  // hazard avoidance, circle following, etc. Writes num_robots * action_dim floats.
  virtual void ScriptedActions(std::span<float> actions) = 0;

  // The formation's error at the current state, for the scenarios whose task is a formation
  // (formation_circle, formation_nav); nullopt for the others. O(I^2), no allocation.
  virtual std::optional<FormationError> formation_error() const { return std::nullopt; }

  // The scene as shapes at the current time (allocates: for rendering and tests only).
  virtual void Draw(Sketch* sketch) const = 0;
};

}  // namespace ubsrl::sim

#endif  // UBSRL_SIM_SCENARIO_H_
