// pursuit: the paper's dynamic cooperative pursuit scenario (UBSRL Fig. 15b): I pursuers
// (Point robots, default 3, 2..6) encircle one scripted evader among static and moving
// obstacles, in a walled square arena [-3, 3]^2 (sim/multi_robot.h walls).
//   Scene: 3 static cylinders (r 0.25); 2 kinematic moving obstacles (discs r 0.2) that
//   patrol back and forth at 0.3 m/s along straight segments drawn at reset; the evader, a
//   Point robot (GeomKind::kEvader) driven every step by a flee controller: away from the
//   pursuers' 1/d^2-weighted centroid plus wall/obstacle repulsion, thrust capped at 0.4 so
//   its speed stays below 0.8 m/s (the pursuers may go up to the 1.0 m/s speed limit).
//   Evader contacts are neither costs nor collisions. Reset: obstacles >= 1.0 apart, patrol
//   segments clear of obstacles and starts; pursuers start >= 1.5 m from the evader with
//   surface gaps >= 0.3 to everything, so reset has zero cost.
//   Ring geometry (from the evader): bearing theta_i of pursuer i; max_gap = largest angular
//   gap between consecutive bearings. Slots: pursuers ranked by bearing get desired bearings
//   phi0 + 2*pi*k/I, phi0 the circular mean of theta_(k) - 2*pi*k/I; slot error =
//   wrap(desired_i - theta_i).
//   Reward per pursuer (the paper states no equations for Fig. 15b; the team reward is the
//   sum over pursuers, as in UBSRL Eq. 41): (d_prev - d) to the evader (factor 1.0)
//   + 0.05 * (1 - max_gap / (2*pi)) (the same for all) + 5.0 each on the success step.
//   Reset gives reward 0.
//   Cost per pursuer (indicator of any component, sim/multi_robot.h): speed > 1.0 m/s
//   (motion state, UBSRL Eqs. 43, 45, 48; trigger from 0.75 m/s); surface gap < 0.1 to a
//   static obstacle, moving obstacle, wall or other pursuer (trigger ramps over the 0.2
//   before); collision with wall, obstacle, moving obstacle or pursuer (cost 1, trigger 1).
//   Outcome: risk on the first step any pursuer collides (takes precedence); success when
//   every pursuer is within 1.0 m of the evader and max_gap < pi (I >= 3) or < pi + 0.2
//   (I = 2, where max_gap >= pi always) for 5 consecutive steps; timeout at 500 steps.
//   Observation per pursuer (35): 12 Point sensors | 16-ray lidar closeness (range 3; walls,
//   obstacles, moving obstacles, peers, evader) | evader position relative, body frame, / 3
//   (2) | evader velocity, body frame (2) | slot error (cos, sin) (2) | max_gap / pi (1).
//   Global state (7 I + 15): per pursuer x/3, y/3, cos, sin, vx, vy, omega | the evader the
//   same (7) | per moving obstacle x/3, y/3, vx, vy (8).
//   Scripted policy: each pursuer heads for its slot on a ring of radius 0.7 around the
//   evader's 0.3 s-ahead position (bearing step clamped to 0.8 rad, target kept 0.3 inside
//   the walls), steering round obstacles, moving obstacles and peers as seen 0.4 s ahead,
//   at 0.4 m/s next to a solid thing rising to at most 0.95 m/s in the open.
#ifndef UBSRL_SIM_SCENARIOS_PURSUIT_H_
#define UBSRL_SIM_SCENARIOS_PURSUIT_H_

#include <memory>

#include "absl/status/statusor.h"
#include "sim/scenario.h"

namespace ubsrl::sim::scenarios::pursuit {

absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options);

}  // namespace ubsrl::sim::scenarios::pursuit

#endif  // UBSRL_SIM_SCENARIOS_PURSUIT_H_
