// Per-episode lines and the summary shared by `ubsrl sim` and `ubsrl eval`.
#ifndef UBSRL_SERVER_TOOL_EPISODE_REPORT_H_
#define UBSRL_SERVER_TOOL_EPISODE_REPORT_H_

#include <string>

#include "sim/rollout.h"
#include "ubsrl/scenario.pb.h"

namespace ubsrl::tool {

// Whether `path` can be written (probed with path + ".tmp", removed again): a run fails
// early, before any episode, on an unwritable picture.
bool CanWriteFile(const std::string& path);

// Appends one episode to `summary` (and prints its line unless `quiet`).
void AddEpisode(const sim::EpisodeStats& stats, int num_robots, bool quiet,
                proto::SimSummary* summary);
// Fills the means, standard deviations, outcome rates and speed from the results.
void FinishSummary(double seconds, proto::SimSummary* summary);
void PrintEpisodeHeader();
void PrintSummary(const proto::SimSummary& summary);
// protobuf's JSON of `summary` on stdout.
void PrintJson(const proto::SimSummary& summary);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_EPISODE_REPORT_H_
