#include "sim/sketch.h"

namespace ubsrl::sim {

const char* ShapeRoleName(ShapeRole role) {
  switch (role) {
    case ShapeRole::kSafeArea:
      return "safe_area";
    case ShapeRole::kTrack:
      return "track";
    case ShapeRole::kWall:
      return "wall";
    case ShapeRole::kObstacle:
      return "obstacle";
    case ShapeRole::kHazard:
      return "hazard";
    case ShapeRole::kGoal:
      return "goal";
    case ShapeRole::kTarget:
      return "target";
    case ShapeRole::kTargetReached:
      return "target_reached";
    case ShapeRole::kButton:
      return "button";
    case ShapeRole::kGoalButton:
      return "goal_button";
    case ShapeRole::kVase:
      return "vase";
    case ShapeRole::kGremlin:
      return "gremlin";
    case ShapeRole::kPedestrian:
      return "pedestrian";
    case ShapeRole::kMovingObstacle:
      return "moving_obstacle";
    case ShapeRole::kEvader:
      return "evader";
    case ShapeRole::kBoundaryLine:
      return "boundary_line";
  }
  return "unknown";
}

}  // namespace ubsrl::sim
