// The scripted policy of the single-robot Safety-Gymnasium ports (goal, button): a sampling
// planner over closed-loop rollouts of the Point robot (sim/point_robot.h). Among 32
// headings from the goal bearing round, tried at 0.8, 0.5 and 0.25 m/s in turn, it takes
// the one closest to the goal bearing whose one-second rollout keeps 0.06 from every cost
// region (or at least the gap the robot has now); a rollout the scene marks as penalized
// scores `penalty` less. Failing that, it brakes along the current velocity if that is
// safe, else takes the heading and speed whose rollout keeps the largest gap. The rollouts
// use an explicit-Euler copy of the Point's dynamics: O(headings x speeds x steps) scene
// queries a call, no allocation.
#ifndef UBSRL_SIM_SAFE_PLANNER_H_
#define UBSRL_SIM_SAFE_PLANNER_H_

#include <span>

#include "sim/geometry.h"
#include "sim/point_robot.h"

namespace ubsrl::sim {

// What the planner's rollouts see of a scene.
class PlannerScene {
 public:
  // Smallest gap between a robot centre at `p` and any cost region, `ahead` seconds from
  // now (negative inside one).
  virtual double Gap(Vec2 p, double ahead) const = 0;
  // True when a rollout that reaches `p` stops there (e.g. against a solid goal).
  virtual bool Stops(Vec2 p) const = 0;
  // True when a rollout that passes `p` pays the planner's penalty (e.g. near a vase).
  virtual bool Penalized(Vec2 p) const = 0;

 protected:
  ~PlannerScene() = default;
};

// Writes the 2 action floats that take `robot` towards `goal` through `scene`.
void SafePlannerAction(const PointRobot& robot, Vec2 goal, const PlannerScene& scene,
                       double penalty, std::span<float> action);

}  // namespace ubsrl::sim

#endif  // UBSRL_SIM_SAFE_PLANNER_H_
