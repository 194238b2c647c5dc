#include "sim/multi_robot.h"

#include <cmath>

namespace ubsrl::sim {

namespace {

// The four wall boxes of a square arena of half-size h: half-extents and centres.
struct SquareWalls {
  Vec2 halves[4];
  Vec2 centers[4];
};

SquareWalls SquareWallBoxes(double h) {
  constexpr double kThick = 0.05;  // half thickness
  return {{{h + 2 * kThick, kThick},
           {h + 2 * kThick, kThick},
           {kThick, h + 2 * kThick},
           {kThick, h + 2 * kThick}},
          {{0, h + kThick}, {0, -h - kThick}, {h + kThick, 0}, {-h - kThick, 0}}};
}

}  // namespace

std::vector<World::GeomId> AddSquareWalls(World* world, double half_size) {
  const SquareWalls boxes = SquareWallBoxes(half_size);
  std::vector<World::GeomId> walls;
  for (int i = 0; i < 4; ++i) {
    World::GeomId g = world->AddStaticBox(GeomKind::kWall, i, boxes.halves[i]);
    world->PlaceStatic(g, boxes.centers[i]);
    walls.push_back(g);
  }
  return walls;
}

void DrawSquareWalls(Sketch* sketch, double half_size) {
  const SquareWalls boxes = SquareWallBoxes(half_size);
  for (int i = 0; i < 4; ++i) {
    sketch->shapes.push_back({.role = ShapeRole::kWall,
                              .is_box = true,
                              .center = boxes.centers[i],
                              .half = boxes.halves[i]});
  }
}

std::vector<World::FanId> AddRobotLidars(World* world, std::span<const PointRobot> robots) {
  std::vector<World::FanId> fans;
  for (const PointRobot& r : robots) {
    fans.push_back(world->AddRayFan(r.body(), kRayLidarRays, kRayLidarRange, kSolidKinds));
  }
  return fans;
}

void WriteRayLidar(const World& world, World::FanId fan, std::span<float> out) {
  std::span<const float> c = world.FanCloseness(fan);
  std::copy(c.begin(), c.end(), out.begin());
}

bool Collided(const World& world, const PointRobot& robot) {
  for (const Contact& c : world.Contacts(robot.body())) {
    if (kCollisionKinds & KindBit(c.kind)) return true;
  }
  return false;
}

void SteerTowards(const PointRobot& robot, Vec2 target, Vec2 avoid, double max_speed,
                  std::span<float> action) {
  const Vec2 p = robot.position();
  Vec2 to = target - p;
  const double dist = to.Norm();
  Vec2 dir = dist > 1e-9 ? to * (1.0 / dist) : Vec2{};
  dir += avoid;
  const double err = WrapAngle(dir.Angle() - robot.yaw());
  action[1] = static_cast<float>(std::clamp(2.5 * err, -1.0, 1.0));
  const double speed = robot.speed();
  double thrust = std::cos(err) * std::clamp(dist / 0.5, 0.2, 1.0);
  // Damping force at speed v is 2v; thrust 4a. Hold speed near max_speed.
  const double hold = (PointRobot::kDamping * max_speed) / PointRobot::kMaxThrust;
  if (speed > 0.9 * max_speed) thrust = std::min(thrust, hold * 0.8);
  action[0] = static_cast<float>(std::clamp(thrust, -0.3, 1.0));
}

Vec2 Repulsion(Vec2 from, Vec2 center, double radius, double influence) {
  const Vec2 d = from - center;
  const double n = d.Norm();
  const double gap = n - radius;
  if (n < 1e-9 || gap >= influence) return {};
  const double g = std::max(gap, 0.02);
  return d * ((1.0 / n) * (1.0 / g - 1.0 / influence) * 0.3);
}

}  // namespace ubsrl::sim
