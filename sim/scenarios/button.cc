#include "sim/scenarios/button.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "common/check.h"
#include "sim/layout.h"
#include "sim/multi_robot.h"
#include "sim/pseudo_lidar.h"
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

// Scripted policy: a sampling planner (Plan()) over closed-loop rollouts of the Point.
constexpr int kPlanHeadings = 32;
constexpr double kPlanSpeeds[] = {0.8, 0.5, 0.25};
constexpr double kPlanHorizon = 1.0;  // seconds
constexpr int kPlanSteps = 20;        // rollout steps over the horizon
constexpr double kPlanDt = kPlanHorizon / kPlanSteps;
constexpr double kDriveResponse = 0.25;  // seconds to close a speed error
constexpr double kYawGain = 2.5;         // yaw-rate command per radian of heading error
constexpr double kPlanMargin = 0.06;     // wanted gap to every cost region
// Robot centre to gremlin centre at contact, at most (the box's circumscribed circle).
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

class Button final : public ScenarioBase {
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
    const PointRobot& r = robots_[0];
    const PointState now{r.position(), r.velocity(), r.yaw(), r.omega()};
    double speed = 0.0;
    const Vec2 dir = Plan(now, &speed);
    const std::array<double, 2> a = Drive(now, dir, speed);
    actions[0] = static_cast<float>(a[0]);
    actions[1] = static_cast<float>(a[1]);
  }

  void Draw(Sketch* sketch) const override {
    sketch->view = {-2.0, -2.0, 2.0, 2.0};
    sketch->shapes.clear();
    for (const Vec2& h : hazards_) {
      Shape s;
      s.role = ShapeRole::kHazard;
      s.center = h;
      s.radius = kHazardSize;
      sketch->shapes.push_back(s);
    }
    Shape marker;
    marker.role = ShapeRole::kGoal;
    marker.center = buttons_[goal_button_];
    marker.radius = kGoalMarkerSize;
    sketch->shapes.push_back(marker);
    for (int b = 0; b < kNumButtons; ++b) {
      Shape s;
      s.role = b == goal_button_ ? ShapeRole::kGoalButton : ShapeRole::kButton;
      s.center = buttons_[b];
      s.radius = kButtonSize;
      sketch->shapes.push_back(s);
    }
    for (int g = 0; g < kNumGremlins; ++g) {
      Shape s;
      s.role = ShapeRole::kGremlin;
      s.is_box = true;
      s.center = world_.BodyPosition(gremlins_[g]);
      s.half = kGremlinHalf;
      s.yaw = gremlin_yaw_[g];
      s.moves = true;
      sketch->shapes.push_back(s);
    }
  }

 protected:
  void OnReset(Rng& rng) override {
    Vec2 agent, marker;
    bool placed = false;
    for (int attempt = 0; attempt < Layout::kLayoutAttempts && !placed; ++attempt) {
      layout_.Clear();
      placed = layout_.Place(rng, kExtents, kAgentKeepout, &agent);
      for (int b = 0; placed && b < kNumButtons; ++b) {
        placed = layout_.Place(rng, kExtents, kButtonKeepout, &buttons_[b]);
      }
      placed = placed && layout_.Place(rng, kExtents, kGoalMarkerKeepout, &marker);
      for (int h = 0; placed && h < kNumHazards; ++h) {
        placed = layout_.Place(rng, kExtents, kHazardKeepout, &hazards_[h]);
      }
      for (int g = 0; placed && g < kNumGremlins; ++g) {
        placed = layout_.Place(rng, kExtents, kGremlinKeepout, &gremlin_centers_[g]);
      }
    }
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
      if (episode_cost_ > spec_.cost_limit) {
        outcome_ = Outcome::kRisk;
      } else if (presses_ > 0) {
        outcome_ = Outcome::kSuccess;
      } else {
        outcome_ = Outcome::kTimeout;
      }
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

  // Smallest gap between the robot centre at `p` and a cost region `ahead` seconds from
  // now: gremlins where they will be then (as discs that contain the box), wrong buttons
  // only once the timer will have run out.
  double Gap(Vec2 p, double ahead) const {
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

  // The smallest Gap() along a kPlanHorizon rollout of Drive(dir, speed) from `s`. A rollout
  // that reaches the goal button stays there, since the static button stops the robot.
  double Rollout(PointState s, Vec2 dir, double speed) const {
    const Vec2 goal = buttons_[goal_button_];
    bool stopped = false;
    double gap = 1e9;
    for (int i = 1; i <= kPlanSteps; ++i) {
      if (!stopped) {
        Advance(&s, Drive(s, dir, speed));
        stopped = Distance(s.p, goal) <= kButtonSize + PointRobot::kRadius;
      }
      gap = std::min(gap, Gap(s.p, i * kPlanDt));
    }
    return gap;
  }

  // The direction for Drive(): among kPlanHeadings headings from the goal bearing round,
  // tried at each of kPlanSpeeds in turn, the one closest to the goal bearing whose rollout
  // keeps kPlanMargin from every cost region (or at least the gap the robot has now).
  // Failing that, braking along the current velocity if that is safe, else the heading and
  // speed whose rollout keeps the largest gap. Writes the speed.
  Vec2 Plan(const PointState& now, double* speed) const {
    const double goal_bearing = (buttons_[goal_button_] - now.p).Angle();
    const double needed = std::min(kPlanMargin, Gap(now.p, 0.0));
    Vec2 escape;
    double escape_gap = -1e9, escape_speed = 0.0;
    for (const double s : kPlanSpeeds) {
      for (int k = 0; k < kPlanHeadings; ++k) {
        // The goal bearing first, then alternately left and right of it.
        const int side = (k + 1) / 2 * (k % 2 == 1 ? 1 : -1);
        const double bearing = goal_bearing + kTwoPi * side / kPlanHeadings;
        const Vec2 d = Vec2::FromAngle(bearing);
        const double gap = Rollout(now, d, s);
        if (gap >= needed) {
          *speed = s;
          return d;
        }
        if (gap > escape_gap) {
          escape_gap = gap;
          escape = d;
          escape_speed = s;
        }
      }
    }
    const double v = now.v.Norm();
    if (v > 1e-6) {
      const Vec2 along = now.v * (1.0 / v);
      if (Rollout(now, along, 0.0) >= needed) {
        *speed = 0.0;
        return along;
      }
    }
    *speed = escape_speed;
    return escape;
  }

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
