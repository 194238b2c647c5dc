#include "sim/pseudo_lidar.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ubsrl::sim {

void AccumulatePseudoLidar(Vec2 robot, double yaw, Vec2 point, double max_dist,
                           std::span<float> out) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  const int n = static_cast<int>(out.size());
  const Vec2 z = (point - robot).ToBody(yaw);
  const double d = z.Norm();
  double angle = std::fmod(std::atan2(z.y, z.x), kTwoPi);
  if (angle < 0) angle += kTwoPi;
  const double bin_size = kTwoPi / n;
  int b = static_cast<int>(angle / bin_size);
  if (b >= n) b = n - 1;
  const float sensor = static_cast<float>(std::max(0.0, max_dist - d) / max_dist);
  out[b] = std::max(out[b], sensor);
  const float alias = static_cast<float>((angle - b * bin_size) / bin_size);
  const int next = (b + 1) % n;
  const int prev = (b - 1 + n) % n;
  out[next] = std::max(out[next], alias * sensor);
  out[prev] = std::max(out[prev], (1.0f - alias) * sensor);
}

void AccumulatePseudoLidar(Vec2 robot, double yaw, std::span<const Vec2> points, double max_dist,
                           std::span<float> out) {
  for (const Vec2& p : points) AccumulatePseudoLidar(robot, yaw, p, max_dist, out);
}

}  // namespace ubsrl::sim
