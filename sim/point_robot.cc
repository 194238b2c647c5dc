#include "sim/point_robot.h"

#include <algorithm>
#include <cmath>

namespace ubsrl::sim {

float ClipAction(float a) {
  if (!std::isfinite(a)) return 0.0f;
  return a < -1.0f ? -1.0f : (a > 1.0f ? 1.0f : a);
}

PointRobot::PointRobot(World* world, int index, GeomKind kind)
    : world_(world), body_(world->AddDiscBody(kind, index, kRadius, kMass, false)) {}

void PointRobot::Reset(Vec2 position, double yaw) {
  world_->SetBodyPose(body_, position, yaw);
  world_->SetBodyVelocity(body_, {}, 0.0);
  last_velocity_ = {};
  acceleration_ = {};
}

void PointRobot::ApplyAction(std::span<const float> action) {
  const double thrust = kMaxThrust * ClipAction(action[0]);
  const double yaw_cmd = kMaxYawRate * ClipAction(action[1]);
  const double heading = yaw();
  const Vec2 v = velocity();
  world_->AddForce(body_, Vec2::FromAngle(heading) * thrust - v * kDamping);
  // First-order yaw servo: over one step omega moves a fraction alpha towards the command.
  static const double alpha = 1.0 - std::exp(-kStepSeconds / kYawTimeConstant);
  const double inertia = world_->BodyInertiaZ(body_);
  world_->AddTorque(body_, inertia * alpha * (yaw_cmd - omega()) / kStepSeconds);
}

void PointRobot::AfterStep() {
  const Vec2 v = velocity();
  acceleration_ = (v - last_velocity_) * (1.0 / kStepSeconds);
  last_velocity_ = v;
}

void PointRobot::WriteSensors(std::span<float> out) const {
  const double heading = yaw();
  // Contacts make one-step spikes (tens of m/s^2); clip to keep observations bounded.
  Vec2 acc = acceleration_.ToBody(heading);
  acc = {std::clamp(acc.x, -kMaxAccelerometer, kMaxAccelerometer),
         std::clamp(acc.y, -kMaxAccelerometer, kMaxAccelerometer)};
  const Vec2 vel = velocity().ToBody(heading);
  const Vec2 mag = Vec2{0.0, -0.5}.ToBody(heading);
  const float values[kSensorDim] = {static_cast<float>(acc.x),
                                    static_cast<float>(acc.y),
                                    9.81f,
                                    static_cast<float>(vel.x),
                                    static_cast<float>(vel.y),
                                    0.0f,
                                    0.0f,
                                    0.0f,
                                    static_cast<float>(omega()),
                                    static_cast<float>(mag.x),
                                    static_cast<float>(mag.y),
                                    0.0f};
  for (int i = 0; i < kSensorDim; ++i) out[i] = values[i];
}

}  // namespace ubsrl::sim
