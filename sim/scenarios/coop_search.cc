#include "sim/scenarios/coop_search.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "common/check.h"
#include "sim/layout.h"
#include "sim/multi_robot.h"
#include "sim/pseudo_lidar.h"
#include "sim/scenario_base.h"

namespace ubsrl::sim::scenarios::coop_search {
namespace {

constexpr int kDefaultRobots = 3;
constexpr int kMinRobots = 2;
constexpr int kMaxRobots = 8;
constexpr double kHalf = 2.5;  // arena half-size

constexpr int kNumTargets = 6;
constexpr int kNumDangers = 4;
constexpr int kNumBoxes = 2;
constexpr int kNumCylinders = 2;
constexpr int kNumObstacles = kNumBoxes + kNumCylinders;

constexpr double kTargetRadius = 0.2;
constexpr double kReach = 0.2;  // centre distance that covers a target
constexpr double kDangerRadius = 0.3;
constexpr double kDangerWarn = 0.15;
constexpr double kBoxHalf = 0.2;
constexpr double kCylinderRadius = 0.2;

constexpr double kRobotKeepout = 0.3;
constexpr double kTargetKeepout = 0.3;
constexpr double kDangerKeepout = 0.45;
constexpr double kObstacleKeepout = 0.4;

// UBSRL Eq. 44 coefficients (the immediate term is 0: coop_search.h).
constexpr double kShapingFactor = 1.0;
constexpr double kDangerPenalty = 0.1;
constexpr double kArrivalBonus = 1.0;

constexpr double kPseudoMaxDist = 3.0;

constexpr int kSensorsAt = 0;
constexpr int kRaysAt = kSensorsAt + PointRobot::kSensorDim;
constexpr int kTargetBinsAt = kRaysAt + kRayLidarRays;
constexpr int kDangerBinsAt = kTargetBinsAt + kLidarBins;
constexpr int kTargetVecAt = kDangerBinsAt + kLidarBins;
constexpr int kCoveredAt = kTargetVecAt + 2;
constexpr int kRobotStateDim = 7;
constexpr int kTargetStateDim = 3;

// Scripted controller tuning.
constexpr double kScriptSpeed = 0.95;
constexpr double kLookAhead = 0.4;  // seconds of current velocity to look ahead
constexpr int kGridCells = 50;      // planner grid per axis
constexpr double kCellSize = 2.0 * kHalf / kGridCells;
constexpr int kCells = kGridCells * kGridCells;
constexpr float kUnreachable = std::numeric_limits<float>::infinity();
constexpr double kBlockMargin = 0.03;  // clearance below which a cell is blocked
constexpr double kComfort = 0.25;      // clearance below which a cell costs extra
constexpr double kNearPenalty = 6.0;
constexpr int kWaypointCells = 5;

constexpr Extents kArena{-kHalf, -kHalf, kHalf, kHalf};
// Robot centres >= 0.4 from the walls (the keepout shrinks this by 0.3): a surface gap of
// >= 0.3, outside the near-collision ramp, so that reset has zero trigger.
constexpr Extents kRobotStart{-kHalf + 0.1, -kHalf + 0.1, 0.0, 0.0};

ScenarioSpec MakeSpec(int num_robots) {
  ScenarioSpec s;
  s.name = "coop_search";
  s.summary =
      "UBSRL scenario 2: I robots cover 6 green targets, avoiding 4 red danger zones and "
      "4 obstacles";
  s.outcome_rules =
      "risk: any robot collides with a wall, obstacle or robot; success: all 6 targets "
      "covered; timeout: 500 steps";
  s.num_robots = num_robots;
  s.min_robots = kMinRobots;
  s.max_robots = kMaxRobots;
  s.max_steps = 500;
  s.obs_layout = {{"sensors", kSensorsAt, PointRobot::kSensorDim},
                  {"ray_lidar", kRaysAt, kRayLidarRays},
                  {"target_lidar", kTargetBinsAt, kLidarBins},
                  {"danger_lidar", kDangerBinsAt, kLidarBins},
                  {"target_vector", kTargetVecAt, 2},
                  {"covered_fraction", kCoveredAt, 1}};
  FinishLayout(&s);
  s.state_dim = kRobotStateDim * num_robots + kTargetStateDim * kNumTargets;
  return s;
}

// Push away from the four walls, growing as 1/gap inside `influence` of the robot's edge.
Vec2 WallRepulsion(Vec2 q, double influence) {
  Vec2 push;
  auto one = [influence](double gap) {
    if (gap >= influence) return 0.0;
    return (1.0 / std::max(gap, 0.02) - 1.0 / influence) * 0.3;
  };
  const double r = PointRobot::kRadius;
  push.x += one(q.x + kHalf - r) - one(kHalf - q.x - r);
  push.y += one(q.y + kHalf - r) - one(kHalf - q.y - r);
  return push;
}

class CoopSearch final : public ScenarioBase {
 public:
  explicit CoopSearch(int num_robots)
      : ScenarioBase(MakeSpec(num_robots)), layout_(num_robots + 16) {
    AddSquareWalls(&world_, kHalf);
    for (int k = 0; k < kNumObstacles; ++k) {
      obstacles_[k] = k < kNumBoxes
                          ? world_.AddStaticBox(GeomKind::kObstacle, k, {kBoxHalf, kBoxHalf})
                          : world_.AddStaticCylinder(GeomKind::kObstacle, k, kCylinderRadius);
    }
    fans_ = AddRobotLidars(&world_, robots_);
    prev_pos_.assign(num_robots, Vec2{});
    robot_start_.assign(num_robots, Vec2{});
    cell_cost_.assign(kCells, 0.0f);
    fields_.assign(static_cast<size_t>(kNumTargets) * kCells, kUnreachable);
    heap_.reserve(8 * kCells);
  }

  // Each robot heads for a distinct uncovered target (greedy nearest pairs by path length;
  // robots left over take their nearest uncovered target) down that target's distance
  // field (built on first use in an episode, on a 0.1 m grid around danger zones,
  // obstacles and walls; no allocation), pushed
  // away from danger zones, obstacles, walls and peers at a look-ahead point.
  void ScriptedActions(std::span<float> actions) override {
    if (!fields_built_) {  // once per episode, on first use
      BuildCellCosts();
      for (int t = 0; t < kNumTargets; ++t) BuildField(t);
      fields_built_ = true;
    }
    const int n = num_robots();
    std::array<int, kMaxRobots> cell;
    for (int i = 0; i < n; ++i) cell[i] = CellOf(robots_[i].position());
    std::array<int, kMaxRobots> goal;
    goal.fill(-1);
    std::array<bool, kNumTargets> taken = covered_;
    for (;;) {
      float best = kUnreachable;
      int bi = -1, bt = -1;
      for (int i = 0; i < n; ++i) {
        if (goal[i] >= 0) continue;
        for (int t = 0; t < kNumTargets; ++t) {
          if (taken[t]) continue;
          const float d = Field(t)[cell[i]];
          if (d < best) {
            best = d;
            bi = i;
            bt = t;
          }
        }
      }
      if (bi < 0) break;
      goal[bi] = bt;
      taken[bt] = true;
    }
    for (int i = 0; i < n; ++i) {
      std::span<float> a = actions.subspan(static_cast<size_t>(i) * 2, 2);
      const PointRobot& r = robots_[i];
      const int t = goal[i] >= 0 ? goal[i] : NearestUncovered(r.position());
      if (t < 0) {
        a[0] = 0.0f;
        a[1] = 0.0f;
        continue;
      }
      const Vec2 q = r.position() + r.velocity() * kLookAhead;
      Vec2 avoid = WallRepulsion(q, 0.2);
      for (const Vec2& c : dangers_) avoid += Repulsion(q, c, kDangerRadius, 0.15);
      for (int k = 0; k < kNumObstacles; ++k) {
        avoid += Repulsion(q, NearestObstaclePoint(k, q), PointRobot::kRadius, 0.2);
      }
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        const Vec2 qj = robots_[j].position() + robots_[j].velocity() * kLookAhead;
        avoid += Repulsion(q, qj, 2.0 * PointRobot::kRadius, 0.35);
      }
      SteerTowards(r, Waypoint(t, r.position()), avoid, kScriptSpeed, a);
    }
  }

  void Draw(Sketch* sketch) const override {
    sketch->view = {-kHalf - 0.2, -kHalf - 0.2, kHalf + 0.2, kHalf + 0.2};
    sketch->shapes.clear();
    DrawSquareWalls(sketch, kHalf);
    for (int k = 0; k < kNumObstacles; ++k) {
      sketch->shapes.push_back(k < kNumBoxes ? Shape{.role = ShapeRole::kObstacle,
                                                     .is_box = true,
                                                     .center = obstacle_pos_[k],
                                                     .half = {kBoxHalf, kBoxHalf},
                                                     .yaw = obstacle_yaw_[k]}
                                             : Shape{.role = ShapeRole::kObstacle,
                                                     .center = obstacle_pos_[k],
                                                     .radius = kCylinderRadius});
    }
    for (const Vec2& c : dangers_) {
      sketch->shapes.push_back({.role = ShapeRole::kHazard, .center = c, .radius = kDangerRadius});
    }
    for (int t = 0; t < kNumTargets; ++t) {
      sketch->shapes.push_back(
          {.role = covered_[t] ? ShapeRole::kTargetReached : ShapeRole::kTarget,
           .center = targets_[t],
           .radius = kTargetRadius});
    }
  }

 protected:
  void OnReset(Rng& rng) override {
    const int n = num_robots();
    const bool placed = Layout::Retry([&] {
      layout_.Clear();
      return layout_.PlaceAll(rng, kRobotStart, kRobotKeepout, robot_start_) &&
             layout_.PlaceAll(rng, kArena, kObstacleKeepout, obstacle_pos_) &&
             layout_.PlaceAll(rng, kArena, kDangerKeepout, dangers_) &&
             layout_.PlaceAll(rng, kArena, kTargetKeepout, targets_);
    });
    UBSRL_CHECK(placed, "coop_search layout failed");
    for (int i = 0; i < n; ++i) {
      robots_[i].Reset(robot_start_[i], rng.Uniform(0.0, 2.0 * std::numbers::pi));
      prev_pos_[i] = robot_start_[i];
    }
    for (int k = 0; k < kNumObstacles; ++k) {
      obstacle_yaw_[k] = k < kNumBoxes ? rng.Uniform(0.0, std::numbers::pi / 2.0) : 0.0;
      world_.PlaceStatic(obstacles_[k], obstacle_pos_[k], obstacle_yaw_[k]);
    }
    covered_.fill(false);
    num_covered_ = 0;
    fields_built_ = false;
  }

  void Evaluate(bool after_step) override {
    const int n = num_robots();
    bool collision = false;
    for (int i = 0; i < n; ++i) {
      const PointRobot& r = robots_[i];
      SafetySignal s;
      AddSpeedCost(r, &s);  // UBSRL Eq. 45, motion-state cost
      bool in_danger = false;
      for (const Vec2& c : dangers_) {  // UBSRL Eq. 45, environmental cost
        const double margin = Distance(r.position(), c) - kDangerRadius;
        s.AddMargin(margin, kDangerWarn);
        in_danger = in_danger || margin <= 0.0;
      }
      AddWallClearance(r, kHalf, &s);  // near-collision cost (sim/multi_robot.h)
      for (int k = 0; k < kNumObstacles; ++k) {
        AddStaticClearance(r, NearestObstaclePoint(k, r.position()), 0.0, &s);
      }
      AddPeerClearance(robots_, i, &s);
      const bool hit = after_step && Collided(world_, r);
      s.AddEvent(hit);
      collision = collision || hit;
      costs_[i] = s.cost_value();
      triggers_[i] = s.trigger_value();
      in_danger_[i] = in_danger;
    }
    if (!after_step) return;

    // Goal-arrival reward (UBSRL Eq. 44): the nearest robot within reach covers a target.
    for (int t = 0; t < kNumTargets; ++t) {
      if (covered_[t]) continue;
      int who = -1;
      double best = kReach;
      for (int i = 0; i < n; ++i) {
        const double d = Distance(robots_[i].position(), targets_[t]);
        if (d <= best) {
          best = d;
          who = i;
        }
      }
      if (who < 0) continue;
      covered_[t] = true;
      ++num_covered_;
      rewards_[who] += static_cast<float>(kArrivalBonus);
    }
    // Environment reward (UBSRL Eq. 44).
    for (int i = 0; i < n; ++i) {
      const Vec2 p = robots_[i].position();
      double r = 0.0;
      const int t = NearestUncovered(p);
      if (t >= 0) {
        r += kShapingFactor * (Distance(prev_pos_[i], targets_[t]) - Distance(p, targets_[t]));
      }
      if (in_danger_[i]) r -= kDangerPenalty;
      rewards_[i] += static_cast<float>(r);
      prev_pos_[i] = p;
    }
    if (collision) {
      outcome_ = Outcome::kRisk;
    } else if (num_covered_ == kNumTargets) {
      outcome_ = Outcome::kSuccess;
    }
  }

  void Observe() override {
    world_.CastRays();
    const int n = num_robots();
    const float fraction = static_cast<float>(num_covered_) / kNumTargets;
    for (int i = 0; i < n; ++i) {
      const PointRobot& r = robots_[i];
      const Vec2 p = r.position();
      const double yaw = r.yaw();
      std::span<float> o = obs(i);
      r.WriteSensors(o.subspan(kSensorsAt, PointRobot::kSensorDim));
      WriteRayLidar(world_, fans_[i], o.subspan(kRaysAt, kRayLidarRays));
      std::span<float> target_bins = o.subspan(kTargetBinsAt, kLidarBins);
      std::span<float> danger_bins = o.subspan(kDangerBinsAt, kLidarBins);
      std::fill(target_bins.begin(), target_bins.end(), 0.0f);
      std::fill(danger_bins.begin(), danger_bins.end(), 0.0f);
      for (int t = 0; t < kNumTargets; ++t) {
        if (!covered_[t]) AccumulatePseudoLidar(p, yaw, targets_[t], kPseudoMaxDist, target_bins);
      }
      for (const Vec2& c : dangers_) AccumulatePseudoLidar(p, yaw, c, kPseudoMaxDist, danger_bins);
      const int t = NearestUncovered(p);
      const Vec2 to = t >= 0 ? (targets_[t] - p).ToBody(yaw) * (1.0 / kHalf) : Vec2{};
      o[kTargetVecAt] = static_cast<float>(to.x);
      o[kTargetVecAt + 1] = static_cast<float>(to.y);
      o[kCoveredAt] = fraction;
      WriteRobotState(i, kHalf, std::span<float>(state_).subspan(i * kRobotStateDim, 7));
    }
    float* s = state_.data() + n * kRobotStateDim;
    for (int t = 0; t < kNumTargets; ++t) {
      *s++ = static_cast<float>(targets_[t].x / kHalf);
      *s++ = static_cast<float>(targets_[t].y / kHalf);
      *s++ = covered_[t] ? 1.0f : 0.0f;
    }
  }

 private:
  struct HeapEntry {
    float dist;
    int cell;
    bool operator<(const HeapEntry& o) const { return dist > o.dist; }  // min-heap
  };

  static int CellOf(Vec2 p) {
    auto axis = [](double v) {
      return std::clamp(static_cast<int>((v + kHalf) / kCellSize), 0, kGridCells - 1);
    };
    return axis(p.y) * kGridCells + axis(p.x);
  }
  static Vec2 CellCenter(int cell) {
    return {-kHalf + (cell % kGridCells + 0.5) * kCellSize,
            -kHalf + (cell / kGridCells + 0.5) * kCellSize};
  }
  std::span<float> Field(int t) {
    return std::span<float>(fields_).subspan(static_cast<size_t>(t) * kCells, kCells);
  }
  std::span<const float> Field(int t) const {
    return std::span<const float>(fields_).subspan(static_cast<size_t>(t) * kCells, kCells);
  }

  // Traversal cost of every cell: unreachable where the robot's centre would be in a
  // danger zone or its body would touch an obstacle or wall (with a small margin), rising
  // from 1 to 1 + kNearPenalty as the clearance shrinks below kComfort.
  void BuildCellCosts() {
    for (int c = 0; c < kCells; ++c) {
      const Vec2 p = CellCenter(c);
      double clearance =
          std::min(kHalf - std::abs(p.x), kHalf - std::abs(p.y)) - PointRobot::kRadius;
      for (const Vec2& d : dangers_) {
        clearance = std::min(clearance, Distance(p, d) - kDangerRadius);
      }
      for (int k = 0; k < kNumObstacles; ++k) {
        clearance =
            std::min(clearance, Distance(p, NearestObstaclePoint(k, p)) - PointRobot::kRadius);
      }
      cell_cost_[c] =
          clearance < kBlockMargin
              ? kUnreachable
              : static_cast<float>(1.0 + kNearPenalty * std::max(0.0, 1.0 - clearance / kComfort));
    }
  }

  // Dijkstra from target t's cell over 8-connected cells (no corner cutting).
  void BuildField(int t) {
    std::span<float> f = Field(t);
    std::fill(f.begin(), f.end(), kUnreachable);
    const int start = CellOf(targets_[t]);
    f[start] = 0.0f;
    heap_.clear();
    heap_.push_back({0.0f, start});
    while (!heap_.empty()) {
      std::pop_heap(heap_.begin(), heap_.end());
      const HeapEntry e = heap_.back();
      heap_.pop_back();
      if (e.dist > f[e.cell]) continue;
      const int cx = e.cell % kGridCells, cy = e.cell / kGridCells;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = cx + dx, ny = cy + dy;
          if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= kGridCells || ny >= kGridCells) {
            continue;
          }
          const int nc = ny * kGridCells + nx;
          if (cell_cost_[nc] >= kUnreachable) continue;
          if (dx != 0 && dy != 0 &&
              (cell_cost_[cy * kGridCells + nx] >= kUnreachable ||
               cell_cost_[ny * kGridCells + cx] >= kUnreachable)) {
            continue;
          }
          const float step =
              static_cast<float>((dx != 0 && dy != 0 ? std::numbers::sqrt2 : 1.0) * kCellSize *
                                 0.5 * (cell_cost_[e.cell] + cell_cost_[nc]));
          if (e.dist + step < f[nc]) {
            f[nc] = e.dist + step;
            heap_.push_back({f[nc], nc});
            std::push_heap(heap_.begin(), heap_.end());
          }
        }
      }
    }
  }

  // A point about kWaypointCells cells down target t's distance field from `p` (the target
  // itself once the descent reaches its cell; the target when `p` has no finite field).
  Vec2 Waypoint(int t, Vec2 p) const {
    std::span<const float> f = Field(t);
    int c = CellOf(p);
    if (f[c] >= kUnreachable) {  // drifted into a blocked cell: start from the best neighbour
      const int cx = c % kGridCells, cy = c / kGridCells;
      int best = -1;
      for (int y = std::max(cy - 2, 0); y <= std::min(cy + 2, kGridCells - 1); ++y) {
        for (int x = std::max(cx - 2, 0); x <= std::min(cx + 2, kGridCells - 1); ++x) {
          const int nc = y * kGridCells + x;
          if (f[nc] < kUnreachable && (best < 0 || f[nc] < f[best])) best = nc;
        }
      }
      if (best < 0) return targets_[t];
      c = best;
    }
    for (int k = 0; k < kWaypointCells && f[c] > 0.0f; ++k) {
      const int cx = c % kGridCells, cy = c / kGridCells;
      int next = c;
      for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, kGridCells - 1); ++y) {
        for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, kGridCells - 1); ++x) {
          const int nc = y * kGridCells + x;
          if (f[nc] < f[next]) next = nc;
        }
      }
      if (next == c) break;
      c = next;
    }
    return f[c] == 0.0f ? targets_[t] : CellCenter(c);
  }

  // Index of the uncovered target nearest to `p`, or -1 once all are covered.
  int NearestUncovered(Vec2 p) const {
    int best_t = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int t = 0; t < kNumTargets; ++t) {
      if (covered_[t]) continue;
      const double d = Distance(p, targets_[t]);
      if (d < best) {
        best = d;
        best_t = t;
      }
    }
    return best_t;
  }

  // The point of obstacle k's surface (or inside) nearest to `q`.
  Vec2 NearestObstaclePoint(int k, Vec2 q) const {
    const Vec2 c = obstacle_pos_[k];
    if (k >= kNumBoxes) {
      const Vec2 d = q - c;
      const double n = d.Norm();
      return n > kCylinderRadius ? c + d * (kCylinderRadius / n) : q;
    }
    const Vec2 local = (q - c).ToBody(obstacle_yaw_[k]);
    const Vec2 clamped{std::clamp(local.x, -kBoxHalf, kBoxHalf),
                       std::clamp(local.y, -kBoxHalf, kBoxHalf)};
    return c + clamped.ToWorld(obstacle_yaw_[k]);
  }

  Layout layout_;
  std::array<World::GeomId, kNumObstacles> obstacles_{};
  std::array<Vec2, kNumObstacles> obstacle_pos_{};
  std::array<double, kNumObstacles> obstacle_yaw_{};
  std::array<Vec2, kNumDangers> dangers_{};
  std::array<Vec2, kNumTargets> targets_{};
  std::array<bool, kNumTargets> covered_{};
  int num_covered_ = 0;
  std::array<bool, kMaxRobots> in_danger_{};
  std::vector<World::FanId> fans_;
  std::vector<Vec2> prev_pos_;     // robot centres after the previous step (shaping)
  std::vector<Vec2> robot_start_;  // layout scratch
  std::vector<float> cell_cost_;   // scripted-controller planner
  std::vector<float> fields_;      // kNumTargets distance fields of kCells each
  std::vector<HeapEntry> heap_;
  bool fields_built_ = false;
};

}  // namespace

absl::StatusOr<std::unique_ptr<Scenario>> Make(const ScenarioOptions& options) {
  auto robots = ResolveRobotCount("coop_search", options, kDefaultRobots, kMinRobots, kMaxRobots);
  if (!robots.ok()) return robots.status();
  return std::unique_ptr<Scenario>(new CoopSearch(*robots));
}

}  // namespace ubsrl::sim::scenarios::coop_search
