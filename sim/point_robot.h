// The Safety-Gymnasium "Point" robot, planar (reference/safe-rl-anchors.md §1.1): a disc of
// radius 0.1 driven by a forward force along its heading (action 0) and a yaw-rate command
// (action 1), both in [-1, 1]. Our units: mass 1 kg, thrust up to 4 N, linear damping
// 2 N s/m (terminal speed 2 m/s, time constant 0.5 s), yaw-rate command up to 4 rad/s
// tracked by a first-order servo with a 0.1 s time constant.
//
// Sensors (12 numbers, the Point's layout): accelerometer (body frame, clipped to +-10,
// z = 9.81 as MuJoCo reports gravity), velocimeter (body frame), gyro (0, 0, omega), magnetometer
// (the world field (0, -0.5, 0) in the body frame, which encodes heading).
#ifndef UBSRL_SIM_POINT_ROBOT_H_
#define UBSRL_SIM_POINT_ROBOT_H_

#include <span>

#include "sim/world.h"

namespace ubsrl::sim {

class PointRobot {
 public:
  static constexpr double kRadius = 0.1;
  static constexpr double kMass = 1.0;
  static constexpr double kMaxThrust = 4.0;
  static constexpr double kDamping = 2.0;
  static constexpr double kMaxYawRate = 4.0;
  static constexpr double kYawTimeConstant = 0.1;
  static constexpr int kSensorDim = 12;
  static constexpr double kMaxAccelerometer = 10.0;  // m/s^2, per body axis

  // Adds the robot's body to `world` as GeomKind `kind` number `index`.
  PointRobot(World* world, int index, GeomKind kind = GeomKind::kRobot);

  World::BodyId body() const { return body_; }
  // Places the robot at rest.
  void Reset(Vec2 position, double yaw);
  // Applies thrust, damping and the yaw servo for the coming world step. `action` has two
  // entries; they are clipped to [-1, 1] and NaN counts as 0.
  void ApplyAction(std::span<const float> action);
  // Call after the world step: updates the acceleration estimate.
  void AfterStep();
  // Writes kSensorDim floats.
  void WriteSensors(std::span<float> out) const;

  Vec2 position() const { return world_->BodyPosition(body_); }
  double yaw() const { return world_->BodyYaw(body_); }
  Vec2 velocity() const { return world_->BodyVelocity(body_); }
  double omega() const { return world_->BodyOmega(body_); }
  double speed() const { return velocity().Norm(); }

 private:
  World* world_;
  World::BodyId body_;
  Vec2 last_velocity_;
  Vec2 acceleration_;
};

// Clips an action entry to [-1, 1]; non-finite values become 0.
float ClipAction(float a);

}  // namespace ubsrl::sim

#endif  // UBSRL_SIM_POINT_ROBOT_H_
