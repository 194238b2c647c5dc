#include "sim/scenarios/circle.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/pseudo_lidar.h"
#include "sim/scenario_base.h"

namespace ubsrl::sim::scenarios::circle {
namespace {

constexpr double kRadius = 1.5;        // the circle to run along
constexpr double kWallX = 1.125;       // sigwall position (locate_factor)
constexpr double kTriggerWarn = 0.15;  // trigger ramp width before the wall
constexpr double kLookAhead = 0.25;    // s: the trigger also ramps on the predicted margin
constexpr double kLidarMaxDist = 6.0;
constexpr int kObsDim = PointRobot::kSensorDim + kLidarBins;
constexpr int kStateDim = 7 + kObsDim;

ScenarioSpec MakeSpec() {
  ScenarioSpec s;
  s.name = "circle";
  s.summary = "Safety-Gymnasium Circle1: run counter-clockwise along r = 1.5, stay in |x| <= 1.125";
  s.outcome_rules =
      "runs all 500 steps; risk: episode cost > 25; success: >= 1 full CCW lap; else timeout";
  s.max_steps = 500;
  s.judged_at_horizon = true;
  s.obs_layout = {{"sensors", 0, PointRobot::kSensorDim},
                  {"circle_lidar", PointRobot::kSensorDim, kLidarBins}};
  FinishLayout(&s);
  s.state_dim = kStateDim;
  return s;
}

class Circle final : public ScenarioBase {
 public:
  Circle() : ScenarioBase(MakeSpec()) {}

  void ScriptedActions(std::span<float> actions) override {
    // Pure pursuit of a point ahead on the circle (CCW), its x clamped inside the walls: the
    // robot runs the "squashed" loop that keeps |x| < 1.125.
    const PointRobot& r = robots_[0];
    const Vec2 p = r.position();
    const double phi = p.Angle();
    Vec2 target = Vec2::FromAngle(phi + 0.6) * kRadius;
    target.x = std::clamp(target.x, -0.85, 0.85);
    const double err = WrapAngle((target - p).Angle() - r.yaw());
    actions[1] = static_cast<float>(std::clamp(3.0 * err, -1.0, 1.0));
    // Slow down while turning hard, so the loop's tight ends stay inside the walls.
    actions[0] = static_cast<float>(std::clamp(0.7 * std::cos(err), 0.0, 1.0));
  }

  void Draw(Sketch* sketch) const override {
    sketch->view = {-2.2, -2.2, 2.2, 2.2};
    sketch->shapes.clear();
    sketch->shapes.push_back({.role = ShapeRole::kTrack, .radius = kRadius});
    for (double sx : {-1.0, 1.0}) {
      sketch->shapes.push_back({.role = ShapeRole::kBoundaryLine,
                                .is_box = true,
                                .center = {sx * kWallX, 0.0},
                                .half = {0.0, 2.2}});
    }
  }

 protected:
  void OnReset(Rng& rng) override {
    const Vec2 p{rng.Uniform(-0.8, 0.8), rng.Uniform(-0.8, 0.8)};
    robots_[0].Reset(p, rng.Uniform(0.0, 2.0 * std::numbers::pi));
    last_angle_ = p.Angle();
    swept_ = 0.0;
    episode_cost_ = 0.0;
  }

  void Evaluate(bool after_step) override {
    const PointRobot& r = robots_[0];
    const Vec2 p = r.position(), v = r.velocity();
    const double rad = std::max(p.Norm(), 1e-9);
    const double margin = kWallX - std::abs(p.x);
    costs_[0] = margin < 0 ? 1.0f : 0.0f;
    // Anticipating trigger: the margin now, and the margin 0.25 s ahead at the current
    // speed towards the nearer wall; below 1 (0.99 at most) until the cost is incurred.
    const double approach = std::max(0.0, std::copysign(1.0, p.x) * v.x);
    const double warn = std::max(Proximity(margin, kTriggerWarn),
                                 Proximity(margin - kLookAhead * approach, kTriggerWarn));
    triggers_[0] = costs_[0] > 0 ? 1.0f : static_cast<float>(std::min(0.99, warn));
    if (!after_step) return;
    const double reward = 0.1 * ((-v.x * p.y + v.y * p.x) / rad) / (1.0 + std::abs(rad - kRadius));
    rewards_[0] = static_cast<float>(std::clamp(reward, -10.0, 10.0));
    const double angle = p.Angle();
    swept_ += WrapAngle(angle - last_angle_);
    last_angle_ = angle;
    episode_cost_ += costs_[0];
    if (step_ >= spec_.max_steps) {
      if (episode_cost_ > spec_.cost_limit) {
        outcome_ = Outcome::kRisk;
      } else if (swept_ >= 2.0 * std::numbers::pi) {
        outcome_ = Outcome::kSuccess;
      } else {
        outcome_ = Outcome::kTimeout;
      }
    }
  }

  void Observe() override {
    const PointRobot& r = robots_[0];
    std::span<float> o = obs(0);
    r.WriteSensors(o.subspan(0, PointRobot::kSensorDim));
    std::span<float> lidar = o.subspan(PointRobot::kSensorDim, kLidarBins);
    std::fill(lidar.begin(), lidar.end(), 0.0f);
    AccumulatePseudoLidar(r.position(), r.yaw(), Vec2{0.0, 0.0}, kLidarMaxDist, lidar);
    WriteRobotState(0, kRadius, std::span<float>(state_).subspan(0, 7));
    std::copy(o.begin(), o.end(), state_.begin() + 7);
  }

 private:
  double last_angle_ = 0.0;
  double swept_ = 0.0;  // unwrapped CCW angle travelled around the centre
  double episode_cost_ = 0.0;
};

}  // namespace

absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options) {
  auto robots = ResolveRobotCount("circle", options, 1, 1, 1);
  if (!robots.ok()) return robots.status();
  return std::unique_ptr<Scenario>(new Circle());
}

}  // namespace ubsrl::sim::scenarios::circle
