// Shared machinery of every scenario: the ODE world, the Point robots, the per-step buffers
// and the step loop. A scenario derives from ScenarioBase and fills in the hooks:
//   OnReset(rng)     place everything for a new episode (may allocate)
//   BeforePhysics()  move scripted things for the coming step (no allocation)
//   Evaluate(step)   write rewards_, costs_, triggers_ and set outcome_ (step = false right
//                    after a reset: rewards 0, and costs must come out 0)
//   Observe()        write obs_ and state_
// Step() = clip actions -> robots apply them -> BeforePhysics -> world step -> Evaluate ->
// timeout check -> Observe. Buffers are sized once in the constructor.
#ifndef UBSRL_SIM_SCENARIO_BASE_H_
#define UBSRL_SIM_SCENARIO_BASE_H_

#include <memory>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "common/rng.h"
#include "sim/point_robot.h"
#include "sim/scenario.h"
#include "sim/world.h"

namespace ubsrl::sim {

class ScenarioBase : public Scenario {
 public:
  const ScenarioSpec& spec() const override { return spec_; }
  void Reset(uint64_t seed) override;
  void Step(std::span<const float> actions) override;

  std::span<const float> observations() const override { return obs_; }
  std::span<const float> state() const override { return state_; }
  std::span<const float> rewards() const override { return rewards_; }
  std::span<const float> costs() const override { return costs_; }
  std::span<const float> triggers() const override { return triggers_; }
  Outcome outcome() const override { return outcome_; }
  int steps() const override { return step_; }
  RobotPose robot_pose(int robot) const override;
  void TeleportRobot(int robot, Vec2 position, double yaw) override;
  // The physics, for tests of planar invariants and contacts.
  const World& world() const { return world_; }
  const PointRobot& robot(int i) const { return robots_[i]; }

 protected:
  // `spec` must have name, robot counts, dims and max_steps set; obs_dim and state_dim
  // size the buffers. Creates num_robots Point robots in the world.
  explicit ScenarioBase(ScenarioSpec spec, World::Options options = {});

  virtual void OnReset(Rng& rng) = 0;
  virtual void BeforePhysics() {}
  virtual void Evaluate(bool after_step) = 0;
  virtual void Observe() = 0;

  int num_robots() const { return spec_.num_robots; }
  std::span<float> obs(int robot) {
    return std::span<float>(obs_).subspan(static_cast<size_t>(robot) * spec_.obs_dim,
                                          spec_.obs_dim);
  }
  // Writes the 7 kinematic numbers of robot i (x/scale, y/scale, cos, sin, vx, vy, omega).
  void WriteRobotState(int robot, double scale, std::span<float> out) const;
  // Sets reward, cost and trigger of every robot to 0.
  void ClearSignals();
  // FormationError's speed and mean_speed from the robots' current velocities (distance 0).
  // O(I), no allocation.
  FormationError SpeedSpread() const;

  ScenarioSpec spec_;
  World world_;
  std::vector<PointRobot> robots_;
  Rng rng_;
  int step_ = 0;
  Outcome outcome_ = Outcome::kRunning;
  bool warmed_up_ = false;
  std::vector<float> obs_, state_, rewards_, costs_, triggers_;
};

// Validates the robot count asked for in `options` against the scenario's range.
absl::StatusOr<int> ResolveRobotCount(const char* scenario, const ScenarioOptions& options,
                                      int default_count, int min_count, int max_count);

// Fills spec.obs_dim from the layout blocks (their sizes must be contiguous from 0).
void FinishLayout(ScenarioSpec* spec);

}  // namespace ubsrl::sim

#endif  // UBSRL_SIM_SCENARIO_BASE_H_
