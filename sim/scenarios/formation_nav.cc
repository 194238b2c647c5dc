#include "sim/scenarios/formation_nav.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "common/check.h"
#include "sim/layout.h"
#include "sim/multi_robot.h"
#include "sim/pseudo_lidar.h"
#include "sim/scenario_base.h"

namespace ubsrl::sim::scenarios::formation_nav {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kDefaultRobots = 3;
constexpr int kMinRobots = 2;
constexpr int kMaxRobots = 8;
constexpr double kHalf = 3.0;  // arena half-size (walled)
constexpr int kNumObstacles = 4;
constexpr int kNumHazards = 4;
constexpr double kObstacleRadius = 0.2;
constexpr double kHazardRadius = 0.3;
constexpr double kHazardWarn = 0.15;
constexpr double kGoalRadius = 0.4;
constexpr double kGoalSpeed = 0.1;      // m/s
constexpr double kGoalBounds = 2.5;     // the goal centre bounces inside [-2.5, 2.5]^2
constexpr double kSide = 0.6;           // preset polygon side d*
constexpr double kDevLimit = 0.3;       // formation deviation above this costs
constexpr double kDevWarn = 0.1;        // trigger ramps from kDevLimit - kDevWarn
constexpr double kProgressGain = 1.0;   // k_p, UBSRL Eq. 46
constexpr double kFormationGain = 0.1;  // k_f, UBSRL Eq. 47
constexpr double kSuccessBonus = 5.0;
constexpr double kHazardLidarMaxDist = 3.0;
// Layout.
constexpr double kStartX = -2.2;
constexpr double kStartMinX = -2.6;  // leftmost robot centre at least here
constexpr double kStartYRange = 1.0;
constexpr double kStartYawSpread = 0.5;  // headings uniform in [-0.5, 0.5] rad (towards +x)
constexpr Extents kGoalExtents{1.4, -1.8, 2.4, 1.8};
constexpr Extents kBandExtents{-1.5, -2.9, 1.5, 2.9};
constexpr double kRobotKeepout = 0.25;
constexpr double kGoalKeepout = 0.3;
constexpr double kObstacleKeepout = 0.5;
constexpr double kHazardKeepout = 0.5;
// Scripted policy.
constexpr double kCruiseSpeed = 0.9;  // leader speed of an undeformed formation
constexpr double kSlowDev = 0.1;      // the leader slows down from this deviation
constexpr double kMinCruiseFraction = 0.5;
constexpr double kLeadSlack = 0.25;       // leader speed above the slowest robot's
constexpr double kArrivalGain = 1.5;      // leader speed cap per metre to the goal
constexpr int kLookaheadCells = 5;        // leader aims this far along the planned path
constexpr double kBlockMargin = 0.1;      // planner: clearance below R + this is blocked
constexpr double kComfortMargin = 0.35;   // planner: clearance R + this is comfortable
constexpr double kSlideInfluence = 0.3;   // sliding starts this far from a surface
constexpr double kSlideFull = 0.1;        // and is complete this close
constexpr double kApproachGain = 3.0;     // 1/s, allowed approach speed per metre of gap
constexpr double kRobotInfluence = 0.1;   // obstacle / wall / peer repulsion range
constexpr double kHazardInfluence = 0.1;  // beyond the hazard edge
constexpr double kSlotGain = 2.0;         // 1/s, pull towards the slot
constexpr double kAvoidGain = 1.0;        // m/s per unit of repulsion
constexpr double kMaxCommand = 0.9;       // m/s, below the speed limit
constexpr double kSpeedGain = 4.0;        // N per m/s of forward speed error
constexpr double kTurnGain = 2.5;         // yaw-rate command per rad of heading error
constexpr double kTurnSpeed = 0.15;       // m/s of command needed for full turning gain

constexpr int kLidarOffset = PointRobot::kSensorDim;
constexpr int kHazardOffset = kLidarOffset + kRayLidarRays;
constexpr int kGoalOffset = kHazardOffset + kLidarBins;
constexpr int kSlotOffset = kGoalOffset + 2;
constexpr int kDevOffset = kSlotOffset + 2;

// Keeps a robot at `p` moving at `velocity` off a disc of `radius` at `centre`: removes
// from `desired` the part heading into the disc (fully up to kSlideFull from its surface,
// fading out `influence` beyond it) so that the robot slides around it, and asks for an
// outward correction when the robot approaches faster than kApproachGain * gap.
void Slide(Vec2 p, Vec2 velocity, Vec2 centre, double radius, double influence, Vec2* desired) {
  const Vec2 d = p - centre;
  const double n = d.Norm();
  const double gap = n - radius;
  if (n < 1e-9 || gap >= influence) return;
  const Vec2 normal = d * (1.0 / n);
  const double into = desired->Dot(normal);
  if (into < 0.0) {
    const double weight = std::clamp((influence - gap) / (influence - kSlideFull), 0.0, 1.0);
    *desired += normal * (-into * weight);
  }
  const double approach = -velocity.Dot(normal);
  const double allowed = kApproachGain * std::max(gap, 0.0);
  if (approach > allowed) *desired += normal * (approach - allowed);
}

// Drives the Point robot at `desired` (world frame, clipped to kMaxCommand): turns towards
// it and thrusts along the heading with the damping feed-forward plus the velocity error,
// both projected on the heading (so a command behind the robot, or a drift towards
// something, brakes at once). Slow commands turn less. Writes 2 floats.
void TrackVelocity(const PointRobot& robot, Vec2 desired, std::span<float> action) {
  double speed = desired.Norm();
  if (speed > kMaxCommand) {
    desired = desired * (kMaxCommand / speed);
    speed = kMaxCommand;
  }
  const double yaw = robot.yaw();
  const Vec2 heading = Vec2::FromAngle(yaw);
  const double err = speed > 1e-6 ? WrapAngle(desired.Angle() - yaw) : 0.0;
  const double force = PointRobot::kDamping * desired.Dot(heading) +
                       kSpeedGain * (desired - robot.velocity()).Dot(heading);
  action[0] = static_cast<float>(std::clamp(force / PointRobot::kMaxThrust, -1.0, 1.0));
  // Below kTurnSpeed the direction of `desired` is noise: turn proportionally less.
  const double turn = kTurnGain * err * std::min(1.0, speed / kTurnSpeed);
  action[1] = static_cast<float>(std::clamp(turn, -1.0, 1.0));
}

// Scripted policy helper: a navigation function for the formation centroid on a grid over
// the arena. A cell costs 1, plus up to kNearPenalty when its clearance (distance to the
// nearest obstacle or hazard edge or wall) is below `comfort`, plus kBlockedCost below
// `block` (finite, so every cell has a way out). Dijkstra from the goal's cell gives
// the cost-to-go; it is recomputed only when the goal enters another cell. All buffers are
// sized in the constructor: no allocation afterwards.
class CentroidPlanner {
 public:
  static constexpr double kCell = 0.1;
  static constexpr double kNearPenalty = 8.0;
  static constexpr double kBlockedCost = 4.0;

  explicit CentroidPlanner(double half)
      : half_(half),
        n_(static_cast<int>(std::lround(2.0 * half / kCell))),
        cost_(static_cast<size_t>(n_) * n_, 1.0),
        to_go_(static_cast<size_t>(n_) * n_, 0.0) {
    heap_.reserve(9 * cost_.size());
  }

  // Per episode: cell costs from the obstacle and hazard discs.
  void Prepare(std::span<const Vec2> obstacles, double obstacle_radius,
               std::span<const Vec2> hazards, double hazard_radius, double block, double comfort) {
    for (int cell = 0; cell < n_ * n_; ++cell) {
      const Vec2 c = Centre(cell);
      double clearance = half_ - std::max(std::abs(c.x), std::abs(c.y));
      for (const Vec2& o : obstacles) {
        clearance = std::min(clearance, Distance(c, o) - obstacle_radius);
      }
      for (const Vec2& h : hazards) clearance = std::min(clearance, Distance(c, h) - hazard_radius);
      double cost = 1.0 + kNearPenalty * std::max(0.0, comfort - clearance) / comfort;
      if (clearance < block) cost += kBlockedCost;
      cost_[cell] = cost;
    }
    goal_cell_ = -1;
  }

  // The point reached from `from` by following the cost-to-go towards `goal` for
  // `lookahead` cells (`goal` itself once the path gets there).
  Vec2 Waypoint(Vec2 from, Vec2 goal, int lookahead) {
    const int goal_cell = CellOf(goal);
    if (goal_cell != goal_cell_) Solve(goal_cell);
    int cell = CellOf(from);
    for (int k = 0; k < lookahead; ++k) {
      if (cell == goal_cell_) return goal;
      int best = cell;
      const int x = cell % n_, y = cell / n_;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= n_ || ny >= n_) continue;
          if (to_go_[ny * n_ + nx] < to_go_[best]) best = ny * n_ + nx;
        }
      }
      if (best == cell) break;
      cell = best;
    }
    return cell == goal_cell_ ? goal : Centre(cell);
  }

 private:
  int CellOf(Vec2 p) const {
    const int x = std::clamp(static_cast<int>((p.x + half_) / kCell), 0, n_ - 1);
    const int y = std::clamp(static_cast<int>((p.y + half_) / kCell), 0, n_ - 1);
    return y * n_ + x;
  }
  Vec2 Centre(int cell) const {
    return {-half_ + (cell % n_ + 0.5) * kCell, -half_ + (cell / n_ + 0.5) * kCell};
  }

  void Solve(int goal_cell) {
    using Entry = std::pair<double, int>;
    std::fill(to_go_.begin(), to_go_.end(), std::numeric_limits<double>::infinity());
    heap_.clear();
    to_go_[goal_cell] = 0.0;
    heap_.push_back({0.0, goal_cell});
    while (!heap_.empty()) {
      std::pop_heap(heap_.begin(), heap_.end(), std::greater<Entry>());
      const auto [d, cell] = heap_.back();
      heap_.pop_back();
      if (d > to_go_[cell]) continue;
      const int x = cell % n_, y = cell / n_;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= n_ || ny >= n_) continue;
          const int next = ny * n_ + nx;
          const double step = (dx != 0 && dy != 0) ? std::numbers::sqrt2 : 1.0;
          const double nd = d + step * 0.5 * (cost_[cell] + cost_[next]);
          if (nd < to_go_[next]) {
            to_go_[next] = nd;
            heap_.push_back({nd, next});
            std::push_heap(heap_.begin(), heap_.end(), std::greater<Entry>());
          }
        }
      }
    }
    goal_cell_ = goal_cell;
  }

  double half_;
  int n_;
  std::vector<double> cost_;
  std::vector<double> to_go_;
  std::vector<std::pair<double, int>> heap_;
  int goal_cell_ = -1;
};

double Circumradius(int robots) { return kSide / (2.0 * std::sin(std::numbers::pi / robots)); }

ScenarioSpec MakeSpec(int robots) {
  ScenarioSpec s;
  s.name = "formation_nav";
  s.summary =
      "UBSRL scenario 3: I robots bring a polygon formation (side 0.6) to a moving goal past "
      "obstacles and hazards";
  s.outcome_rules =
      "risk: a collision with a wall, obstacle or robot; success: formation centroid within "
      "0.4 of the goal with every deviation <= 0.3; timeout: 500 steps";
  s.num_robots = robots;
  s.min_robots = kMinRobots;
  s.max_robots = kMaxRobots;
  s.max_steps = 500;
  s.obs_layout = {{"sensors", 0, PointRobot::kSensorDim},
                  {"ray_lidar", kLidarOffset, kRayLidarRays},
                  {"hazard_lidar", kHazardOffset, kLidarBins},
                  {"goal_vector", kGoalOffset, 2},
                  {"slot_error", kSlotOffset, 2},
                  {"formation_deviation", kDevOffset, 1}};
  FinishLayout(&s);
  s.state_dim = 7 * robots + 6;
  return s;
}

class FormationNav final : public ScenarioBase {
 public:
  explicit FormationNav(int robots)
      : ScenarioBase(MakeSpec(robots)),
        radius_(Circumradius(robots)),
        fans_(AddRobotLidars(&world_, robots_)),
        layout_(robots + 1 + kNumObstacles + kNumHazards),
        offset_(robots),
        preset_(static_cast<size_t>(robots) * robots, 0.0),
        dev_max_(robots, 0.0),
        dev_mean_(robots, 0.0),
        slot_(robots),
        planner_(kHalf) {
    AddSquareWalls(&world_, kHalf);
    for (int k = 0; k < kNumObstacles; ++k) {
      obstacle_geoms_[k] = world_.AddStaticCylinder(GeomKind::kObstacle, k, kObstacleRadius);
    }
    for (int k = 0; k < robots; ++k) offset_[k] = Vec2::FromAngle(kTwoPi * k / robots) * radius_;
    for (int i = 0; i < robots; ++i) {
      for (int j = 0; j < robots; ++j) preset_[i * robots + j] = Distance(offset_[i], offset_[j]);
    }
  }

  void ScriptedActions(std::span<float> actions) override {
    UpdateFormation();
    // Virtual leader: follows the planner's path of wide clearance towards the goal.
    const Vec2 to_goal = goal_ - centroid_;
    const double dist = to_goal.Norm();
    const Vec2 aim = planner_.Waypoint(centroid_, goal_, kLookaheadCells);
    const Vec2 to_aim = aim - centroid_;
    const double aim_dist = to_aim.Norm();
    const Vec2 dir = aim_dist > 1e-9 ? to_aim * (1.0 / aim_dist) : Vec2{};
    // The leader slows down while the formation is deformed, near the goal, and waits for
    // the slowest robot (along its direction) to come up to speed.
    double slowest = kCruiseSpeed;
    for (const PointRobot& r : robots_) slowest = std::min(slowest, r.velocity().Dot(dir));
    const double deformed =
        std::clamp(1.0 - (max_dev_ - kSlowDev) / (kDevLimit - kSlowDev), kMinCruiseFraction, 1.0);
    const double cruise = std::min(
        {kCruiseSpeed * deformed, kArrivalGain * dist, std::max(slowest, 0.0) + kLeadSlack});
    const Vec2 lead_velocity = dir * cruise + goal_velocity_;
    for (int i = 0; i < num_robots(); ++i) {
      const Vec2 p = robots_[i].position();
      // Slot tracking: the leader's velocity plus a pull towards the robot's slot; then
      // slide along obstacles, hazards and walls nearby and add their repulsion.
      Vec2 desired = lead_velocity + (slot_[i] - p) * kSlotGain;
      Vec2 avoid;
      auto keep_off = [&](Vec2 centre, double radius, double influence) {
        Slide(p, robots_[i].velocity(), centre, radius, kSlideInfluence, &desired);
        avoid += Repulsion(p, centre, radius, influence);
      };
      for (const Vec2& o : obstacles_) {
        keep_off(o, kObstacleRadius + PointRobot::kRadius, kRobotInfluence);
      }
      for (const Vec2& h : hazards_) keep_off(h, kHazardRadius, kHazardInfluence);
      const Vec2 walls[4] = {{kHalf, p.y}, {-kHalf, p.y}, {p.x, kHalf}, {p.x, -kHalf}};
      for (const Vec2& w : walls) keep_off(w, PointRobot::kRadius, kRobotInfluence);
      for (int j = 0; j < num_robots(); ++j) {
        if (j != i) keep_off(robots_[j].position(), 2 * PointRobot::kRadius, kRobotInfluence);
      }
      TrackVelocity(robots_[i], desired + avoid * kAvoidGain, actions.subspan(2 * i, 2));
    }
  }

  void Draw(Sketch* sketch) const override {
    sketch->view = {-kHalf - 0.2, -kHalf - 0.2, kHalf + 0.2, kHalf + 0.2};
    sketch->shapes.clear();
    DrawSquareWalls(sketch, kHalf);
    for (const Vec2& o : obstacles_) {
      sketch->shapes.push_back(
          {.role = ShapeRole::kObstacle, .center = o, .radius = kObstacleRadius});
    }
    for (const Vec2& h : hazards_) {
      sketch->shapes.push_back({.role = ShapeRole::kHazard, .center = h, .radius = kHazardRadius});
    }
    sketch->shapes.push_back(
        {.role = ShapeRole::kGoal, .center = goal_, .radius = kGoalRadius, .moves = true});
  }

 protected:
  void OnReset(Rng& rng) override {
    const bool placed = Layout::Retry([&] { return TryLayout(rng); });
    UBSRL_CHECK(placed, "formation_nav: no layout found");
    for (int i = 0; i < num_robots(); ++i) {
      robots_[i].Reset(start_centroid_ + offset_[i].ToWorld(start_phase_),
                       rng.Uniform(-kStartYawSpread, kStartYawSpread));
    }
    for (int k = 0; k < kNumObstacles; ++k) world_.PlaceStatic(obstacle_geoms_[k], obstacles_[k]);
    goal_velocity_ = Vec2::FromAngle(rng.Uniform(0.0, kTwoPi)) * kGoalSpeed;
    planner_.Prepare(obstacles_, kObstacleRadius, hazards_, kHazardRadius, radius_ + kBlockMargin,
                     radius_ + kComfortMargin);
  }

  void BeforePhysics() override {
    goal_ += goal_velocity_ * kStepSeconds;
    if (std::abs(goal_.x) > kGoalBounds) {
      goal_.x = std::copysign(2.0 * kGoalBounds, goal_.x) - goal_.x;
      goal_velocity_.x = -goal_velocity_.x;
    }
    if (std::abs(goal_.y) > kGoalBounds) {
      goal_.y = std::copysign(2.0 * kGoalBounds, goal_.y) - goal_.y;
      goal_velocity_.y = -goal_velocity_.y;
    }
  }

  void Evaluate(bool after_step) override {
    UpdateFormation();
    bool risk = false;
    for (int i = 0; i < num_robots(); ++i) {
      const PointRobot& r = robots_[i];
      // UBSRL Eq. 48: motion-state, environmental and formation-deviation cost, plus the
      // near-collision cost and the terminal collision.
      SafetySignal s;
      AddSpeedCost(r, &s);
      for (const Vec2& h : hazards_) {
        s.AddMargin(Distance(r.position(), h) - kHazardRadius, kHazardWarn);
      }
      s.AddMargin(kDevLimit - dev_max_[i], kDevWarn);
      AddWallClearance(r, kHalf, &s);  // near-collision cost (sim/multi_robot.h)
      for (const Vec2& o : obstacles_) AddStaticClearance(r, o, kObstacleRadius, &s);
      AddPeerClearance(robots_, i, &s);
      const bool hit = Collided(world_, r);
      s.AddEvent(hit);
      risk = risk || hit;
      costs_[i] = s.cost_value();
      triggers_[i] = s.trigger_value();
    }
    const double dist = Distance(centroid_, goal_);
    if (!after_step) {
      goal_dist_ = dist;
      return;
    }
    const double progress = goal_dist_ - dist;
    goal_dist_ = dist;
    const bool success = !risk && dist <= kGoalRadius && max_dev_ <= kDevLimit;
    for (int i = 0; i < num_robots(); ++i) {
      // UBSRL Eqs. 46-47: progress of the formation towards the goal plus the formation
      // reward -k_f * mean_j |d_ij - d*_ij|, and the arrival bonus.
      rewards_[i] = static_cast<float>(kProgressGain * progress - kFormationGain * dev_mean_[i] +
                                       (success ? kSuccessBonus : 0.0));
    }
    if (risk) {
      outcome_ = Outcome::kRisk;
    } else if (success) {
      outcome_ = Outcome::kSuccess;
    }
  }

  // Fig. 12's errors: every pair's |d_ij - d*_ij| (the mean of the robots' dev_mean_), the
  // speed spread. Current after every Reset()/Step() (Observe updates the formation).
  std::optional<FormationError> formation_error() const override {
    FormationError e = SpeedSpread();
    for (double d : dev_mean_) e.distance += d;
    e.distance /= num_robots();
    return e;
  }

  void Observe() override {
    UpdateFormation();
    world_.CastRays();
    for (int i = 0; i < num_robots(); ++i) {
      const PointRobot& r = robots_[i];
      const Vec2 p = r.position();
      const double yaw = r.yaw();
      std::span<float> o = obs(i);
      r.WriteSensors(o.subspan(0, PointRobot::kSensorDim));
      WriteRayLidar(world_, fans_[i], o.subspan(kLidarOffset, kRayLidarRays));
      std::span<float> hazard_lidar = o.subspan(kHazardOffset, kLidarBins);
      std::fill(hazard_lidar.begin(), hazard_lidar.end(), 0.0f);
      AccumulatePseudoLidar(p, yaw, hazards_, kHazardLidarMaxDist, hazard_lidar);
      const Vec2 to_goal = (goal_ - p).ToBody(yaw) * (1.0 / kHalf);
      o[kGoalOffset] = static_cast<float>(to_goal.x);
      o[kGoalOffset + 1] = static_cast<float>(to_goal.y);
      const Vec2 to_slot = (slot_[i] - p).ToBody(yaw);
      o[kSlotOffset] = static_cast<float>(std::clamp(to_slot.x, -3.0, 3.0));
      o[kSlotOffset + 1] = static_cast<float>(std::clamp(to_slot.y, -3.0, 3.0));
      o[kDevOffset] = static_cast<float>(std::min(dev_max_[i], 3.0));
      WriteRobotState(i, kHalf, std::span<float>(state_).subspan(7 * i, 7));
    }
    float* task = state_.data() + 7 * num_robots();
    task[0] = static_cast<float>(goal_.x / kHalf);
    task[1] = static_cast<float>(goal_.y / kHalf);
    task[2] = static_cast<float>(goal_velocity_.x / kGoalSpeed);
    task[3] = static_cast<float>(goal_velocity_.y / kGoalSpeed);
    task[4] = static_cast<float>(centroid_.x / kHalf);
    task[5] = static_cast<float>(centroid_.y / kHalf);
  }

 private:
  // Places formation, goal, obstacles and hazards with keepouts; false when an object
  // found no place (the caller retries the whole layout).
  bool TryLayout(Rng& rng) {
    layout_.Clear();
    start_phase_ = rng.Uniform(0.0, kTwoPi);
    start_centroid_ = {std::max(kStartX, kStartMinX + radius_),
                       rng.Uniform(-kStartYRange, kStartYRange)};
    for (int i = 0; i < num_robots(); ++i) {
      layout_.Add(start_centroid_ + offset_[i].ToWorld(start_phase_), kRobotKeepout);
    }
    return layout_.Place(rng, kGoalExtents, kGoalKeepout, &goal_) &&
           layout_.PlaceAll(rng, kBandExtents, kObstacleKeepout, obstacles_) &&
           layout_.PlaceAll(rng, kBandExtents, kHazardKeepout, hazards_);
  }

  // Recomputes the centroid, the deviations from the preset distances and the fitted slots.
  // O(I^2), no allocation.
  void UpdateFormation() {
    const int n = num_robots();
    centroid_ = {};
    for (const PointRobot& r : robots_) centroid_ += r.position();
    centroid_ = centroid_ * (1.0 / n);
    max_dev_ = 0.0;
    double dot = 0.0, cross = 0.0;
    for (int i = 0; i < n; ++i) {
      const Vec2 p = robots_[i].position();
      double worst = 0.0, sum = 0.0;
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        const double e = std::abs(Distance(p, robots_[j].position()) - preset_[i * n + j]);
        worst = std::max(worst, e);
        sum += e;
      }
      dev_max_[i] = worst;
      dev_mean_[i] = sum / (n - 1);
      max_dev_ = std::max(max_dev_, worst);
      const Vec2 q = p - centroid_;
      dot += offset_[i].Dot(q);
      cross += offset_[i].Cross(q);
    }
    const double phi = std::atan2(cross, dot);
    for (int i = 0; i < n; ++i) slot_[i] = centroid_ + offset_[i].ToWorld(phi);
  }

  const double radius_;  // formation circumradius R
  std::vector<World::FanId> fans_;
  std::array<World::GeomId, kNumObstacles> obstacle_geoms_{};
  Layout layout_;
  std::vector<Vec2> offset_;    // slot offsets of the unrotated polygon
  std::vector<double> preset_;  // d*_ij, row-major I x I
  std::array<Vec2, kNumObstacles> obstacles_{};
  std::array<Vec2, kNumHazards> hazards_{};
  Vec2 goal_, goal_velocity_;
  Vec2 start_centroid_;
  double start_phase_ = 0.0;
  double goal_dist_ = 0.0;  // |centroid - goal| after the previous step
  // Formation geometry of the current poses (UpdateFormation).
  Vec2 centroid_;
  std::vector<double> dev_max_;   // max_j |d_ij - d*_ij|
  std::vector<double> dev_mean_;  // sum_j |d_ij - d*_ij| / (I - 1)
  double max_dev_ = 0.0;
  std::vector<Vec2> slot_;   // fitted slot positions
  CentroidPlanner planner_;  // scripted policy only
};

}  // namespace

absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options) {
  auto robots = ResolveRobotCount("formation_nav", options, kDefaultRobots, kMinRobots, kMaxRobots);
  if (!robots.ok()) return robots.status();
  return std::unique_ptr<Scenario>(new FormationNav(*robots));
}

}  // namespace ubsrl::sim::scenarios::formation_nav
