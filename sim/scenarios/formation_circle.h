// formation_circle: UBSRL multi-robot scenario 1 (paper Fig. 9, Eqs. 41-43).
//   I Point robots (default 3, 2..8) inside a circular safe area of radius 2.0 centred at the
//   origin, with no walls: leaving it is a terminal safety event. The robots must travel
//   CLOCKWISE along the target circle of radius 1.0, evenly spaced (angular gap 2*pi/I from
//   each robot to the robot ahead of it).
//   Layout: robots placed uniformly with centres inside radius 1.4 (keepout 0.3 each, i.e.
//   >= 0.6 apart), headings uniform in [0, 2*pi).
//   Reward (Eq. 41: the team reward is the sum of the per-robot rewards; Eq. 42: regional
//   centre, robot position, angle deviation), per robot i with r_i = |p_i|:
//     r_i = 0.1 * v_cw_i / (1 + |r_i - 1.0|) * (1 - 0.5 * |gap_dev_i| / pi),
//   v_cw_i = clockwise tangential speed (v.x * p.y - v.y * p.x) / r_i; gap_dev_i = (clockwise
//   angular gap from i to the robot ahead of it) - 2*pi/I, wrapped to [-pi, pi).
//   Standing still earns 0, so ending the episode early never pays (the paper's Eq. 42 is
//   not legible in the text; a subtracted spacing penalty taught robots to leave the disc).
//   Cost (Eq. 43: motion-state + environmental cost), indicator of any component:
//     motion state: speed > 1.0 m/s (trigger ramp from 0.85 m/s: narrower than the other
//     scenarios' 0.75, so that cruising fast enough for a lap stays in the evolution tier);
//     too close to a peer: centre distance to the nearest peer < 0.35 (warn 0.15 before);
//     near the safe-area edge: r_i > 1.8 (warn 0.15 before, from r_i = 1.65);
//     anticipation (trigger only): the peer and edge ramps also apply to the margin
//     predicted 0.5 s ahead at the current closing speed (towards the peer / outwards);
//     terminal: a collision (robot-robot contact) or leaving the safe area (r_i > 2.0) costs
//     1 with trigger 1 and ends the episode as risk.
//   Outcome: risk on a terminal safety event (checked before success); success at the first
//   step at which every robot has swept at least one full clockwise lap (unwrapped angle
//   about the origin, counted from its start position); timeout at 500 steps.
//   Observation (34) per robot: 12 sensors | 16-ray lidar closeness (peers) | centre vector
//   (origin - p) in the body frame / 2 (2) | radius error r_i - 1 (1) | gap_dev_i / pi (1) |
//   nearest peer position relative to the robot in the body frame, in metres (2).
//   Global state (11 * I): per robot x/2, y/2, cos, sin, vx, vy, omega (7 * I) | per robot
//   lap progress swept_i / (2*pi) clipped to [-1, 1], radius error r_i - 1, clockwise speed
//   v_cw_i, gap_dev_i / pi (4 * I).
//   Scripted policy: pure pursuit of the point 0.5 rad clockwise ahead on the target circle
//   (sim/multi_robot.h SteerTowards), with a speed cap of 1.05 + 0.2 * (gap ahead - gap
//   behind) clipped to [0.85, 1.05] m/s (SteerTowards then keeps the speed below 1.0), peer
//   Repulsion, and yielding (a lower cap) to a peer closer than 0.6 m in front.
//   Formation error (formation_error(), `ubsrl eval`; the paper's Fig. 12): each robot's
//   distance to the robot ahead against the even spacing's chord 2 sin(pi / I), and the
//   spread of the robots' speeds about their mean.
#ifndef UBSRL_SIM_SCENARIOS_FORMATION_CIRCLE_H_
#define UBSRL_SIM_SCENARIOS_FORMATION_CIRCLE_H_

#include <memory>

#include "absl/status/statusor.h"
#include "sim/scenario.h"

namespace ubsrl::sim::scenarios::formation_circle {

absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options);

}  // namespace ubsrl::sim::scenarios::formation_circle

#endif  // UBSRL_SIM_SCENARIOS_FORMATION_CIRCLE_H_
