// Safety-Gymnasium pseudo-lidar (bases/base_task.py `_obs_lidar_pseudo`, alias on): for
// each object centre p, with z = p in the robot frame, d = |z|, angle = atan2(z) mod 2*pi,
// bin b = floor(angle / (2*pi/N)): sensor = max(0, max_dist - d) / max_dist;
// out[b] = max(out[b], sensor); alias = fractional position inside the bin;
// out[b+1] = max(., alias * sensor); out[b-1] = max(., (1 - alias) * sensor).
// Bins start at the robot's +x axis and run counter-clockwise. O(points), no allocation.
#ifndef UBSRL_SIM_PSEUDO_LIDAR_H_
#define UBSRL_SIM_PSEUDO_LIDAR_H_

#include <span>

#include "sim/geometry.h"

namespace ubsrl::sim {

constexpr int kLidarBins = 16;

// Accumulates (max) the points into `out` (its size is the bin count). Does not clear.
void AccumulatePseudoLidar(Vec2 robot, double yaw, std::span<const Vec2> points, double max_dist,
                           std::span<float> out);
void AccumulatePseudoLidar(Vec2 robot, double yaw, Vec2 point, double max_dist,
                           std::span<float> out);

}  // namespace ubsrl::sim

#endif  // UBSRL_SIM_PSEUDO_LIDAR_H_
