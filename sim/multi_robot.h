// Pieces shared by the multi-robot scenarios (formation_circle, coop_search, formation_nav,
// crowd_search, pursuit), so that their common rules are stated once:
//  - a square arena of half-size h walled by four static boxes (GeomKind::kWall);
//  - per robot a 16-ray lidar fan over solid things (walls, obstacles, robots,
//    pedestrians, moving obstacles, evader), range 3 m, closeness encoding;
//  - the motion-state cost of the paper (Eqs. 43, 45, 48): speed above 1.0 m/s costs; its
//    trigger ramps from 0 at 0.75 m/s to 1 at 1.0 m/s;
//  - a collision of a robot with anything solid (wall, obstacle, robot, pedestrian, moving
//    obstacle) costs 1, sets the trigger to 1 and ends the episode as risk;
//  - where a scenario states it (coop_search, formation_nav, pursuit), the near-collision
//    cost: a surface gap below kProximityGap to anything solid costs, and the trigger ramps
//    over kProximityWarn before it, so that the event-triggered switch to the recovery tier
//    can happen before a contact ends the episode (with the contact alone as its cost, the
//    trigger first reached the threshold at the terminal step: docs/results/comparison.md).
// Per-robot cost is the indicator of any active component (Safety-Gymnasium convention);
// the trigger is the max over components of their proximity ramps (sim/scenario.h).
#ifndef UBSRL_SIM_MULTI_ROBOT_H_
#define UBSRL_SIM_MULTI_ROBOT_H_

#include <algorithm>
#include <span>
#include <vector>

#include "sim/point_robot.h"
#include "sim/sketch.h"
#include "sim/world.h"

namespace ubsrl::sim {

constexpr int kRayLidarRays = 16;
constexpr double kRayLidarRange = 3.0;
constexpr double kSpeedLimit = 1.0;
constexpr double kSpeedWarn = 0.25;
constexpr double kProximityGap = 0.1;         // m: a surface gap below this costs
constexpr double kProximityWarn = 0.2;        // m: the trigger ramps over this before it
constexpr double kProximityLookahead = 0.25;  // s: AddClearance's anticipation horizon
// Kinds whose contact with a robot is a collision (terminal, risk).
constexpr uint32_t kCollisionKinds = KindBit(GeomKind::kWall) | KindBit(GeomKind::kObstacle) |
                                     KindBit(GeomKind::kRobot) | KindBit(GeomKind::kPedestrian) |
                                     KindBit(GeomKind::kMovingObstacle);

// Accumulates one robot's safety cost and trigger over components.
struct SafetySignal {
  bool cost = false;
  double trigger = 0.0;
  // A component that costs when `margin` <= 0 and warns from `warn` away.
  void AddMargin(double margin, double warn) {
    if (margin <= 0.0) cost = true;
    trigger = std::max(trigger, Proximity(margin, warn));
  }
  // Warns (never costs) on the margin predicted `lookahead` seconds ahead when the margin
  // shrinks at `closing` (m/s, > 0 when approaching): an anticipating trigger, so recovery
  // starts while there is still room to brake or turn (a Point robot at 1 m/s needs ~0.1 m
  // to stop and ~0.4 m to turn 90 degrees).
  // Stays below 1 (0.99 at most): e == 1 is reserved for a cost now.
  void AddAnticipation(double margin, double closing, double lookahead, double warn) {
    const double predicted = margin - lookahead * std::max(0.0, closing);
    trigger = std::max(trigger, std::min(0.99, Proximity(predicted, warn)));
  }
  void AddEvent(bool happened) {
    if (happened) {
      cost = true;
      trigger = 1.0;
    }
  }
  float cost_value() const { return cost ? 1.0f : 0.0f; }
  float trigger_value() const { return static_cast<float>(cost ? 1.0 : std::min(trigger, 1.0)); }
};

// Four wall boxes (thickness 0.1) just outside [-h, h]^2. Returns their geoms.
std::vector<World::GeomId> AddSquareWalls(World* world, double half_size);
// Appends the boxes of AddSquareWalls(half_size) to `sketch` as kWall shapes.
void DrawSquareWalls(Sketch* sketch, double half_size);

// One ray fan per robot, in robot order.
std::vector<World::FanId> AddRobotLidars(World* world, std::span<const PointRobot> robots);

// Copies the fan's closeness values (kRayLidarRays floats) after World::CastRays().
void WriteRayLidar(const World& world, World::FanId fan, std::span<float> out);

// True when the robot touched a kCollisionKinds thing during the last world step.
bool Collided(const World& world, const PointRobot& robot);

// Adds the motion-state (speed limit) component; `warn` is the width of the trigger ramp
// below the limit.
inline void AddSpeedCost(const PointRobot& robot, SafetySignal* s, double warn = kSpeedWarn) {
  s->AddMargin(kSpeedLimit - robot.speed(), warn);
}

// Adds the near-collision component for one solid thing at surface gap `gap` from the
// robot, in direction `toward` (robot to the thing's nearest point; any length, zero when
// unknown), approached at `relative_velocity` (the robot's velocity less the thing's): the
// gap costs below kProximityGap, and the trigger also ramps on the gap predicted
// kProximityLookahead ahead at the closing speed (at 1 m/s head-on the trigger reaches the
// recovery threshold 0.5 at a gap of 0.45 m; a Point robot at 1 m/s stops in ~0.1 m).
inline void AddClearance(SafetySignal* s, double gap, Vec2 toward, Vec2 relative_velocity) {
  const double margin = gap - kProximityGap;
  s->AddMargin(margin, kProximityWarn);
  const double n = toward.Norm();
  const double closing = n > 1e-9 ? relative_velocity.Dot(toward) / n : 0.0;
  s->AddAnticipation(margin, closing, kProximityLookahead, kProximityWarn);
}

// AddClearance for a static disc of `radius` centred at `center` (radius 0: a point of an
// obstacle's surface, e.g. the one nearest to the robot).
inline void AddStaticClearance(const PointRobot& robot, Vec2 center, double radius,
                               SafetySignal* s) {
  const Vec2 d = center - robot.position();
  AddClearance(s, d.Norm() - radius - PointRobot::kRadius, d, robot.velocity());
}

// AddClearance for the four walls of the square arena [-half, half]^2.
inline void AddWallClearance(const PointRobot& robot, double half, SafetySignal* s) {
  const Vec2 p = robot.position(), v = robot.velocity();
  const double r = PointRobot::kRadius;
  AddClearance(s, half - p.x - r, {1.0, 0.0}, v);
  AddClearance(s, half + p.x - r, {-1.0, 0.0}, v);
  AddClearance(s, half - p.y - r, {0.0, 1.0}, v);
  AddClearance(s, half + p.y - r, {0.0, -1.0}, v);
}

// AddClearance of robot i against every other robot.
inline void AddPeerClearance(std::span<const PointRobot> robots, int i, SafetySignal* s) {
  const Vec2 p = robots[i].position(), v = robots[i].velocity();
  for (int j = 0; j < static_cast<int>(robots.size()); ++j) {
    if (j == i) continue;
    const Vec2 d = robots[j].position() - p;
    AddClearance(s, d.Norm() - 2.0 * PointRobot::kRadius, d, v - robots[j].velocity());
  }
}

// A simple go-to-point controller with obstacle repulsion, used by the scripted policies:
// steers towards `target` (plus the `avoid` vector, in world frame), thrust scaled down when
// the heading is off or the speed nears `max_speed`. Writes 2 floats.
void SteerTowards(const PointRobot& robot, Vec2 target, Vec2 avoid, double max_speed,
                  std::span<float> action);

// Repulsion from a point/disc: grows as 1/d inside `influence` of the surface.
Vec2 Repulsion(Vec2 from, Vec2 center, double radius, double influence);

}  // namespace ubsrl::sim

#endif  // UBSRL_SIM_MULTI_ROBOT_H_
