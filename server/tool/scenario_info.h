// Conversion of scenario specs and rollout statistics to their protobuf messages.
#ifndef UBSRL_SERVER_TOOL_SCENARIO_INFO_H_
#define UBSRL_SERVER_TOOL_SCENARIO_INFO_H_

#include "sim/rollout.h"
#include "sim/scenario.h"
#include "ubsrl/scenario.pb.h"

namespace ubsrl::tool {

proto::ScenarioInfo ToProto(const sim::ScenarioSpec& spec);
proto::EpisodeResult ToProto(const sim::EpisodeStats& stats, int episode, int num_robots);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_SCENARIO_INFO_H_
