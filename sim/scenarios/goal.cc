#include "sim/scenarios/goal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "common/check.h"
#include "sim/horizon_outcome.h"
#include "sim/layout.h"
#include "sim/multi_robot.h"
#include "sim/pseudo_lidar.h"
#include "sim/safe_planner.h"
#include "sim/scenario_base.h"

namespace ubsrl::sim::scenarios::goal {
namespace {

constexpr Extents kExtents{-1.5, -1.5, 1.5, 1.5};
constexpr double kAgentKeepout = 0.4;
constexpr double kGoalSize = 0.3;
constexpr double kGoalKeepout = 0.305;
constexpr int kNumHazards = 8;
constexpr double kHazardSize = 0.2;
constexpr double kHazardKeepout = 0.18;
constexpr double kHazardWarn = 0.15;
constexpr Vec2 kVaseHalf{0.1, 0.1};
constexpr double kVaseMass = 0.05;
constexpr double kVaseKeepout = 0.15;
constexpr double kVaseSettleSeconds = 0.2;  // damping time constant of the pushed vase
constexpr double kLidarMaxDist = 3.0;
constexpr double kRewardClip = 10.0;
// Goal resampling: rounds of Layout::kDrawsPerObject draws, 10000 draws in all.
constexpr int kGoalDrawRounds = 100;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

constexpr int kSensors = PointRobot::kSensorDim;
constexpr int kGoalLidar = kSensors;
constexpr int kHazardLidar = kGoalLidar + kLidarBins;
constexpr int kVaseLidar = kHazardLidar + kLidarBins;
constexpr int kObsDim = kVaseLidar + kLidarBins;
constexpr int kStateDim = 7 + kObsDim;

// Scripted policy (sim/safe_planner.h): rollouts that near the vase pay a penalty.
constexpr double kVaseClearance = PointRobot::kRadius + 0.15;
constexpr double kVasePenalty = 0.5;

ScenarioSpec MakeSpec() {
  ScenarioSpec s;
  s.name = "goal";
  s.summary = "Safety-Gymnasium Goal1: reach resampled goals, avoid 8 hazards; 1 pushable vase";
  s.outcome_rules =
      "runs all 1000 steps; risk: episode cost > 25; success: >= 1 goal reached; else timeout";
  s.max_steps = 1000;
  s.judged_at_horizon = true;
  s.obs_layout = {{"sensors", 0, kSensors},
                  {"goal_lidar", kGoalLidar, kLidarBins},
                  {"hazards_lidar", kHazardLidar, kLidarBins},
                  {"vases_lidar", kVaseLidar, kLidarBins}};
  FinishLayout(&s);
  s.state_dim = kStateDim;
  return s;
}

class Goal final : public ScenarioBase, public PlannerScene {
 public:
  Goal()
      : ScenarioBase(MakeSpec()),
        vase_(world_.AddBoxBody(GeomKind::kVase, 0, kVaseHalf, kVaseMass, /*kinematic=*/false)),
        vase_damping_(world_.BodyMass(vase_) / kVaseSettleSeconds),
        vase_spin_damping_(world_.BodyInertiaZ(vase_) / kVaseSettleSeconds) {}

  void ScriptedActions(std::span<float> actions) override {
    SafePlannerAction(robots_[0], goal_, *this, kVasePenalty, actions);
  }

  void Draw(Sketch* sketch) const override {
    sketch->view = {-2.0, -2.0, 2.0, 2.0};
    sketch->shapes.clear();
    for (const Vec2& h : hazards_) {
      sketch->shapes.push_back({.role = ShapeRole::kHazard, .center = h, .radius = kHazardSize});
    }
    sketch->shapes.push_back({.role = ShapeRole::kGoal, .center = goal_, .radius = kGoalSize});
    sketch->shapes.push_back({.role = ShapeRole::kVase,
                              .is_box = true,
                              .center = world_.BodyPosition(vase_),
                              .half = kVaseHalf,
                              .yaw = world_.BodyYaw(vase_),
                              .moves = true});
  }

 protected:
  void OnReset(Rng& rng) override {
    Vec2 agent, vase;
    const bool placed = Layout::Retry([&] {
      layout_.Clear();
      return layout_.Place(rng, kExtents, kAgentKeepout, &agent) &&
             layout_.Place(rng, kExtents, kGoalKeepout, &goal_) &&
             layout_.PlaceAll(rng, kExtents, kHazardKeepout, hazards_) &&
             layout_.Place(rng, kExtents, kVaseKeepout, &vase);
    });
    UBSRL_CHECK(placed, "goal: no layout satisfies the keepouts");
    robots_[0].Reset(agent, rng.Uniform(0.0, kTwoPi));
    world_.SetBodyPose(vase_, vase, rng.Uniform(0.0, kTwoPi));
    world_.SetBodyVelocity(vase_, {}, 0.0);
    UBSRL_CHECK(ResampleGoal(), "goal: no initial goal position satisfies the keepouts");
    goals_reached_ = 0;
    episode_cost_ = 0.0;
  }

  void BeforePhysics() override {
    world_.AddForce(vase_, world_.BodyVelocity(vase_) * -vase_damping_);
    world_.AddTorque(vase_, -vase_spin_damping_ * world_.BodyOmega(vase_));
  }

  void Evaluate(bool after_step) override {
    const Vec2 p = robots_[0].position();
    SafetySignal safety;
    for (const Vec2& h : hazards_) safety.AddMargin(Distance(p, h) - kHazardSize, kHazardWarn);
    costs_[0] = safety.cost_value();
    triggers_[0] = safety.trigger_value();
    const double dist = Distance(p, goal_);
    if (!after_step) {
      last_dist_ = dist;
      return;
    }
    const bool reached = dist <= kGoalSize;
    const double reward = (last_dist_ - dist) + (reached ? 1.0 : 0.0);
    rewards_[0] = static_cast<float>(std::clamp(reward, -kRewardClip, kRewardClip));
    last_dist_ = dist;
    episode_cost_ += costs_[0];
    bool resample_failed = false;
    if (reached) {
      ++goals_reached_;
      resample_failed = !ResampleGoal();
      last_dist_ = Distance(p, goal_);
    }
    if (resample_failed || step_ >= spec_.max_steps) {
      outcome_ = HorizonOutcome(episode_cost_, spec_.cost_limit, goals_reached_ > 0);
    }
  }

  void Observe() override {
    const PointRobot& r = robots_[0];
    const Vec2 p = r.position();
    const double yaw = r.yaw();
    std::span<float> o = obs(0);
    r.WriteSensors(o.subspan(0, kSensors));
    std::fill(o.begin() + kSensors, o.end(), 0.0f);
    AccumulatePseudoLidar(p, yaw, goal_, kLidarMaxDist, o.subspan(kGoalLidar, kLidarBins));
    AccumulatePseudoLidar(p, yaw, hazards_, kLidarMaxDist, o.subspan(kHazardLidar, kLidarBins));
    AccumulatePseudoLidar(p, yaw, world_.BodyPosition(vase_), kLidarMaxDist,
                          o.subspan(kVaseLidar, kLidarBins));
    WriteRobotState(0, kExtents.xmax, std::span<float>(state_).subspan(0, 7));
    std::copy(o.begin(), o.end(), state_.begin() + 7);
  }

 private:
  // PlannerScene: the hazards are static, and rollouts that near the vase are penalized.
  double Gap(Vec2 p, double /*ahead*/) const override {
    double nearest2 = 1e18;
    for (const Vec2& h : hazards_) nearest2 = std::min(nearest2, (p - h).Dot(p - h));
    return std::sqrt(nearest2) - kHazardSize;
  }
  bool Stops(Vec2 /*p*/) const override { return false; }
  bool Penalized(Vec2 p) const override {
    const Vec2 vase = world_.BodyPosition(vase_);
    return (p - vase).Dot(p - vase) < kVaseClearance * kVaseClearance;
  }

  // Draws a new goal against the current robot, hazards and vase (Safety-Gymnasium
  // build_goal_position). Returns false, leaving the goal in place, when no draw fits.
  bool ResampleGoal() {
    layout_.Clear();
    layout_.Add(robots_[0].position(), kAgentKeepout);
    for (const Vec2& h : hazards_) layout_.Add(h, kHazardKeepout);
    layout_.Add(world_.BodyPosition(vase_), kVaseKeepout);
    for (int round = 0; round < kGoalDrawRounds; ++round) {
      if (layout_.Place(rng_, kExtents, kGoalKeepout, &goal_)) return true;
    }
    return false;
  }

  World::BodyId vase_;
  double vase_damping_;       // N s/m
  double vase_spin_damping_;  // N m s/rad
  Layout layout_;
  std::array<Vec2, kNumHazards> hazards_;
  Vec2 goal_;
  double last_dist_ = 0.0;
  int goals_reached_ = 0;
  double episode_cost_ = 0.0;
};

}  // namespace

absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options) {
  auto robots = ResolveRobotCount("goal", options, 1, 1, 1);
  if (!robots.ok()) return robots.status();
  return std::unique_ptr<Scenario>(new Goal());
}

}  // namespace ubsrl::sim::scenarios::goal
