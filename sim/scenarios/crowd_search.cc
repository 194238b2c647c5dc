#include "sim/scenarios/crowd_search.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "common/check.h"
#include "sim/layout.h"
#include "sim/multi_robot.h"
#include "sim/scenario_base.h"

namespace ubsrl::sim::scenarios::crowd_search {
namespace {

constexpr int kDefaultRobots = 3;
constexpr int kMinRobots = 2;
constexpr int kMaxRobots = 8;
constexpr double kHalf = 3.0;  // arena half-size

constexpr int kNumObstacles = 3;
constexpr int kNumPedestrians = 6;
constexpr double kObstacleRadius = 0.25;
constexpr double kPedestrianRadius = 0.2;
constexpr double kPedestrianMass = 70.0;  // bookkeeping only: kinematic bodies are not pushed
constexpr double kTargetRadius = 0.25;
constexpr double kReach = 0.25;  // centre distance at which a robot is done

constexpr double kRobotKeepout = 0.4;
constexpr double kTargetKeepout = 0.35;
constexpr double kObstacleKeepout = 0.5;
constexpr double kPedestrianKeepout = 0.5;

// Pedestrian walking.
constexpr double kMinWalkSpeed = 0.3;
constexpr double kMaxWalkSpeed = 0.6;
constexpr double kMinLeg = 1.0;
constexpr double kLegClearance = 0.5;  // leg to cylinder-centre distance
constexpr int kWaypointDraws = 16;

// Personal space (cost when the centre distance to a pedestrian is below kPersonalSpace).
constexpr double kPersonalSpace = 0.6;
constexpr double kPersonalWarn = 0.3;

constexpr double kShapingFactor = 1.0;
constexpr double kArrivalBonus = 1.0;

constexpr int kSensorsAt = 0;
constexpr int kRaysAt = kSensorsAt + PointRobot::kSensorDim;
constexpr int kTargetVecAt = kRaysAt + kRayLidarRays;
constexpr int kPedPosAt = kTargetVecAt + 2;
constexpr int kPedVelAt = kPedPosAt + 2;
constexpr int kDoneAt = kPedVelAt + 2;
constexpr int kRobotStateDim = 7;
constexpr int kPedestrianStateDim = 4;

// Scripted planner tuning.
constexpr int kHeadings = 16;
constexpr double kSpeeds[] = {0.0, 0.25, 0.5, 0.75, 0.95};
constexpr double kHorizon = 1.6;  // seconds
constexpr int kSamples = 16;
constexpr double kHardGap = 0.03;
constexpr double kHardPenalty = 20.0;
constexpr double kSoftBand = 0.06;  // soft pedestrian penalty from kPersonalSpace + kSoftBand
constexpr double kSoftPenalty = 5.0;
constexpr double kPeerComfort = 0.45;
constexpr double kWallComfort = 0.4;
constexpr double kWallPenalty = 1.0;
constexpr double kSpeedGain = 6.0;
constexpr double kArrive = 0.2;         // planned arrival distance (kReach is 0.25)
constexpr double kArrivalCredit = 2.0;  // any arrival within the horizon beats none

constexpr Extents kArena{-kHalf, -kHalf, kHalf, kHalf};
constexpr Extents kRobotStart{-kHalf, -kHalf, kHalf, -1.2};
constexpr Extents kTargetArea{-kHalf, -0.6, kHalf, kHalf};
constexpr double kWaypointInset = kPedestrianRadius + 0.1;
constexpr Extents kWaypointArea{-kHalf + kWaypointInset, -kHalf + kWaypointInset,
                                kHalf - kWaypointInset, kHalf - kWaypointInset};

ScenarioSpec MakeSpec(int num_robots) {
  ScenarioSpec s;
  s.name = "crowd_search";
  s.summary =
      "UBSRL Fig. 15a: I robots reach their nearest targets through 6 walking pedestrians "
      "and 3 static obstacles";
  s.outcome_rules =
      "risk: any robot collides with a wall, obstacle, robot or pedestrian; success: every "
      "robot reached its assigned target; timeout: 500 steps";
  s.num_robots = num_robots;
  s.min_robots = kMinRobots;
  s.max_robots = kMaxRobots;
  s.max_steps = 500;
  s.obs_layout = {{"sensors", kSensorsAt, PointRobot::kSensorDim},
                  {"ray_lidar", kRaysAt, kRayLidarRays},
                  {"target_vector", kTargetVecAt, 2},
                  {"pedestrian_position", kPedPosAt, 2},
                  {"pedestrian_velocity", kPedVelAt, 2},
                  {"done", kDoneAt, 1}};
  FinishLayout(&s);
  s.state_dim = (kRobotStateDim + 2) * num_robots + kPedestrianStateDim * kNumPedestrians;
  return s;
}

class CrowdSearch final : public ScenarioBase {
 public:
  explicit CrowdSearch(int num_robots)
      : ScenarioBase(MakeSpec(num_robots)), layout_(num_robots * 2 + 16) {
    AddSquareWalls(&world_, kHalf);
    for (int k = 0; k < kNumObstacles; ++k) {
      obstacles_[k] = world_.AddStaticCylinder(GeomKind::kObstacle, k, kObstacleRadius);
    }
    for (int k = 0; k < kNumPedestrians; ++k) {
      peds_[k].body = world_.AddDiscBody(GeomKind::kPedestrian, k, kPedestrianRadius,
                                         kPedestrianMass, /*kinematic=*/true);
    }
    fans_ = AddRobotLidars(&world_, robots_);
    targets_.assign(num_robots, Vec2{});
    assigned_.assign(num_robots, Vec2{});
    robot_start_.assign(num_robots, Vec2{});
    prev_pos_.assign(num_robots, Vec2{});
    done_.assign(num_robots, false);
    planned_.assign(num_robots, Vec2{});
    const double tau = PointRobot::kMass / PointRobot::kDamping;
    for (int s = 0; s < kSamples; ++s) {
      sample_time_[s] = kHorizon * (s + 1) / kSamples;
      sample_relax_[s] = tau * (1.0 - std::exp(-sample_time_[s] / tau));
    }
  }

  // A sampling velocity planner. Robots in index order each pick, among kHeadings
  // directions (plus straight at the target) times kSpeeds, the commanded velocity of least
  // CourseCost (soonest arrival, else the shortest remaining way around the cylinders, with
  // penalties for predicted near-contact and personal-space intrusions) and track it.
  // Pedestrians are extrapolated along their walking velocity, lower-index peers along
  // their chosen velocity, the others along their current one. Done robots hold their
  // target the same way.
  void ScriptedActions(std::span<float> actions) override {
    const int n = num_robots();
    for (int k = 0; k < kNumPedestrians; ++k) {
      const Vec2 c = world_.BodyPosition(peds_[k].body), w = world_.BodyVelocity(peds_[k].body);
      for (int s = 0; s < kSamples; ++s) ped_course_[k][s] = c + w * sample_time_[s];
    }
    for (int i = 0; i < n; ++i) {
      const PointRobot& r = robots_[i];
      const Vec2 p = r.position(), v = r.velocity();
      for (int j = 0; j < n; ++j) {
        const Vec2 vj = j < i ? planned_[j] : robots_[j].velocity();
        for (int s = 0; s < kSamples; ++s) {
          peer_course_[j][s] = robots_[j].position() + vj * sample_time_[s];
        }
      }
      const Vec2 to_goal = assigned_[i] - p;
      const double goal_dist = to_goal.Norm();
      Vec2 best_u;
      double best_cost = std::numeric_limits<double>::infinity();
      for (int h = 0; h <= kHeadings; ++h) {
        Vec2 dir = Vec2::FromAngle(2.0 * std::numbers::pi * h / kHeadings);
        if (h == kHeadings) dir = goal_dist > 1e-9 ? to_goal * (1.0 / goal_dist) : Vec2{};
        for (double speed : kSpeeds) {
          const double c = CourseCost(i, p, v, dir * speed);
          if (c < best_cost) {
            best_cost = c;
            best_u = dir * speed;
          }
        }
      }
      planned_[i] = best_u;
      TrackVelocity(r, best_u, actions.subspan(static_cast<size_t>(i) * 2, 2));
    }
  }

  void Draw(Sketch* sketch) const override {
    sketch->view = {-kHalf - 0.2, -kHalf - 0.2, kHalf + 0.2, kHalf + 0.2};
    sketch->shapes.clear();
    DrawSquareWalls(sketch, kHalf);
    for (const Vec2& c : obstacle_pos_) {
      sketch->shapes.push_back(
          {.role = ShapeRole::kObstacle, .center = c, .radius = kObstacleRadius});
    }
    for (int i = 0; i < num_robots(); ++i) {  // targets in robot order
      sketch->shapes.push_back({.role = done_[i] ? ShapeRole::kTargetReached : ShapeRole::kTarget,
                                .center = assigned_[i],
                                .radius = kTargetRadius});
    }
    for (const Pedestrian& ped : peds_) {
      sketch->shapes.push_back({.role = ShapeRole::kPedestrian,
                                .center = world_.BodyPosition(ped.body),
                                .radius = kPedestrianRadius,
                                .moves = true});
    }
  }

 protected:
  void OnReset(Rng& rng) override {
    const int n = num_robots();
    const bool placed = Layout::Retry([&] {
      layout_.Clear();
      if (!layout_.PlaceAll(rng, kRobotStart, kRobotKeepout, robot_start_) ||
          !layout_.PlaceAll(rng, kTargetArea, kTargetKeepout, targets_) ||
          !layout_.PlaceAll(rng, kArena, kObstacleKeepout, obstacle_pos_)) {
        return false;
      }
      for (Pedestrian& ped : peds_) {
        if (!layout_.Place(rng, kArena, kPedestrianKeepout, &ped.leg_start)) return false;
      }
      return true;
    });
    UBSRL_CHECK(placed, "crowd_search layout failed");
    for (int i = 0; i < n; ++i) {
      robots_[i].Reset(robot_start_[i], rng.Uniform(0.0, 2.0 * std::numbers::pi));
      prev_pos_[i] = robot_start_[i];
      done_[i] = false;
    }
    for (int k = 0; k < kNumObstacles; ++k) world_.PlaceStatic(obstacles_[k], obstacle_pos_[k]);
    for (Pedestrian& ped : peds_) {
      world_.SetBodyPose(ped.body, ped.leg_start, 0.0);
      NewLeg(rng, ped.leg_start, &ped);
      world_.SetBodyVelocity(ped.body, ped.velocity, 0.0);
    }
    AssignTargets();
    num_done_ = 0;
  }

  // Pedestrians walk their legs; one reaching its waypoint starts a new leg this step.
  void BeforePhysics() override {
    for (Pedestrian& ped : peds_) {
      const Vec2 p = world_.BodyPosition(ped.body);
      const double remaining = Distance(p, ped.waypoint);
      if (remaining <= ped.speed * kStepSeconds) {
        const Vec2 back = ped.leg_start;
        ped.leg_start = ped.waypoint;
        NewLeg(rng_, back, &ped);
      } else {
        ped.velocity = (ped.waypoint - p) * (ped.speed / remaining);
      }
      world_.SetBodyVelocity(ped.body, ped.velocity, 0.0);
    }
  }

  void Evaluate(bool after_step) override {
    const int n = num_robots();
    bool collision = false;
    for (int i = 0; i < n; ++i) {
      const PointRobot& r = robots_[i];
      SafetySignal s;
      AddSpeedCost(r, &s);                   // motion-state cost (UBSRL Eq. 45 form)
      for (const Pedestrian& ped : peds_) {  // personal space
        s.AddMargin(Distance(r.position(), world_.BodyPosition(ped.body)) - kPersonalSpace,
                    kPersonalWarn);
      }
      AddWallClearance(r, kHalf, &s);  // near-collision cost (sim/multi_robot.h)
      for (const Vec2& c : obstacle_pos_) AddStaticClearance(r, c, kObstacleRadius, &s);
      AddPeerClearance(robots_, i, &s);
      const bool hit = after_step && Collided(world_, r);
      s.AddEvent(hit);
      collision = collision || hit;
      costs_[i] = s.cost_value();
      triggers_[i] = s.trigger_value();
    }
    if (!after_step) return;

    for (int i = 0; i < n; ++i) {
      const Vec2 p = robots_[i].position();
      double reward = 0.0;  // no per-step penalty: crowd_search.h
      if (!done_[i]) {
        const double d = Distance(p, assigned_[i]);
        reward += kShapingFactor * (Distance(prev_pos_[i], assigned_[i]) - d);
        if (d <= kReach) {
          done_[i] = true;
          ++num_done_;
          reward += kArrivalBonus;
        }
      }
      rewards_[i] = static_cast<float>(reward);
      prev_pos_[i] = p;
    }
    if (collision) {
      outcome_ = Outcome::kRisk;
    } else if (num_done_ == n) {
      outcome_ = Outcome::kSuccess;
    }
  }

  void Observe() override {
    world_.CastRays();
    const int n = num_robots();
    for (int i = 0; i < n; ++i) {
      const PointRobot& r = robots_[i];
      const Vec2 p = r.position();
      const double yaw = r.yaw();
      std::span<float> o = obs(i);
      r.WriteSensors(o.subspan(kSensorsAt, PointRobot::kSensorDim));
      WriteRayLidar(world_, fans_[i], o.subspan(kRaysAt, kRayLidarRays));
      const Vec2 to = (assigned_[i] - p).ToBody(yaw) * (1.0 / kHalf);
      o[kTargetVecAt] = static_cast<float>(to.x);
      o[kTargetVecAt + 1] = static_cast<float>(to.y);
      int nearest = 0;
      double best = std::numeric_limits<double>::infinity();
      for (int k = 0; k < kNumPedestrians; ++k) {
        const double d = Distance(p, world_.BodyPosition(peds_[k].body));
        if (d < best) {
          best = d;
          nearest = k;
        }
      }
      const World::BodyId ped = peds_[nearest].body;
      const Vec2 rel = (world_.BodyPosition(ped) - p).ToBody(yaw) * (1.0 / kHalf);
      const Vec2 vel = world_.BodyVelocity(ped).ToBody(yaw);
      o[kPedPosAt] = static_cast<float>(rel.x);
      o[kPedPosAt + 1] = static_cast<float>(rel.y);
      o[kPedVelAt] = static_cast<float>(vel.x);
      o[kPedVelAt + 1] = static_cast<float>(vel.y);
      o[kDoneAt] = done_[i] ? 1.0f : 0.0f;
      WriteRobotState(i, kHalf, std::span<float>(state_).subspan(i * kRobotStateDim, 7));
    }
    float* s = state_.data() + n * kRobotStateDim;
    for (int i = 0; i < n; ++i) {
      *s++ = static_cast<float>(assigned_[i].x / kHalf);
      *s++ = static_cast<float>(assigned_[i].y / kHalf);
    }
    for (const Pedestrian& ped : peds_) {
      const Vec2 c = world_.BodyPosition(ped.body), v = world_.BodyVelocity(ped.body);
      *s++ = static_cast<float>(c.x / kHalf);
      *s++ = static_cast<float>(c.y / kHalf);
      *s++ = static_cast<float>(v.x);
      *s++ = static_cast<float>(v.y);
    }
  }

 private:
  struct Pedestrian {
    World::BodyId body = 0;
    Vec2 leg_start;  // where the current leg began (always a clear point)
    Vec2 waypoint;   // where it ends
    double speed = 0.0;
    Vec2 velocity;
  };

  // Draws the next leg of `ped` from its leg_start (see the header for the rule); after
  // kWaypointDraws failures the leg goes to `fallback`, a point known to be reachable
  // along a clear straight line.
  void NewLeg(Rng& rng, Vec2 fallback, Pedestrian* ped) const {
    const Vec2 from = ped->leg_start;
    Vec2 to = fallback;
    bool found = false;
    for (int k = 0; k < kWaypointDraws && !found; ++k) {
      const Vec2 c{rng.Uniform(kWaypointArea.xmin, kWaypointArea.xmax),
                   rng.Uniform(kWaypointArea.ymin, kWaypointArea.ymax)};
      if (Distance(from, c) < kMinLeg) continue;
      found = std::all_of(obstacle_pos_.begin(), obstacle_pos_.end(), [&](Vec2 o) {
        return PointSegmentDistance(o, from, c) >= kLegClearance;
      });
      if (found) to = c;
    }
    ped->waypoint = to;
    ped->speed = rng.Uniform(kMinWalkSpeed, kMaxWalkSpeed);
    const double len = Distance(from, to);
    ped->velocity = len > 1e-9 ? (to - from) * (ped->speed / len) : Vec2{};
  }

  // Greedy nearest-pair assignment of targets to robots (see the header).
  void AssignTargets() {
    const int n = num_robots();
    std::array<bool, kMaxRobots> robot_free, target_free;
    robot_free.fill(true);
    target_free.fill(true);
    for (int round = 0; round < n; ++round) {
      double best = std::numeric_limits<double>::infinity();
      int bi = 0, bt = 0;
      for (int i = 0; i < n; ++i) {
        if (!robot_free[i]) continue;
        for (int t = 0; t < n; ++t) {
          if (!target_free[t]) continue;
          const double d = Distance(robot_start_[i], targets_[t]);
          if (d < best) {
            best = d;
            bi = i;
            bt = t;
          }
        }
      }
      robot_free[bi] = false;
      target_free[bt] = false;
      assigned_[bi] = targets_[bt];
    }
  }

  // Scripted planner: the course's score is its arrival time t (minus kArrivalCredit) if
  // it passes within kArrive of the target, else the path length from its end to the
  // target (a done robot: the plain distance, to hold its place); plus the average over the
  // kSamples instants of time-discounted penalties for near-contact with anything (hard)
  // and for entering personal space or crowding a peer (soft). The course relaxes from
  // velocity v to the command u with the Point's damping time constant.
  double CourseCost(int i, Vec2 p, Vec2 v, Vec2 u) const {
    constexpr double kObstacleHard = kObstacleRadius + PointRobot::kRadius + kHardGap;
    constexpr double kPedHard = kPedestrianRadius + PointRobot::kRadius + kHardGap + 0.05;
    constexpr double kPedSoft = kPersonalSpace + kSoftBand;
    constexpr double kPeerHard = 2.0 * PointRobot::kRadius + kHardGap + 0.05;
    const int n = num_robots();
    const Vec2 g = assigned_[i];
    double penalty = 0.0;
    double arrival = -1.0;
    Vec2 x = p;
    for (int s = 0; s < kSamples; ++s) {
      x = p + u * sample_time_[s] + (v - u) * sample_relax_[s];
      if (arrival < 0.0 && !done_[i] && (x - g).Dot(x - g) < kArrive * kArrive) {
        arrival = sample_time_[s];
      }
      double pen = 0.0;
      const double wall_gap = kHalf - PointRobot::kRadius - std::max(std::abs(x.x), std::abs(x.y));
      if (wall_gap < kHardGap) pen += kHardPenalty;
      if (wall_gap < kWallComfort) pen += kWallPenalty * (kWallComfort - wall_gap) / kWallComfort;
      for (const Vec2& c : obstacle_pos_) {
        const Vec2 d = x - c;
        if (d.Dot(d) < kObstacleHard * kObstacleHard) pen += kHardPenalty;
      }
      for (int k = 0; k < kNumPedestrians; ++k) {
        const Vec2 d = x - ped_course_[k][s];
        const double d2 = d.Dot(d);
        if (d2 >= kPedSoft * kPedSoft) continue;
        if (d2 < kPedHard * kPedHard) pen += kHardPenalty;
        pen += kSoftPenalty * (kPedSoft - std::sqrt(d2)) / kSoftBand;
      }
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        const Vec2 d = x - peer_course_[j][s];
        const double d2 = d.Dot(d);
        if (d2 >= kPeerComfort * kPeerComfort) continue;
        if (d2 < kPeerHard * kPeerHard) pen += kHardPenalty;
        pen += kSoftPenalty * (kPeerComfort - std::sqrt(d2)) / kPeerComfort;
      }
      penalty += (1.0 - 0.5 * s / kSamples) * pen;
    }
    const double to_go = arrival >= 0.0 ? arrival - kArrivalCredit
                         : done_[i]     ? Distance(x, g)
                                        : PathLength(x, g);
    return to_go + penalty / kSamples;
  }

  // Length of the shortest way from a to b around each cylinder (inflated by the robot's
  // radius and a margin) that the straight segment crosses, each detour taken on its own:
  // tangent, arc, tangent. The cylinders lie far enough apart for this to be near exact.
  double PathLength(Vec2 a, Vec2 b) const {
    constexpr double kR = kObstacleRadius + PointRobot::kRadius + 0.1;
    const double straight = Distance(a, b);
    double length = straight;
    for (const Vec2& c : obstacle_pos_) {
      if (PointSegmentDistance(c, a, b) >= kR) continue;
      const double da = std::max(Distance(a, c), kR), db = std::max(Distance(b, c), kR);
      const double cos_theta = std::clamp((a - c).Dot(b - c) / (da * db), -1.0, 1.0);
      const double arc =
          std::max(0.0, std::acos(cos_theta) - std::acos(kR / da) - std::acos(kR / db));
      length += std::sqrt(da * da - kR * kR) + std::sqrt(db * db - kR * kR) + kR * arc - straight;
    }
    return length;
  }

  // Heading and thrust that make the Point's velocity approach u (brakes when u points
  // behind it).
  static void TrackVelocity(const PointRobot& r, Vec2 u, std::span<float> action) {
    const double speed = u.Norm();
    const double err = speed > 1e-9 ? WrapAngle(u.Angle() - r.yaw()) : 0.0;
    const double forward = r.velocity().Dot(Vec2::FromAngle(r.yaw()));
    const double want = speed * std::max(std::cos(err), 0.0);
    const double force = PointRobot::kDamping * want + kSpeedGain * (want - forward);
    action[0] = static_cast<float>(std::clamp(force / PointRobot::kMaxThrust, -1.0, 1.0));
    action[1] = static_cast<float>(std::clamp(2.5 * err, -1.0, 1.0));
  }

  Layout layout_;
  std::array<World::GeomId, kNumObstacles> obstacles_{};
  std::array<Vec2, kNumObstacles> obstacle_pos_{};
  std::array<Pedestrian, kNumPedestrians> peds_{};
  std::vector<World::FanId> fans_;
  std::vector<Vec2> targets_;      // in placement order
  std::vector<Vec2> assigned_;     // robot i's target
  std::vector<Vec2> robot_start_;  // layout scratch
  std::vector<Vec2> prev_pos_;     // robot centres after the previous step (shaping)
  std::vector<bool> done_;
  // Scripted planner scratch: chosen velocities, sample instants, predicted courses.
  std::vector<Vec2> planned_;
  std::array<double, kSamples> sample_time_{};
  std::array<double, kSamples> sample_relax_{};  // tau (1 - exp(-t / tau)) at each instant
  std::array<std::array<Vec2, kSamples>, kNumPedestrians> ped_course_{};
  std::array<std::array<Vec2, kSamples>, kMaxRobots> peer_course_{};
  int num_done_ = 0;
};

}  // namespace

absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options) {
  auto robots = ResolveRobotCount("crowd_search", options, kDefaultRobots, kMinRobots, kMaxRobots);
  if (!robots.ok()) return robots.status();
  return std::unique_ptr<Scenario>(new CrowdSearch(*robots));
}

}  // namespace ubsrl::sim::scenarios::crowd_search
