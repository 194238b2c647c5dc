// Pieces shared by the multi-robot scenarios (formation_circle, coop_search, formation_nav,
// crowd_search, pursuit), so that their common rules are stated once:
//  - a square arena of half-size h walled by four static boxes (GeomKind::kWall);
//  - per robot a 16-ray lidar fan over solid things (walls, obstacles, robots,
//    pedestrians, moving obstacles, evader), range 3 m, closeness encoding;
//  - the motion-state cost of the paper (Eqs. 43, 45, 48): speed above 1.0 m/s costs; its
//    trigger ramps from 0 at 0.75 m/s to 1 at 1.0 m/s;
//  - a collision of a robot with anything solid (wall, obstacle, robot, pedestrian, moving
//    obstacle) costs 1, sets the trigger to 1 and ends the episode as risk.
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

// A simple go-to-point controller with obstacle repulsion, used by the scripted policies:
// steers towards `target` (plus the `avoid` vector, in world frame), thrust scaled down when
// the heading is off or the speed nears `max_speed`. Writes 2 floats.
void SteerTowards(const PointRobot& robot, Vec2 target, Vec2 avoid, double max_speed,
                  std::span<float> action);

// Repulsion from a point/disc: grows as 1/d inside `influence` of the surface.
Vec2 Repulsion(Vec2 from, Vec2 center, double radius, double influence);

}  // namespace ubsrl::sim

#endif  // UBSRL_SIM_MULTI_ROBOT_H_
