#include "sim/pseudo_lidar.h"

#include <array>
#include <catch2/catch.hpp>
#include <numbers>

namespace ubsrl::sim {

TEST_CASE("a point straight ahead fills bin 0 and aliases into bin 15", "[lidar]") {
  std::array<float, kLidarBins> out{};
  AccumulatePseudoLidar({0, 0}, 0.0, Vec2{1.0, 0.0}, 3.0, out);
  CHECK(out[0] == Approx(2.0 / 3.0));
  // angle 0 sits at the start of bin 0: alias = 0, so the previous bin gets the full value.
  CHECK(out[15] == Approx(2.0 / 3.0));
  CHECK(out[1] == 0.0f);
  for (int b = 2; b < 15; ++b) CHECK(out[b] == 0.0f);
}

TEST_CASE("bins run counter-clockwise in the robot frame with linear aliasing", "[lidar]") {
  std::array<float, kLidarBins> out{};
  const double bin = 2 * std::numbers::pi / kLidarBins;
  // Robot at (1, 1) facing +y; a point at bearing 4.25 bins to its left in the robot frame.
  const double yaw = std::numbers::pi / 2;
  const double bearing = 4.25 * bin;
  const Vec2 p = Vec2{1, 1} + Vec2::FromAngle(yaw + bearing) * 1.5;
  AccumulatePseudoLidar({1, 1}, yaw, p, 3.0, out);
  CHECK(out[4] == Approx(0.5));
  CHECK(out[5] == Approx(0.25 * 0.5));
  CHECK(out[3] == Approx(0.75 * 0.5));
}

TEST_CASE("beyond max_dist reads zero and the nearest object wins a bin", "[lidar]") {
  std::array<float, kLidarBins> out{};
  const Vec2 pts[] = {{4.0, 0.1}, {2.0, 0.05}, {1.0, 0.02}};
  AccumulatePseudoLidar({0, 0}, 0.0, std::span<const Vec2>(pts), 3.0, out);
  CHECK(out[0] == Approx((3.0 - Vec2{1.0, 0.02}.Norm()) / 3.0));
  std::array<float, kLidarBins> far{};
  AccumulatePseudoLidar({0, 0}, 0.0, Vec2{3.5, 0.0}, 3.0, far);
  for (float v : far) CHECK(v == 0.0f);
}

}  // namespace ubsrl::sim
