// Episode pictures: an EpisodeTrace records what a person needs to see (the scene at the
// start and end, every robot's path with each step marked safe or unsafe, the trails of
// moving things) and WriteSvg draws one panel per episode into a standalone SVG file.
// Recording calls Scenario::Draw() every step and allocates: for tools, not training.
#ifndef UBSRL_SIM_RENDER_H_
#define UBSRL_SIM_RENDER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "sim/scenario.h"
#include "sim/sketch.h"

namespace ubsrl::sim {

class EpisodeTrace {
 public:
  void Begin(const Scenario& scenario, uint64_t seed);
  void Record(const Scenario& scenario);
  void End(const Scenario& scenario, double episode_return, double episode_cost);

  struct RobotPath {
    std::vector<Vec2> points;     // start position, then one per step
    std::vector<uint8_t> unsafe;  // per step: cost 1 on that step
  };

  std::string scenario_name;
  uint64_t seed = 0;
  Outcome outcome = Outcome::kRunning;
  double episode_return = 0.0;
  double episode_cost = 0.0;
  int steps = 0;
  Sketch start;
  Sketch end;
  std::vector<RobotPath> robots;
  std::vector<std::vector<Vec2>> trails;  // per moving shape of `start`, its centres

 private:
  Sketch scratch_;
};

// Writes the episodes as a grid of panels (at most `max_panels`) with a title and a legend,
// replacing `path` atomically (io::WriteFileAtomically). Returns Unavailable naming the file
// when it cannot be written.
absl::Status WriteSvg(const std::string& path, const std::string& title,
                      const std::vector<EpisodeTrace>& episodes, int max_panels = 6);

}  // namespace ubsrl::sim

#endif  // UBSRL_SIM_RENDER_H_
