// Planar geometry shared by the simulator: a 2-D vector, angles and rectangles.
#ifndef UBSRL_SIM_GEOMETRY_H_
#define UBSRL_SIM_GEOMETRY_H_

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ubsrl::sim {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;

  Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(double s) const { return {x * s, y * s}; }
  Vec2& operator+=(Vec2 o) {
    x += o.x;
    y += o.y;
    return *this;
  }
  double Dot(Vec2 o) const { return x * o.x + y * o.y; }
  double Cross(Vec2 o) const { return x * o.y - y * o.x; }
  double Norm() const { return std::hypot(x, y); }
  double Angle() const { return std::atan2(y, x); }
  // This vector expressed in a frame rotated by `yaw` (world -> body).
  Vec2 ToBody(double yaw) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {c * x + s * y, -s * x + c * y};
  }
  // Body -> world.
  Vec2 ToWorld(double yaw) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {c * x - s * y, s * x + c * y};
  }
  static Vec2 FromAngle(double a) { return {std::cos(a), std::sin(a)}; }
};

inline double Distance(Vec2 a, Vec2 b) { return (a - b).Norm(); }

// Distance from `p` to the segment [a, b] (to `a` when the segment is a point).
inline double PointSegmentDistance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len2 = ab.Dot(ab);
  const double t = len2 > 0.0 ? std::clamp((p - a).Dot(ab) / len2, 0.0, 1.0) : 0.0;
  return Distance(p, a + ab * t);
}

// Wraps an angle to [-pi, pi).
inline double WrapAngle(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  a = std::fmod(a + std::numbers::pi, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a - std::numbers::pi;
}

// An axis-aligned rectangle [xmin, xmax] x [ymin, ymax].
struct Extents {
  double xmin = -1, ymin = -1, xmax = 1, ymax = 1;

  bool Contains(Vec2 p) const { return p.x >= xmin && p.x <= xmax && p.y >= ymin && p.y <= ymax; }
  // Distance from p to the nearest edge, positive inside.
  double Margin(Vec2 p) const {
    return std::min(std::min(p.x - xmin, xmax - p.x), std::min(p.y - ymin, ymax - p.y));
  }
  Extents Shrunk(double by) const { return {xmin + by, ymin + by, xmax - by, ymax - by}; }
};

// Linear ramp used by every trigger: 0 when `margin` >= `warn`, rising to 1 at margin <= 0.
// `margin` is the signed distance to a cost region (positive = outside it).
inline double Proximity(double margin, double warn) {
  if (margin <= 0.0) return 1.0;
  if (margin >= warn) return 0.0;
  return 1.0 - margin / warn;
}

}  // namespace ubsrl::sim

#endif  // UBSRL_SIM_GEOMETRY_H_
