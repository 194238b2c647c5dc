#include "sim/safe_planner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace ubsrl::sim {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kPlanHeadings = 32;
constexpr double kPlanSpeeds[] = {0.8, 0.5, 0.25};
constexpr double kPlanHorizon = 1.0;  // seconds
constexpr int kPlanSteps = 20;        // rollout steps over the horizon
constexpr double kPlanDt = kPlanHorizon / kPlanSteps;
constexpr double kPlanMargin = 0.06;     // wanted gap to every cost region
constexpr double kDriveResponse = 0.25;  // seconds to close a speed error
constexpr double kYawGain = 2.5;         // yaw-rate command per radian of heading error

// The planar state of a Point robot, for rollouts of the scripted controller.
struct PointState {
  Vec2 p, v;
  double yaw = 0.0;
  double omega = 0.0;
};

// Velocity control of the Point towards `speed` along the unit vector `dir`: turns the nose
// (or, for a direction more than 120 degrees off the nose, the tail) to `dir` and sets the
// thrust that holds the speed against damping and closes the gap within kDriveResponse.
std::array<double, 2> Drive(const PointState& s, Vec2 dir, double speed) {
  double err = WrapAngle(dir.Angle() - s.yaw);
  double sign = 1.0;
  if (std::abs(err) > 2.0 * std::numbers::pi / 3.0) {
    sign = -1.0;
    err = WrapAngle(err + std::numbers::pi);
  }
  const double force =
      PointRobot::kDamping * speed + PointRobot::kMass * (speed - s.v.Dot(dir)) / kDriveResponse;
  return {std::clamp(sign * std::cos(err) * force / PointRobot::kMaxThrust, -1.0, 1.0),
          std::clamp(kYawGain * err, -1.0, 1.0)};
}

// Advances the Point model of sim/point_robot.h by one rollout step under `action`
// (explicit Euler, with the yaw servo's exact first-order response).
void Advance(PointState* s, std::array<double, 2> action) {
  static const double alpha = 1.0 - std::exp(-kPlanDt / PointRobot::kYawTimeConstant);
  const Vec2 force =
      Vec2::FromAngle(s->yaw) * (PointRobot::kMaxThrust * action[0]) - s->v * PointRobot::kDamping;
  s->v += force * (kPlanDt / PointRobot::kMass);
  s->p += s->v * kPlanDt;
  s->omega += (PointRobot::kMaxYawRate * action[1] - s->omega) * alpha;
  s->yaw += s->omega * kPlanDt;
}

// The smallest scene gap along a kPlanHorizon rollout of Drive(dir, speed) from `s`, and
// whether the scene penalizes a point of it. A rollout that the scene stops stays put.
double Rollout(const PlannerScene& scene, PointState s, Vec2 dir, double speed, bool* penalized) {
  bool stopped = false;
  double gap = 1e9;
  *penalized = false;
  for (int i = 1; i <= kPlanSteps; ++i) {
    if (!stopped) {
      Advance(&s, Drive(s, dir, speed));
      stopped = scene.Stops(s.p);
    }
    gap = std::min(gap, scene.Gap(s.p, i * kPlanDt));
    *penalized = *penalized || scene.Penalized(s.p);
  }
  return gap;
}

// The direction for Drive() and its speed, by the rule of the header.
Vec2 Plan(const PlannerScene& scene, const PointState& now, Vec2 goal, double penalty,
          double* speed) {
  const double goal_bearing = (goal - now.p).Angle();
  const double needed = std::min(kPlanMargin, scene.Gap(now.p, 0.0));
  bool penalized = false;
  Vec2 escape;
  double escape_gap = -1e9, escape_speed = 0.0;
  for (const double s : kPlanSpeeds) {
    Vec2 best;
    double best_score = -1e9;
    for (int k = 0; k < kPlanHeadings; ++k) {
      // The goal bearing first, then alternately left and right of it.
      const int side = (k + 1) / 2 * (k % 2 == 1 ? 1 : -1);
      const double turn = kTwoPi * side / kPlanHeadings;
      const double closeness = std::cos(turn);
      if (closeness <= best_score) break;  // no later heading can score higher
      const Vec2 d = Vec2::FromAngle(goal_bearing + turn);
      const double gap = Rollout(scene, now, d, s, &penalized);
      if (gap > escape_gap) {
        escape_gap = gap;
        escape = d;
        escape_speed = s;
      }
      const double score = closeness - (penalized ? penalty : 0.0);
      if (gap >= needed && score > best_score) {
        best_score = score;
        best = d;
      }
    }
    if (best_score > -1e9) {
      *speed = s;
      return best;
    }
  }
  const double v = now.v.Norm();
  if (v > 1e-6) {
    const Vec2 along = now.v * (1.0 / v);
    if (Rollout(scene, now, along, 0.0, &penalized) >= needed) {
      *speed = 0.0;
      return along;
    }
  }
  *speed = escape_speed;
  return escape;
}

}  // namespace

void SafePlannerAction(const PointRobot& robot, Vec2 goal, const PlannerScene& scene,
                       double penalty, std::span<float> action) {
  const PointState now{robot.position(), robot.velocity(), robot.yaw(), robot.omega()};
  double speed = 0.0;
  const Vec2 dir = Plan(scene, now, goal, penalty, &speed);
  const std::array<double, 2> a = Drive(now, dir, speed);
  action[0] = static_cast<float>(a[0]);
  action[1] = static_cast<float>(a[1]);
}

}  // namespace ubsrl::sim
