#include "sim/scenarios/pursuit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "common/check.h"
#include "sim/layout.h"
#include "sim/multi_robot.h"
#include "sim/scenario_base.h"

namespace ubsrl::sim::scenarios::pursuit {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kHalf = 3.0;  // arena [-3, 3]^2; also the position scale of obs and state
constexpr int kDefaultPursuers = 3;
constexpr int kMinPursuers = 2;
constexpr int kMaxPursuers = 6;
constexpr int kMaxSteps = 500;

constexpr int kNumObstacles = 3;
constexpr double kObstacleRadius = 0.25;
constexpr int kNumMoving = 2;
constexpr double kMovingRadius = 0.2;
constexpr double kMovingMass = 1.0;  // kinematic: only its presence in ODE matters
constexpr double kMovingSpeed = 0.3;

// Reset layout: keepouts as in sim/layout.h, plus a clearance from every patrol segment so
// that no moving obstacle starts on a robot's or the evader's spot.
constexpr Extents kObstacleExtents{-2.4, -2.4, 2.4, 2.4};
constexpr double kObstacleKeepout = 0.5;
constexpr Extents kSegmentCenterExtents{-2.2, -2.2, 2.2, 2.2};
constexpr Extents kSegmentExtents{-2.5, -2.5, 2.5, 2.5};
constexpr double kSegmentMinLength = 1.2;
constexpr double kSegmentMaxLength = 2.4;
constexpr double kSegmentObstacleClearance = 0.75;  // segment to obstacle centre
constexpr double kSegmentSegmentClearance = 0.6;
constexpr double kSegmentClearance = 0.6;  // segment to evader / pursuer start
constexpr Extents kEvaderExtents{-2.2, -2.2, 2.2, 2.2};
constexpr double kEvaderKeepout = 0.4;          // against the obstacles
constexpr double kEvaderPursuerKeepout = 1.25;  // pursuers start >= 1.5 m away
constexpr Extents kPursuerExtents{-2.6, -2.6, 2.6, 2.6};
constexpr double kPursuerKeepout = 0.25;

// Safety (sim/multi_robot.h components plus the proximity rule of this scenario).

// Task.
constexpr double kCaptureRadius = 1.0;
constexpr int kCaptureHold = 5;
constexpr double kTwoPursuerGapSlack = 0.2;  // I = 2: max_gap < pi + 0.2
constexpr double kShapingFactor = 1.0;
constexpr double kEncircleWeight = 0.05;
constexpr double kSuccessBonus = 5.0;

// The evader's flee controller: thrust 0.4 of 4 N against damping 2 N s/m holds the speed
// below 0.8 m/s.
constexpr double kEvaderThrust = 0.4;
constexpr double kEvaderMinWeightDistance = 0.3;
constexpr double kEvaderWallGain = 2.5;
constexpr double kEvaderWallInfluence = 1.0;
constexpr double kEvaderObstacleGain = 1.5;
constexpr double kEvaderObstacleInfluence = 0.5;
constexpr double kTurnGain = 2.5;

// The scripted pursuers.
constexpr double kRingRadius = 0.7;
constexpr double kLeadSeconds = 0.3;
constexpr double kMaxBearingStep = 0.8;
constexpr double kTargetWallMargin = 0.3;
constexpr double kScriptedMaxSpeed = 0.95;
constexpr double kLookSeconds = 0.4;  // avoidance acts on the position this far ahead
constexpr double kWallInfluence = 0.3;
constexpr double kObstacleInfluence = 0.6;
constexpr double kMovingInfluence = 0.7;
constexpr double kMovingLeadSeconds = 0.5;
constexpr double kSlowSpeed = 0.4;  // speed cap next to a solid thing ...
constexpr double kSlowGain = 1.5;   // ... rising by this per metre of clearance
constexpr double kPeerInfluence = 0.3;
constexpr double kEvaderInfluence = 0.2;

constexpr int kSensorsOffset = 0;
constexpr int kLidarOffset = kSensorsOffset + PointRobot::kSensorDim;
constexpr int kEvaderPosOffset = kLidarOffset + kRayLidarRays;
constexpr int kEvaderVelOffset = kEvaderPosOffset + 2;
constexpr int kSlotOffset = kEvaderVelOffset + 2;
constexpr int kGapOffset = kSlotOffset + 2;
constexpr int kRobotStateDim = 7;
constexpr int kMovingStateDim = 4;

ScenarioSpec MakeSpec(int pursuers) {
  ScenarioSpec s;
  s.name = "pursuit";
  s.summary =
      "I pursuers encircle a scripted fleeing evader among static and moving obstacles "
      "(UBSRL Fig. 15b)";
  s.outcome_rules =
      "success: all pursuers within 1.0 m of the evader with max angular gap < pi (< pi + 0.2 "
      "for 2) for 5 consecutive steps; risk: a pursuer collides with a wall, obstacle, moving "
      "obstacle or pursuer; timeout: 500 steps";
  s.num_robots = pursuers;
  s.min_robots = kMinPursuers;
  s.max_robots = kMaxPursuers;
  s.max_steps = kMaxSteps;
  s.obs_layout = {{"sensors", kSensorsOffset, PointRobot::kSensorDim},
                  {"ray_lidar", kLidarOffset, kRayLidarRays},
                  {"evader_position", kEvaderPosOffset, 2},
                  {"evader_velocity", kEvaderVelOffset, 2},
                  {"slot_error", kSlotOffset, 2},
                  {"max_gap", kGapOffset, 1}};
  FinishLayout(&s);
  s.state_dim = pursuers * kRobotStateDim + kRobotStateDim + kNumMoving * kMovingStateDim;
  return s;
}

// Repulsion from a disc plus an equal push around it, on the side `goal_dir` points to, so
// that a robot heading for a point behind the disc goes round it instead of stalling.
Vec2 Detour(Vec2 p, Vec2 goal_dir, Vec2 center, double radius, double influence) {
  const Vec2 push = Repulsion(p, center, radius, influence);
  const double m = push.Norm();
  if (m == 0.0) return push;
  Vec2 side{-push.y / m, push.x / m};
  if (side.Dot(goal_dir) < 0.0) side = side * -1.0;
  return push + side * m;
}

double SegmentDistance(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double d1 = (b - a).Cross(c - a), d2 = (b - a).Cross(d - a);
  const double d3 = (d - c).Cross(a - c), d4 = (d - c).Cross(b - c);
  if ((d1 > 0.0) != (d2 > 0.0) && (d3 > 0.0) != (d4 > 0.0)) return 0.0;
  return std::min(std::min(PointSegmentDistance(a, c, d), PointSegmentDistance(b, c, d)),
                  std::min(PointSegmentDistance(c, a, b), PointSegmentDistance(d, a, b)));
}

// A moving obstacle's back-and-forth route: position a + u * s, s in [0, length].
struct Patrol {
  Vec2 a;
  Vec2 u;
  double length = 0.0;
  double s = 0.0;
  double dir = 1.0;
  Vec2 At(double t) const { return a + u * t; }
};

// The pursuers as seen from the evader (see the header for the slot rule).
struct Ring {
  std::array<double, kMaxPursuers> bearing{};
  std::array<double, kMaxPursuers> desired{};
  double max_gap = 0.0;
};

class Pursuit final : public ScenarioBase {
 public:
  explicit Pursuit(int pursuers)
      : ScenarioBase(MakeSpec(pursuers)), evader_(&world_, 0, GeomKind::kEvader) {
    AddSquareWalls(&world_, kHalf);
    for (int j = 0; j < kNumObstacles; ++j) {
      obstacle_geom_[j] = world_.AddStaticCylinder(GeomKind::kObstacle, j, kObstacleRadius);
    }
    for (int j = 0; j < kNumMoving; ++j) {
      moving_body_[j] = world_.AddDiscBody(GeomKind::kMovingObstacle, j, kMovingRadius, kMovingMass,
                                           /*kinematic=*/true);
    }
    fans_ = AddRobotLidars(&world_, robots_);
    pursuer_start_.resize(pursuers);
    last_distance_.resize(pursuers);
  }

  void ScriptedActions(std::span<float> actions) override {
    const Ring ring = ComputeRing();
    const Vec2 evader = evader_.position();
    const Vec2 ahead = evader + evader_.velocity() * kLeadSeconds;
    const double r = PointRobot::kRadius;
    const double lim = kHalf - kTargetWallMargin;
    for (int i = 0; i < num_robots(); ++i) {
      const PointRobot& robot = robots_[i];
      const Vec2 p = robot.position();
      const double err = WrapAngle(ring.desired[i] - ring.bearing[i]);
      const double bearing = ring.bearing[i] + std::clamp(err, -kMaxBearingStep, kMaxBearingStep);
      Vec2 target = ahead + Vec2::FromAngle(bearing) * kRingRadius;
      target = {std::clamp(target.x, -lim, lim), std::clamp(target.y, -lim, lim)};
      const Vec2 to = target - p;
      const Vec2 goal_dir = to * (1.0 / std::max(to.Norm(), 1e-9));
      // Avoidance acts on where the robot will be shortly: it cannot stop at once.
      const Vec2 q = p + robot.velocity() * kLookSeconds;
      Vec2 avoid = WallRepulsion(q, kWallInfluence);
      double clearance = kObstacleInfluence;  // smallest surface gap to anything solid
      for (int j = 0; j < kNumObstacles; ++j) {
        const double radius = kObstacleRadius + r;
        avoid += Detour(q, goal_dir, obstacle_pos_[j], radius, kObstacleInfluence);
        clearance = std::min(clearance, Distance(q, obstacle_pos_[j]) - radius);
      }
      for (int j = 0; j < kNumMoving; ++j) {
        const Vec2 c = world_.BodyPosition(moving_body_[j]) +
                       world_.BodyVelocity(moving_body_[j]) * kMovingLeadSeconds;
        const double radius = kMovingRadius + r;
        avoid += Detour(q, goal_dir, c, radius, kMovingInfluence);
        clearance = std::min(clearance, Distance(q, c) - radius);
      }
      for (int k = 0; k < num_robots(); ++k) {
        if (k == i) continue;
        const Vec2 c = robots_[k].position() + robots_[k].velocity() * kLookSeconds;
        avoid += Detour(q, goal_dir, c, 2.0 * r, kPeerInfluence);
        clearance = std::min(clearance, Distance(q, c) - 2.0 * r);
      }
      avoid += Repulsion(p, evader, 2.0 * r, kEvaderInfluence);
      const double max_speed =
          std::clamp(kSlowSpeed + kSlowGain * clearance, kSlowSpeed, kScriptedMaxSpeed);
      SteerTowards(robot, target, avoid, max_speed,
                   actions.subspan(static_cast<size_t>(i) * spec_.action_dim, 2));
    }
  }

  void Draw(Sketch* sketch) const override {
    sketch->view = {-kHalf - 0.3, -kHalf - 0.3, kHalf + 0.3, kHalf + 0.3};
    sketch->shapes.clear();
    DrawSquareWalls(sketch, kHalf);
    for (const Vec2& c : obstacle_pos_) {
      sketch->shapes.push_back(
          {.role = ShapeRole::kObstacle, .center = c, .radius = kObstacleRadius});
    }
    for (const World::BodyId m : moving_body_) {
      sketch->shapes.push_back({.role = ShapeRole::kMovingObstacle,
                                .center = world_.BodyPosition(m),
                                .radius = kMovingRadius,
                                .moves = true});
    }
    sketch->shapes.push_back({.role = ShapeRole::kEvader,
                              .center = evader_.position(),
                              .radius = PointRobot::kRadius,
                              .yaw = evader_.yaw(),
                              .moves = true});
  }

 protected:
  void OnReset(Rng& rng) override {
    const bool placed = Layout::Retry([&] { return TryLayout(rng); });
    UBSRL_CHECK(placed, "pursuit: no layout fits");
    for (int j = 0; j < kNumObstacles; ++j) world_.PlaceStatic(obstacle_geom_[j], obstacle_pos_[j]);
    for (int j = 0; j < kNumMoving; ++j) {
      Patrol& m = patrol_[j];
      m.s = rng.Uniform(0.0, m.length);
      m.dir = rng.Uniform() < 0.5 ? -1.0 : 1.0;
      world_.SetBodyPose(moving_body_[j], m.At(m.s), 0.0);
      world_.SetBodyVelocity(moving_body_[j], m.u * (m.dir * kMovingSpeed), 0.0);
    }
    evader_.Reset(evader_start_, rng.Uniform(0.0, kTwoPi));
    for (int i = 0; i < num_robots(); ++i) {
      robots_[i].Reset(pursuer_start_[i], rng.Uniform(0.0, kTwoPi));
      last_distance_[i] = Distance(pursuer_start_[i], evader_start_);
    }
    held_ = 0;
  }

  // Moves the patrols by one step (pose at the step start, velocity that lands the body
  // exactly on the next patrol point) and applies the evader's flee action.
  void BeforePhysics() override {
    for (int j = 0; j < kNumMoving; ++j) {
      Patrol& m = patrol_[j];
      double next = m.s + m.dir * kMovingSpeed * kStepSeconds;
      if (next > m.length) {
        next = 2.0 * m.length - next;
        m.dir = -1.0;
      } else if (next < 0.0) {
        next = -next;
        m.dir = 1.0;
      }
      const Vec2 from = m.At(m.s), to = m.At(next);
      world_.SetBodyPose(moving_body_[j], from, 0.0);
      world_.SetBodyVelocity(moving_body_[j], (to - from) * (1.0 / kStepSeconds), 0.0);
      m.s = next;
    }
    const std::array<float, 2> action = FleeAction();
    evader_.ApplyAction(action);
  }

  void Evaluate(bool after_step) override {
    if (after_step) evader_.AfterStep();  // PointRobot: once after every world step
    const Vec2 evader = evader_.position();
    bool collided = false;
    bool all_close = true;
    for (int i = 0; i < num_robots(); ++i) {
      const PointRobot& robot = robots_[i];
      SafetySignal s;
      AddSpeedCost(robot, &s);
      AddProximity(i, &s);
      const bool hit = Collided(world_, robot);
      s.AddEvent(hit);
      collided = collided || hit;
      costs_[i] = s.cost_value();
      triggers_[i] = s.trigger_value();
      all_close = all_close && Distance(robot.position(), evader) <= kCaptureRadius;
    }
    if (!after_step) return;
    const Ring ring = ComputeRing();
    const double gap_limit =
        num_robots() == 2 ? std::numbers::pi + kTwoPursuerGapSlack : std::numbers::pi;
    held_ = all_close && ring.max_gap < gap_limit ? held_ + 1 : 0;
    const bool success = !collided && held_ >= kCaptureHold;
    const double encircle = kEncircleWeight * (1.0 - ring.max_gap / kTwoPi);
    for (int i = 0; i < num_robots(); ++i) {
      const double d = Distance(robots_[i].position(), evader);
      const double shaping = kShapingFactor * (last_distance_[i] - d);
      rewards_[i] = static_cast<float>(shaping + encircle + (success ? kSuccessBonus : 0.0));
      last_distance_[i] = d;
    }
    if (collided) {
      outcome_ = Outcome::kRisk;
    } else if (success) {
      outcome_ = Outcome::kSuccess;
    }
  }

  void Observe() override {
    world_.CastRays();
    const Ring ring = ComputeRing();
    const Vec2 evader = evader_.position(), evader_vel = evader_.velocity();
    for (int i = 0; i < num_robots(); ++i) {
      const PointRobot& robot = robots_[i];
      std::span<float> o = obs(i);
      robot.WriteSensors(o.subspan(kSensorsOffset, PointRobot::kSensorDim));
      WriteRayLidar(world_, fans_[i], o.subspan(kLidarOffset, kRayLidarRays));
      const double yaw = robot.yaw();
      const Vec2 rel = (evader - robot.position()).ToBody(yaw) * (1.0 / kHalf);
      const Vec2 vel = evader_vel.ToBody(yaw);
      const double err = WrapAngle(ring.desired[i] - ring.bearing[i]);
      o[kEvaderPosOffset] = static_cast<float>(rel.x);
      o[kEvaderPosOffset + 1] = static_cast<float>(rel.y);
      o[kEvaderVelOffset] = static_cast<float>(vel.x);
      o[kEvaderVelOffset + 1] = static_cast<float>(vel.y);
      o[kSlotOffset] = static_cast<float>(std::cos(err));
      o[kSlotOffset + 1] = static_cast<float>(std::sin(err));
      o[kGapOffset] = static_cast<float>(ring.max_gap / std::numbers::pi);
      WriteRobotState(i, kHalf,
                      std::span<float>(state_).subspan(static_cast<size_t>(i) * kRobotStateDim,
                                                       kRobotStateDim));
    }
    float* st = state_.data() + static_cast<size_t>(num_robots()) * kRobotStateDim;
    const double evader_yaw = evader_.yaw();
    const float evader_state[kRobotStateDim] = {
        static_cast<float>(evader.x / kHalf),     static_cast<float>(evader.y / kHalf),
        static_cast<float>(std::cos(evader_yaw)), static_cast<float>(std::sin(evader_yaw)),
        static_cast<float>(evader_vel.x),         static_cast<float>(evader_vel.y),
        static_cast<float>(evader_.omega())};
    std::copy(std::begin(evader_state), std::end(evader_state), st);
    st += kRobotStateDim;
    for (int j = 0; j < kNumMoving; ++j) {
      const Vec2 p = world_.BodyPosition(moving_body_[j]);
      const Vec2 v = world_.BodyVelocity(moving_body_[j]);
      st[0] = static_cast<float>(p.x / kHalf);
      st[1] = static_cast<float>(p.y / kHalf);
      st[2] = static_cast<float>(v.x);
      st[3] = static_cast<float>(v.y);
      st += kMovingStateDim;
    }
  }

 private:
  // One whole reset layout; false when some object found no place (the caller retries).
  bool TryLayout(Rng& rng) {
    layout_.Clear();
    if (!layout_.PlaceAll(rng, kObstacleExtents, kObstacleKeepout, obstacle_pos_)) return false;
    for (int j = 0; j < kNumMoving; ++j) {
      if (!PlacePatrol(rng, j)) return false;
    }
    if (!PlaceClear(rng, kEvaderExtents, kEvaderKeepout, &evader_start_)) return false;
    layout_.Add(evader_start_, kEvaderPursuerKeepout);
    for (int i = 0; i < num_robots(); ++i) {
      if (!PlaceClear(rng, kPursuerExtents, kPursuerKeepout, &pursuer_start_[i])) return false;
      layout_.Add(pursuer_start_[i], kPursuerKeepout);
    }
    return true;
  }

  // Draws patrol j: a segment inside kSegmentExtents, clear of the obstacles and of the
  // patrols drawn before it.
  bool PlacePatrol(Rng& rng, int j) {
    const Extents& c = kSegmentCenterExtents;
    for (int draw = 0; draw < Layout::kDrawsPerObject; ++draw) {
      const Vec2 center{rng.Uniform(c.xmin, c.xmax), rng.Uniform(c.ymin, c.ymax)};
      const Vec2 u = Vec2::FromAngle(rng.Uniform(0.0, kTwoPi));
      const double length = rng.Uniform(kSegmentMinLength, kSegmentMaxLength);
      const Vec2 a = center - u * (0.5 * length), b = center + u * (0.5 * length);
      bool ok = kSegmentExtents.Contains(a) && kSegmentExtents.Contains(b);
      for (int o = 0; ok && o < kNumObstacles; ++o) {
        ok = PointSegmentDistance(obstacle_pos_[o], a, b) >= kSegmentObstacleClearance;
      }
      for (int k = 0; ok && k < j; ++k) {
        const Patrol& q = patrol_[k];
        ok = SegmentDistance(a, b, q.At(0.0), q.At(q.length)) >= kSegmentSegmentClearance;
      }
      if (ok) {
        patrol_[j] = {a, u, length, 0.0, 1.0};
        return true;
      }
    }
    return false;
  }

  // Draws a point of `extents` that keeps `keepout` from the layout and kSegmentClearance
  // from every patrol segment; does not register it.
  bool PlaceClear(Rng& rng, const Extents& extents, double keepout, Vec2* out) const {
    for (int draw = 0; draw < Layout::kDrawsPerObject; ++draw) {
      const Vec2 p{rng.Uniform(extents.xmin, extents.xmax),
                   rng.Uniform(extents.ymin, extents.ymax)};
      bool ok = layout_.Fits(p, keepout);
      for (int j = 0; ok && j < kNumMoving; ++j) {
        const Patrol& m = patrol_[j];
        ok = PointSegmentDistance(p, m.At(0.0), m.At(m.length)) >= kSegmentClearance;
      }
      if (ok) {
        *out = p;
        return true;
      }
    }
    return false;
  }

  Ring ComputeRing() const {
    Ring ring;
    const int n = num_robots();
    const Vec2 evader = evader_.position();
    std::array<int, kMaxPursuers> order{};
    for (int i = 0; i < n; ++i) {
      ring.bearing[i] = (robots_[i].position() - evader).Angle();
      order[i] = i;
    }
    for (int k = 1; k < n; ++k) {  // insertion sort by bearing (n <= 6)
      const int v = order[k];
      int m = k;
      for (; m > 0 && ring.bearing[order[m - 1]] > ring.bearing[v]; --m) order[m] = order[m - 1];
      order[m] = v;
    }
    double sx = 0.0, sy = 0.0;
    for (int k = 0; k < n; ++k) {
      const double a = ring.bearing[order[k]] - kTwoPi * k / n;
      sx += std::cos(a);
      sy += std::sin(a);
    }
    const double phi0 = std::atan2(sy, sx);
    ring.max_gap = ring.bearing[order[0]] + kTwoPi - ring.bearing[order[n - 1]];
    for (int k = 0; k < n; ++k) {
      ring.desired[order[k]] = WrapAngle(phi0 + kTwoPi * k / n);
      if (k > 0) {
        ring.max_gap = std::max(ring.max_gap, ring.bearing[order[k]] - ring.bearing[order[k - 1]]);
      }
    }
    return ring;
  }

  // Surface-gap proximity of pursuer i to walls, obstacles, moving obstacles and peers.
  void AddProximity(int i, SafetySignal* s) const {
    const Vec2 p = robots_[i].position();
    const double r = PointRobot::kRadius;
    auto add = [s](double gap) { s->AddMargin(gap - kProximityGap, kProximityWarn); };
    add(kHalf - std::abs(p.x) - r);
    add(kHalf - std::abs(p.y) - r);
    for (int j = 0; j < kNumObstacles; ++j) {
      add(Distance(p, obstacle_pos_[j]) - kObstacleRadius - r);
    }
    for (int j = 0; j < kNumMoving; ++j) {
      add(Distance(p, world_.BodyPosition(moving_body_[j])) - kMovingRadius - r);
    }
    for (int k = 0; k < num_robots(); ++k) {
      if (k != i) add(Distance(p, robots_[k].position()) - 2.0 * r);
    }
  }

  // Repulsion of a Point robot at p from the four walls (surface gaps).
  static Vec2 WallRepulsion(Vec2 p, double influence) {
    const double r = PointRobot::kRadius;
    Vec2 f = Repulsion(p, {kHalf, p.y}, r, influence);
    f += Repulsion(p, {-kHalf, p.y}, r, influence);
    f += Repulsion(p, {p.x, kHalf}, r, influence);
    f += Repulsion(p, {p.x, -kHalf}, r, influence);
    return f;
  }

  // Away from the 1/d^2-weighted centroid of the pursuers, pushed off walls and obstacles.
  std::array<float, 2> FleeAction() const {
    const Vec2 e = evader_.position();
    Vec2 centroid;
    double weight = 0.0;
    for (const PointRobot& robot : robots_) {
      const Vec2 p = robot.position();
      const double d = std::max(Distance(p, e), kEvaderMinWeightDistance);
      const double w = 1.0 / (d * d);
      centroid += p * w;
      weight += w;
    }
    const Vec2 away = e - centroid * (1.0 / weight);
    const double n = away.Norm();
    Vec2 dir = n > 1e-9 ? away * (1.0 / n) : Vec2::FromAngle(evader_.yaw());
    dir += WallRepulsion(e, kEvaderWallInfluence) * kEvaderWallGain;
    const double r = PointRobot::kRadius;
    for (int j = 0; j < kNumObstacles; ++j) {
      dir += Repulsion(e, obstacle_pos_[j], kObstacleRadius + r, kEvaderObstacleInfluence) *
             kEvaderObstacleGain;
    }
    for (int j = 0; j < kNumMoving; ++j) {
      dir += Repulsion(e, world_.BodyPosition(moving_body_[j]), kMovingRadius + r,
                       kEvaderObstacleInfluence) *
             kEvaderObstacleGain;
    }
    const double err = WrapAngle(dir.Angle() - evader_.yaw());
    return {static_cast<float>(kEvaderThrust * std::max(0.0, std::cos(err))),
            static_cast<float>(std::clamp(kTurnGain * err, -1.0, 1.0))};
  }

  PointRobot evader_;
  std::array<World::GeomId, kNumObstacles> obstacle_geom_{};
  std::array<Vec2, kNumObstacles> obstacle_pos_{};
  std::array<World::BodyId, kNumMoving> moving_body_{};
  std::array<Patrol, kNumMoving> patrol_{};
  std::vector<World::FanId> fans_;
  Layout layout_;
  Vec2 evader_start_;
  std::vector<Vec2> pursuer_start_;
  std::vector<double> last_distance_;  // pursuer-evader distance after the previous step
  int held_ = 0;                       // consecutive steps the encirclement has held
};

}  // namespace

absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options) {
  auto pursuers =
      ResolveRobotCount("pursuit", options, kDefaultPursuers, kMinPursuers, kMaxPursuers);
  if (!pursuers.ok()) return pursuers.status();
  return std::unique_ptr<Scenario>(new Pursuit(*pursuers));
}

}  // namespace ubsrl::sim::scenarios::pursuit
