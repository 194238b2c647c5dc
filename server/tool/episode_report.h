// Per-episode lines and the summary shared by `ubsrl sim` and `ubsrl eval`.
#ifndef UBSRL_SERVER_TOOL_EPISODE_REPORT_H_
#define UBSRL_SERVER_TOOL_EPISODE_REPORT_H_

#include <string>

#include "sim/rollout.h"
#include "sim/scenario.h"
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

// Runs `episodes` episodes of `policy` with seeds seed, seed + 1, ...; prints a line per
// episode and the summary (or the JSON of `summary` when `json`), and draws the first
// episodes into `render` under `title` when `render` is set. Returns the exit code.
int RunAndReport(sim::Scenario& scenario, sim::ActionSource& policy, uint64_t seed, int episodes,
                 const std::string& render, const std::string& title, bool json,
                 proto::SimSummary* summary);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_EPISODE_REPORT_H_
