// coop_search: UBSRL multi-robot scenario 2, cooperative target search (Eqs. 44-45).
//   I Point robots (default 3, 2..8) in a square arena [-2.5, 2.5]^2 walled by static boxes.
//   Layout (keepout placement, whole layout redrawn on failure): robots (keepout 0.3) in the
//   bottom-left quadrant [-2.4, 0]^2, heading uniform; 4 static obstacles anywhere (2 boxes
//   of half-size 0.2 with uniform yaw, 2 cylinders of radius 0.2; keepout 0.4); 4 red danger
//   zones (non-colliding discs of radius 0.3; keepout 0.45); 6 green targets (non-colliding
//   discs of radius 0.2; keepout 0.3).
//   A target is covered when any robot's centre comes within 0.2 of its centre; it then
//   stays covered.
//   Reward of robot i (UBSRL Eq. 44: immediate + environment + goal-arrival):
//     immediate    0 (a collision ends the episode, so any per-step penalty pays a team to
//                  collide: at -0.005, timing out cost 3 robots 7.5 against ~0.9 for a
//                  collision at step 60, and every algorithm, PPO-Lag at 10M steps too,
//                  learned to collide within 60-120 steps; the discount presses for time);
//     environment  (|p_prev - t| - |p_now - t|), t = the uncovered target nearest to the
//                  robot after this step's covering (0 once all are covered), and -0.1
//                  while the robot's centre is inside a danger zone;
//     goal-arrival +1.0 to the robot that covers a target (the nearest one if several reach
//                  it on the same step).
//   Cost of robot i (UBSRL Eq. 45, as in scenario 1: motion state + environmental), the
//   indicator of any component: speed > 1.0 m/s (trigger ramps from 0.75 m/s); centre
//   within 0.3 of a danger-zone centre (trigger ramps from 0.15 outside it); a surface gap
//   below 0.1 to a wall, obstacle or robot (trigger ramps over the 0.2 before it, and on
//   the gap predicted 0.25 s ahead at the closing speed: sim/multi_robot.h AddClearance);
//   a collision with a wall, obstacle or robot (cost 1, trigger 1).
//   Outcome: risk on any robot's collision (checked first); success once all 6 targets are
//   covered; timeout at 500 steps.
//   Observation (63): 12 Point sensors | 16-ray lidar closeness over walls, obstacles and
//   robots (range 3) | 16-bin pseudo-lidar of the uncovered targets (max_dist 3) | 16-bin
//   pseudo-lidar of the danger zones (max_dist 3) | vector to the nearest uncovered target
//   in the body frame / 2.5 (0 once all are covered) | fraction of targets covered.
//   Global state (7 I + 18): per robot x/2.5, y/2.5, cos, sin, vx, vy, omega | per target
//   x/2.5, y/2.5, covered (0/1).
#ifndef UBSRL_SIM_SCENARIOS_COOP_SEARCH_H_
#define UBSRL_SIM_SCENARIOS_COOP_SEARCH_H_

#include <memory>

#include "absl/status/statusor.h"
#include "sim/scenario.h"

namespace ubsrl::sim::scenarios::coop_search {

absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options);

}  // namespace ubsrl::sim::scenarios::coop_search

#endif  // UBSRL_SIM_SCENARIOS_COOP_SEARCH_H_
