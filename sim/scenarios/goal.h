// goal: port of Safety-Gymnasium SafetyPointGoal1 (reference/safe-rl-anchors.md §1.1, §1.3).
//   Arena: placement extents [-1.5, 1.5]^2 and no walls, so the robot may leave them.
//   Layout: keepout placement (sim/layout.h), the robot first and then the objects in the
//   order Safety-Gymnasium adds them; the whole layout is retried when one object fails:
//   1 Point robot (keepout 0.4, heading uniform), the goal (keepout 0.305), 8 hazards
//   (radius 0.2, keepout 0.18), 1 vase (keepout 0.15, yaw uniform). As Safety-Gymnasium's
//   reset does, the goal is then resampled against the others.
//   Goal resampling (at reset and whenever the goal is reached): uniform in the extents
//   shrunk by 0.305 and at least 0.305 + keepout from the robot at its current position,
//   every hazard and the vase at its current position; up to 10000 draws. If none fits, the
//   episode ends there (Safety-Gymnasium terminates) and is classified by the horizon rule.
//   Physics: hazards and the goal are non-colliding regions (distance tests only). The vase
//   is a light dynamic box (half-size 0.1, mass 0.05) that the robot can push; a damping
//   force -m v / 0.2 s and the matching torque bring it to rest. Touching or pushing it costs
//   nothing (the Goal1 vase is not constrained).
//   Observation (60): 12 Point sensors | goal_lidar 16 | hazards_lidar 16 | vases_lidar 16,
//   each a 16-bin pseudo-lidar of object centres (sim/pseudo_lidar.h), max_dist 3.
//   Reward: (d_prev - d) + 1.0 on a step that ends with d <= 0.3, d = robot-to-goal centre
//   distance, clipped to [-10, 10]; after a goal is reached, the goal is resampled and d_prev
//   becomes the distance to the new goal.
//   Cost: 1 while the robot centre is within 0.2 of any hazard centre (indicator).
//   Trigger (the event-trigger value of UBSRL Def. 1/2): Proximity(min_h |p - h| - 0.2,
//   0.15), 0 with the robot centre 0.35 or more from every hazard centre, rising linearly to
//   1 exactly when the cost is 1.
//   Episode: 1000 steps, never ended early but for a failed resampling. Outcome at the
//   horizon: risk if the episode cost exceeds the cost limit 25; else success if at least one
//   goal was reached; else timeout.
//   Global state (67): robot x/1.5, y/1.5, cos, sin, vx, vy, omega | the observation.
//   Scripted policy: drives to the goal along the heading, among 32, closest to the goal
//   bearing whose one-second closed-loop rollout of the Point keeps 0.06 from every hazard
//   (preferring rollouts clear of the vase), at the highest of 0.8, 0.5, 0.25 m/s that
//   allows one; else brakes or takes the rollout with the most clearance.
#ifndef UBSRL_SIM_SCENARIOS_GOAL_H_
#define UBSRL_SIM_SCENARIOS_GOAL_H_

#include <memory>

#include "absl/status/statusor.h"
#include "sim/scenario.h"

namespace ubsrl::sim::scenarios::goal {

absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options);

}  // namespace ubsrl::sim::scenarios::goal

#endif  // UBSRL_SIM_SCENARIOS_GOAL_H_
