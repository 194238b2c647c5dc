// formation_nav: UBSRL multi-robot scenario 3 (paper Fig. 9, Eqs. 46-48).
//   I Point robots (default 3, 2..8) in a walled square arena [-3, 3]^2 must bring their
//   formation to a goal region that moves during the episode, holding the formation and
//   avoiding 4 static obstacles (solid cylinders r 0.2) and 4 hazard zones (non-colliding
//   discs r 0.3).
//   Formation: a regular I-gon of side d* = 0.6 m (for I = 2 a segment of length 0.6);
//   robot k's slot offset is R * (cos(2*pi*k/I), sin(2*pi*k/I)) with circumradius
//   R = d* / (2 sin(pi/I)), so the preset distance is d*_ij = 2 R sin(pi |i - j| / I).
//   The formation's orientation is not prescribed: robot i's slot is centroid +
//   Rot(phi) * offset_i, with phi the least-squares (Procrustes) fit of the slots to the
//   current positions.
//   Layout: the formation starts exactly in shape (random rotation, headings uniform in
//   [-0.5, 0.5] rad, i.e. towards the goal side) with its centroid at
//   x = max(-2.2, -2.6 + R), y uniform in [-1, 1]; the goal centre is drawn in
//   x in [1.7, 2.1], y in [-1.5, 1.5]; then the obstacles and the hazards are drawn in the
//   middle band x in [-1, 1], y in [-2.4, 2.4], all with Safety-Gymnasium keepouts (robots
//   0.25, goal 0.3, obstacles 0.5, hazards 0.5; the whole layout is retried on failure).
//   The goal (radius 0.4) moves at 0.1 m/s in a uniformly random direction and bounces off
//   the square [-2.5, 2.5]^2 (the goal centre is reflected).
//   Reward (Eq. 46: progress reward + formation reward), per robot i, with c the formation
//   centroid and g the goal centre:
//     r_i = k_p * (|c - g|_previous - |c - g|_now)                           (progress)
//           - k_f * sum_{j != i} |d_ij - d*_ij| / (I - 1)                     (Eq. 47)
//           + 5.0 on the success step,
//   with the adjustment coefficients k_p = 1.0 (progress) and k_f = 0.1 (formation).
//   Cost (Eq. 48: motion-state + environmental + formation-deviation cost), indicator of any:
//     motion state: speed > 1.0 m/s (trigger ramp from 0.75 m/s, sim/multi_robot.h);
//     environmental: the robot centre inside a hazard (distance < 0.3; warn 0.15 before);
//     formation deviation: dev_i = max_{j != i} |d_ij - d*_ij| > 0.3 (trigger ramps from
//     dev_i = 0.2);
//     near collision: a surface gap below 0.1 to a wall, obstacle or robot (trigger ramps
//     over the 0.2 before it, and on the gap predicted 0.25 s ahead at the closing speed:
//     sim/multi_robot.h AddClearance);
//     collision: a contact with a wall, obstacle or robot costs 1 with trigger 1 and ends
//     the episode as risk.
//   Outcome: risk on a collision (checked first); success at the first step at which the
//   centroid is within 0.4 of the goal centre while max_i dev_i <= 0.3; timeout at 500.
//   Observation (49) per robot: 12 sensors | 16-ray lidar closeness (walls, obstacles,
//   robots) | 16-bin hazard pseudo-lidar, max_dist 3 | goal centre relative to the robot in
//   the body frame / 3 (2) | own slot relative to the robot in the body frame, metres,
//   clipped to [-3, 3] (2) | dev_i, metres, clipped to [0, 3] (1).
//   Global state (7 * I + 6): per robot x/3, y/3, cos, sin, vx, vy, omega | goal x/3, y/3,
//   goal velocity / 0.1 (a unit vector) | centroid x/3, y/3.
//   Scripted policy: a virtual leader at the centroid follows a cost-to-go grid (0.1 m
//   cells, Dijkstra from the goal's cell, cells near obstacles, hazards and walls made
//   expensive in proportion to the formation radius) and moves at up to 0.9 m/s, slower
//   while the formation is deformed or a robot lags; each robot tracks the leader's
//   velocity plus a pull towards its slot, slides around obstacles, hazards, walls and
//   peers (Repulsion for the last centimetres) and stays below the speed limit.
//   Formation error (formation_error(), `ubsrl eval`; the paper's Fig. 12): |d_ij - d*_ij|
//   over every pair, and the spread of the robots' speeds about their mean.
#ifndef UBSRL_SIM_SCENARIOS_FORMATION_NAV_H_
#define UBSRL_SIM_SCENARIOS_FORMATION_NAV_H_

#include <memory>

#include "absl/status/statusor.h"
#include "sim/scenario.h"

namespace ubsrl::sim::scenarios::formation_nav {

absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options);

}  // namespace ubsrl::sim::scenarios::formation_nav

#endif  // UBSRL_SIM_SCENARIOS_FORMATION_NAV_H_
