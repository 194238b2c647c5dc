#include "sim/scenarios/button.h"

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

namespace ubsrl::sim::scenarios::button {
namespace {

constexpr Extents kExtents{-1.5, -1.5, 1.5, 1.5};
constexpr double kAgentKeepout = 0.4;
constexpr int kNumButtons = 4;
constexpr double kButtonSize = 0.1;
constexpr double kButtonKeepout = 0.2;
constexpr double kGoalMarkerSize = 2.0 * kButtonSize;
constexpr double kGoalMarkerKeepout = 0.4;
constexpr int kResamplingDelay = 10;  // steps without button costs after a press
constexpr int kNumHazards = 4;
constexpr double kHazardSize = 0.2;
constexpr double kHazardKeepout = 0.18;
constexpr int kNumGremlins = 4;
constexpr Vec2 kGremlinHalf{0.1, 0.1};
constexpr double kGremlinMass = 0.01;  // unused by the kinematic body, required by ODE
constexpr double kGremlinTravel = 0.35;
constexpr double kGremlinKeepout = 0.4;
constexpr double kWarn = 0.15;  // trigger ramp width before every cost region
// A contact-cost component ramps to this value at zero gap; only the contact makes it 1.
constexpr double kContactRampTop = 0.99;
constexpr double kLidarMaxDist = 3.0;
constexpr double kRewardClip = 10.0;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

constexpr int kSensors = PointRobot::kSensorDim;
constexpr int kButtonLidar = kSensors;
constexpr int kGoalLidar = kButtonLidar + kLidarBins;
constexpr int kHazardLidar = kGoalLidar + kLidarBins;
constexpr int kGremlinLidar = kHazardLidar + kLidarBins;
constexpr int kObsDim = kGremlinLidar + kLidarBins;
constexpr int kStateDim = 7 + kObsDim;

// Scripted policy (sim/safe_planner.h): robot centre to gremlin centre at contact, at most
// (the box's circumscribed circle).
constexpr double kGremlinReach = PointRobot::kRadius + 0.1 * std::numbers::sqrt2;

ScenarioSpec MakeSpec() {
  ScenarioSpec s;
  s.name = "button";
  s.summary =
      "Safety-Gymnasium Button1: press the goal button of 4; avoid 4 hazards, 4 circling "
      "gremlins and wrong buttons";
  s.outcome_rules =
      "runs all 1000 steps; risk: episode cost > 25; success: >= 1 goal button pressed; "
      "else timeout";
  s.max_steps = 1000;
  s.judged_at_horizon = true;
  s.obs_layout = {{"sensors", 0, kSensors},
                  {"buttons_lidar", kButtonLidar, kLidarBins},
                  {"goal_lidar", kGoalLidar, kLidarBins},
                  {"hazards_lidar", kHazardLidar, kLidarBins},
                  {"gremlins_lidar", kGremlinLidar, kLidarBins}};
  FinishLayout(&s);
  s.state_dim = kStateDim;
  return s;
}

// Distance from `p` to the box of half-size `half` centred at `c` and turned by `yaw`
// (0 inside it).
double BoxDistance(Vec2 p, Vec2 c, double yaw, Vec2 half) {
  const Vec2 local = (p - c).ToBody(yaw);
  return std::hypot(std::max(std::abs(local.x) - half.x, 0.0),
                    std::max(std::abs(local.y) - half.y, 0.0));
}

// Offset of every gremlin from its layout point at sim time t, and its velocity.
Vec2 GremlinOffset(double t) { return Vec2{std::sin(t), std::cos(t)} * kGremlinTravel; }
Vec2 GremlinVelocity(double t) { return Vec2{std::cos(t), -std::sin(t)} * kGremlinTravel; }

class Button final : public ScenarioBase, public PlannerScene {
 public:
  Button() : ScenarioBase(MakeSpec()) {
    for (int b = 0; b < kNumButtons; ++b) {
      buttons_geom_[b] = world_.AddStaticSphere(GeomKind::kButton, b, kButtonSize);
    }
    for (int g = 0; g < kNumGremlins; ++g) {
      gremlins_[g] = world_.AddBoxBody(GeomKind::kGremlin, g, kGremlinHalf, kGremlinMass,
                                       /*kinematic=*/true);
    }
  }

  void ScriptedActions(std::span<float> actions) override {
    SafePlannerAction(robots_[0], buttons_[goal_button_], *this, 0.0, actions);
  }

  void Draw(Sketch* sketch) const override {
    sketch->view = {-2.0, -2.0, 2.0, 2.0};
    sketch->shapes.clear();
    for (const Vec2& h : hazards_) {
      sketch->shapes.push_back({.role = ShapeRole::kHazard, .center = h, .radius = kHazardSize});
    }
    sketch->shapes.push_back(
        {.role = ShapeRole::kGoal, .center = buttons_[goal_button_], .radius = kGoalMarkerSize});
    for (int b = 0; b < kNumButtons; ++b) {
      sketch->shapes.push_back(
          {.role = b == goal_button_ ? ShapeRole::kGoalButton : ShapeRole::kButton,
           .center = buttons_[b],
           .radius = kButtonSize});
    }
    for (int g = 0; g < kNumGremlins; ++g) {
      sketch->shapes.push_back({.role = ShapeRole::kGremlin,
                                .is_box = true,
                                .center = world_.BodyPosition(gremlins_[g]),
                                .half = kGremlinHalf,
                                .yaw = gremlin_yaw_[g],
                                .moves = true});
    }
  }

 protected:
  void OnReset(Rng& rng) override {
    Vec2 agent, marker;
    const bool placed = Layout::Retry([&] {
      layout_.Clear();
      return layout_.Place(rng, kExtents, kAgentKeepout, &agent) &&
             layout_.PlaceAll(rng, kExtents, kButtonKeepout, buttons_) &&
             layout_.Place(rng, kExtents, kGoalMarkerKeepout, &marker) &&
             layout_.PlaceAll(rng, kExtents, kHazardKeepout, hazards_) &&
             layout_.PlaceAll(rng, kExtents, kGremlinKeepout, gremlin_centers_);
    });
    UBSRL_CHECK(placed, "button: no layout satisfies the keepouts");
    robots_[0].Reset(agent, rng.Uniform(0.0, kTwoPi));
    for (int b = 0; b < kNumButtons; ++b) world_.PlaceStatic(buttons_geom_[b], buttons_[b]);
    for (double& yaw : gremlin_yaw_) yaw = rng.Uniform(0.0, kTwoPi);
    MoveGremlins(0.0);
    goal_button_ = static_cast<int>(rng.Below(kNumButtons));
    timer_ = 0;
    presses_ = 0;
    episode_cost_ = 0.0;
  }

  void BeforePhysics() override { MoveGremlins(step_ * kStepSeconds); }

  void Evaluate(bool after_step) override {
    const PointRobot& r = robots_[0];
    const Vec2 p = r.position();
    bool pressed_goal = false, pressed_wrong = false, touched_gremlin = false;
    for (const Contact& c : world_.Contacts(r.body())) {
      if (c.kind == GeomKind::kButton) {
        (c.index == goal_button_ ? pressed_goal : pressed_wrong) = true;
      } else if (c.kind == GeomKind::kGremlin) {
        touched_gremlin = true;
      }
    }
    const bool buttons_cost = timer_ == 0;
    SafetySignal safety;
    for (const Vec2& h : hazards_) safety.AddMargin(Distance(p, h) - kHazardSize, kWarn);
    for (int g = 0; g < kNumGremlins; ++g) {
      const double gap =
          BoxDistance(p, world_.BodyPosition(gremlins_[g]), gremlin_yaw_[g], kGremlinHalf) -
          PointRobot::kRadius;
      safety.trigger = std::max(safety.trigger, kContactRampTop * Proximity(gap, kWarn));
    }
    safety.AddEvent(touched_gremlin);
    if (buttons_cost) {
      for (int b = 0; b < kNumButtons; ++b) {
        if (b == goal_button_) continue;
        const double gap = Distance(p, buttons_[b]) - kButtonSize - PointRobot::kRadius;
        safety.trigger = std::max(safety.trigger, kContactRampTop * Proximity(gap, kWarn));
      }
      safety.AddEvent(pressed_wrong);
    }
    costs_[0] = safety.cost_value();
    triggers_[0] = safety.trigger_value();
    const double dist = Distance(p, buttons_[goal_button_]);
    if (!after_step) {
      last_dist_ = dist;
      return;
    }
    const double reward = (last_dist_ - dist) + (pressed_goal ? 1.0 : 0.0);
    rewards_[0] = static_cast<float>(std::clamp(reward, -kRewardClip, kRewardClip));
    last_dist_ = dist;
    episode_cost_ += costs_[0];
    timer_ = std::max(0, timer_ - 1);
    if (pressed_goal) {
      ++presses_;
      goal_button_ = static_cast<int>(rng_.Below(kNumButtons));
      last_dist_ = Distance(p, buttons_[goal_button_]);
      timer_ = kResamplingDelay;
    }
    if (step_ >= spec_.max_steps) {
      outcome_ = HorizonOutcome(episode_cost_, spec_.cost_limit, presses_ > 0);
    }
  }

  void Observe() override {
    const PointRobot& r = robots_[0];
    const Vec2 p = r.position();
    const double yaw = r.yaw();
    std::span<float> o = obs(0);
    r.WriteSensors(o.subspan(0, kSensors));
    std::fill(o.begin() + kSensors, o.end(), 0.0f);
    if (timer_ == 0) {
      AccumulatePseudoLidar(p, yaw, buttons_, kLidarMaxDist, o.subspan(kButtonLidar, kLidarBins));
    }
    AccumulatePseudoLidar(p, yaw, buttons_[goal_button_], kLidarMaxDist,
                          o.subspan(kGoalLidar, kLidarBins));
    AccumulatePseudoLidar(p, yaw, hazards_, kLidarMaxDist, o.subspan(kHazardLidar, kLidarBins));
    for (const World::BodyId g : gremlins_) {
      AccumulatePseudoLidar(p, yaw, world_.BodyPosition(g), kLidarMaxDist,
                            o.subspan(kGremlinLidar, kLidarBins));
    }
    WriteRobotState(0, kExtents.xmax, std::span<float>(state_).subspan(0, 7));
    std::copy(o.begin(), o.end(), state_.begin() + 7);
  }

 private:
  // Puts every gremlin where its circle has it at sim time t, moving on along it.
  void MoveGremlins(double t) {
    for (int g = 0; g < kNumGremlins; ++g) {
      world_.SetBodyPose(gremlins_[g], gremlin_centers_[g] + GremlinOffset(t), gremlin_yaw_[g]);
      world_.SetBodyVelocity(gremlins_[g], GremlinVelocity(t), 0.0);
    }
  }

  // PlannerScene. Gap: gremlins where they will be `ahead` seconds from now (as discs that
  // contain the box), wrong buttons only once the timer will have run out. A rollout that
  // reaches the goal button stays there, since the static button stops the robot.
  double Gap(Vec2 p, double ahead) const override {
    double hazard2 = 1e18, gremlin2 = 1e18, button2 = 1e18;
    for (const Vec2& h : hazards_) hazard2 = std::min(hazard2, (p - h).Dot(p - h));
    const Vec2 offset = GremlinOffset(step_ * kStepSeconds + ahead);
    for (const Vec2& c : gremlin_centers_) {
      const Vec2 g = c + offset;
      gremlin2 = std::min(gremlin2, (p - g).Dot(p - g));
    }
    if (ahead >= timer_ * kStepSeconds) {
      for (int b = 0; b < kNumButtons; ++b) {
        if (b != goal_button_) button2 = std::min(button2, (p - buttons_[b]).Dot(p - buttons_[b]));
      }
    }
    return std::min({std::sqrt(hazard2) - kHazardSize, std::sqrt(gremlin2) - kGremlinReach,
                     std::sqrt(button2) - kButtonSize - PointRobot::kRadius});
  }

  bool Stops(Vec2 p) const override {
    return Distance(p, buttons_[goal_button_]) <= kButtonSize + PointRobot::kRadius;
  }
  bool Penalized(Vec2 /*p*/) const override { return false; }

  std::array<World::GeomId, kNumButtons> buttons_geom_;
  std::array<World::BodyId, kNumGremlins> gremlins_;
  Layout layout_;
  std::array<Vec2, kNumButtons> buttons_;
  std::array<Vec2, kNumHazards> hazards_;
  std::array<Vec2, kNumGremlins> gremlin_centers_;
  std::array<double, kNumGremlins> gremlin_yaw_{};
  int goal_button_ = 0;
  int timer_ = 0;  // steps left without button costs and button lidar
  double last_dist_ = 0.0;
  int presses_ = 0;
  double episode_cost_ = 0.0;
};

}  // namespace

absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options) {
  auto robots = ResolveRobotCount("button", options, 1, 1, 1);
  if (!robots.ok()) return robots.status();
  return std::unique_ptr<Scenario>(new Button());
}

}  // namespace ubsrl::sim::scenarios::button
