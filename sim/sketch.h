// A scene as plain shapes, produced by Scenario::Draw() for the renderer and for tests.
#ifndef UBSRL_SIM_SKETCH_H_
#define UBSRL_SIM_SKETCH_H_

#include <cstdint>
#include <vector>

#include "sim/geometry.h"

namespace ubsrl::sim {

enum class ShapeRole : uint8_t {
  kSafeArea,        // region robots must stay in (drawn as a light outline)
  kTrack,           // a path to follow (circle tasks)
  kWall,            // solid, static
  kObstacle,        // solid, static
  kHazard,          // non-colliding cost region
  kGoal,            // non-colliding goal region
  kTarget,          // search target not yet reached
  kTargetReached,   // search target already reached
  kButton,          // solid button (not the goal one)
  kGoalButton,      // the button to press now
  kVase,            // solid, pushable
  kGremlin,         // solid, moving on a script
  kPedestrian,      // solid, moving on a script
  kMovingObstacle,  // solid, moving on a script
  kEvader,          // the scripted robot being pursued
  kBoundaryLine,    // a cost boundary drawn as a line (Circle's |x| = 1.125)
};
const char* ShapeRoleName(ShapeRole role);

struct Shape {
  ShapeRole role = ShapeRole::kObstacle;
  bool is_box = false;  // false: disc of `radius`; true: box of `half` rotated by `yaw`
  Vec2 center;
  double radius = 0.0;
  Vec2 half;
  double yaw = 0.0;
  bool moves = false;  // changes during the episode (drawn as a trail)
};

struct Sketch {
  Extents view;  // the region worth drawing
  std::vector<Shape> shapes;
};

}  // namespace ubsrl::sim

#endif  // UBSRL_SIM_SKETCH_H_
