// Per-episode lines and the summary shared by `ubsrl sim` and `ubsrl eval`.
#ifndef UBSRL_SERVER_TOOL_EPISODE_REPORT_H_
#define UBSRL_SERVER_TOOL_EPISODE_REPORT_H_

#include <string>

#include "absl/status/status.h"
#include "google/protobuf/message.h"
#include "sim/rollout.h"
#include "sim/scenario.h"
#include "ubsrl/scenario.pb.h"

namespace ubsrl::tool {

// Whether `path` can be written: not a directory, and a probe file path + ".probe" can be
// created (and is removed again). A run fails early, before any episode, on an unwritable
// picture.
bool CanWriteFile(const std::string& path);

// Appends one episode to `summary` (and prints its line unless `quiet`).
void AddEpisode(const sim::EpisodeStats& stats, int num_robots, bool quiet,
                proto::SimSummary* summary);
// Fills the means, standard deviations, outcome rates and speed from the results.
void FinishSummary(double seconds, proto::SimSummary* summary);
// The mean length (env steps) of the summary's successful episodes: the paper's "average
// time" to complete a task (Figs. 13-14). NaN when none succeeded.
double MeanSuccessSteps(const proto::SimSummary& summary);
void PrintEpisodeHeader();
void PrintSummary(const proto::SimSummary& summary);
// protobuf's JSON of `message` on stdout, every field written out.
void PrintJson(const google::protobuf::Message& message);

// The most episodes RunEpisodes draws.
constexpr int kMaxRenderedEpisodes = 6;

// Runs `episodes` episodes of `policy` with seeds seed, seed + 1, ..., fills `summary` (and
// prints the header and a line per episode unless `quiet`), and draws the first
// kMaxRenderedEpisodes episodes into `render` under `title` when `render` is set. The error
// is the picture's write failure.
absl::Status RunEpisodes(sim::Scenario& scenario, sim::ActionSource& policy, uint64_t seed,
                         int episodes, const std::string& render, const std::string& title,
                         bool quiet, proto::SimSummary* summary);
// After RunEpisodes: the summary line and, with `render`, where the picture went.
void PrintRunReport(const proto::SimSummary& summary, const std::string& render);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_EPISODE_REPORT_H_
