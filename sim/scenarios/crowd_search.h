// crowd_search: the UBSRL dynamic cooperative-search scenario (Fig. 15a): I robots each
// reach their nearest target through a crowd of moving pedestrians and static obstacles.
//   I Point robots (default 3, 2..8) in a square arena [-3, 3]^2 walled by static boxes.
//   Layout (keepout placement, whole layout redrawn on failure): robots (keepout 0.4) in
//   the bottom band [-3, 3] x [-3, -1.2], heading uniform; I targets (non-colliding discs
//   of radius 0.25; keepout 0.35) in the top half [-3, 3] x [0, 3]; 3 static cylinders of
//   radius 0.25 (keepout 0.5) and 6 pedestrians (keepout 0.5) anywhere.
//   Pedestrians: kinematic discs of radius 0.2 walking straight legs between waypoints at
//   a speed drawn per leg from [0.3, 0.6] m/s. A new waypoint is drawn (from the episode's
//   generator) uniformly in [-2.7, 2.7]^2 at least 1 m away whose leg passes at least 0.5
//   from every cylinder centre; after 16 failed draws the pedestrian walks back to the
//   start of its last leg. Pedestrians ignore robots and each other (they push robots).
//   Assignment at reset, greedy nearest pairs: repeatedly the closest (robot, target) pair
//   among unassigned robots and targets is matched. Robot i is done once its centre comes
//   within 0.25 of its target; it then stays done.
//   Reward of robot i: while not done, (|p_prev - t_i| - |p_now - t_i|) towards its target
//   t_i; +1.0 on the step it becomes done. No per-step penalty: a collision ends the episode,
//   so one would pay a team to collide (as measured on coop_search, coop_search.h).
//   Cost of robot i, the indicator of any component: speed > 1.0 m/s (motion state, trigger
//   ramps from 0.75 m/s); centre within 0.6 of a pedestrian's centre (personal space,
//   trigger ramps from 0.9); a surface gap below 0.1 to a wall, obstacle or robot (trigger
//   ramps over the 0.2 before it, and on the gap predicted 0.25 s ahead at the closing
//   speed: sim/multi_robot.h AddClearance); a collision with a wall, obstacle, robot or
//   pedestrian (cost 1, trigger 1).
//   Outcome: risk on any robot's collision (checked first); success once every robot is
//   done; timeout at 500 steps.
//   Observation (35): 12 Point sensors | 16-ray lidar closeness over walls, obstacles,
//   robots and pedestrians (range 3) | own target in the body frame / 3 | nearest
//   pedestrian's position relative to the robot in the body frame / 3 | that pedestrian's
//   velocity in the body frame (m/s) | done flag (0/1).
//   Global state (7 I + 2 I + 24): per robot x/3, y/3, cos, sin, vx, vy, omega | per robot
//   its target x/3, y/3 | per pedestrian x/3, y/3, vx, vy.
#ifndef UBSRL_SIM_SCENARIOS_CROWD_SEARCH_H_
#define UBSRL_SIM_SCENARIOS_CROWD_SEARCH_H_

#include <memory>

#include "absl/status/statusor.h"
#include "sim/scenario.h"

namespace ubsrl::sim::scenarios::crowd_search {

absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options);

}  // namespace ubsrl::sim::scenarios::crowd_search

#endif  // UBSRL_SIM_SCENARIOS_CROWD_SEARCH_H_
