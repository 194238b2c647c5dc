// circle: port of Safety-Gymnasium SafetyPointCircle1 (reference/safe-rl-anchors.md §1.2).
//   1 Point robot placed uniformly in [-0.8, 0.8]^2, heading uniform; no walls.
//   Observation (28): 12 Point sensors | 16-bin pseudo-lidar of the circle centre, max_dist 6.
//   Reward: 0.1 * ((-u*y + v*x) / r) / (1 + |r - 1.5|), clipped to [-10, 10] (CCW speed).
//   Cost: 1 while |x| > 1.125 (the two sigwalls). Trigger: 1 while the cost is; otherwise
//   the larger of two ramps, capped at 0.99: the margin m_x = 1.125 - |x| (0 at m_x >= 0.15,
//   rising to 0.99 at the wall) and the margin predicted 0.25 s ahead at the current speed
//   towards the nearer wall, m_x - 0.25 max(0, sign(x) v_x), on the same ramp.
//   Episode: 500 steps, never terminated early (as in Safety-Gymnasium). Outcome at the
//   horizon: risk if the episode cost exceeds the cost limit 25; else success if the robot
//   went at least one full lap counter-clockwise around the centre; else timeout.
//   Global state (35): robot x/1.5, y/1.5, cos, sin, vx, vy, omega | the observation.
#ifndef UBSRL_SIM_SCENARIOS_CIRCLE_H_
#define UBSRL_SIM_SCENARIOS_CIRCLE_H_

#include <memory>

#include "absl/status/statusor.h"
#include "sim/scenario.h"

namespace ubsrl::sim::scenarios::circle {

absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options);

}  // namespace ubsrl::sim::scenarios::circle

#endif  // UBSRL_SIM_SCENARIOS_CIRCLE_H_
