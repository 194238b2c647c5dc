// The plan of `ubsrl compare`: every (scenario, algorithm, seed) run, its config, its budget
// and where it stands, from the command's options and what OUT already holds.
//
// Order: scenario, then seed, then algorithm (as listed), so that a comparison stopped early
// covers every algorithm. Run s = 1..K of ALGO on SCENARIO lives in OUT/runs/SCENARIO/ALGO/sK
// and trains with seed K. Its config: DIR/SCENARIO_ALGO.pbtxt of --config-dir when that file
// exists, else DIR/SCENARIO.pbtxt (shared by every algorithm without a file of its own, so it
// must not set algorithm.algo), else the defaults; either way built as `ubsrl train --local
// --config FILE --scenario SCENARIO --algo ALGO --seed K` builds it (BuildConfig), with steps
// set to the budget: --budget ALGO=N, else --steps N, else the config's steps.
//
// A run is
//   new     when its folder holds no checkpoint (a folder with other files is cleared first:
//           a run that ended before its first checkpoint left nothing worth resuming);
//   resume  when its checkpoint is below the budget (`ubsrl train --resume` semantics, also
//           after the budget was raised);
//   done    when its checkpoint is at the budget (eval.csv's last row then is too, unless the
//           process died between the two writes: `final_eval_missing`), or, `archived`,
//           when the folder has no checkpoint but keeps a finished run's small files
//           (config.pbtxt, eval.csv, episodes.csv, heldout.json: what
//           deploy/bench/compare-tables.sh commits, so that a comparison goes on on another
//           machine) and heldout.json evaluates the checkpoint at the budget.
// A checkpoint past the budget, a damaged one, or one of another config is refused; so is an
// archived run of another config or budget (it cannot be resumed).
#ifndef UBSRL_SERVER_TOOL_COMPARE_PLAN_H_
#define UBSRL_SERVER_TOOL_COMPARE_PLAN_H_

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/tool/compare_table.h"
#include "ubsrl/config.pb.h"

namespace ubsrl::tool {

struct CompareOptions {
  std::string scenarios, algos;  // comma-separated names
  int seeds = 3;
  std::optional<int64_t> steps;
  std::vector<std::string> budgets;  // "ALGO=N"
  std::string config_dir;
  std::string out = "compare";
  int eval_episodes = 50;
  uint64_t eval_seed = 1001;
  bool dry_run = false;
  bool checkpoint_replay = false;  // every run's replay stores go into its checkpoints
  int jobs = 1;  // runs trained at once (each on its own thread); each gets 1/jobs of the memory
  double progress_every = 60;  // seconds between the lines of the runs in training (jobs > 1)
};

enum class RunState { kNew, kResume, kDone };

struct PlannedRun {
  std::string scenario, algo;
  uint64_t seed = 0;
  std::string dir;
  std::string config_file;      // the --config-dir file used; empty for the defaults
  proto::TrainConfig config;    // what the trainer gets (seed and steps set)
  proto::TrainConfig resolved;  // ResolveConfig(config): robots and every default written out
  int64_t budget = 0;
  RunState state = RunState::kNew;
  int64_t checkpoint_steps = 0;  // the checkpoint's env step (0 for a new run)
  bool clear_dir = false;        // new, in a folder that holds files
  bool final_eval_missing = false;
  bool archived = false;  // done, its folder kept without checkpoint.pb (see above)
};

struct ComparePlan {
  std::vector<std::string> scenarios, algos;
  std::vector<PlannedRun> runs;
  // Scenario -> its horizon, for the scenarios judged there (ScenarioSpec::judged_at_horizon).
  std::map<std::string, int> horizon_steps;
};

// The plan, or InvalidArgument with the one line to print (the flag at fault first): an
// empty or repeated name, unknown scenarios or algorithms (all of them named, with the known
// ones listed), a --budget without '=', of an unknown algorithm or one not in --algos, or
// with a count that is not a positive integer, a --config-dir that is not a directory, a
// config that does not load or validate, a run folder whose checkpoint is damaged, past its
// budget or of another config. Reads OUT, writes nothing.
absl::StatusOr<ComparePlan> PlanComparison(const CompareOptions& options);

// "new, budget 100000", "resume at 40000 of 100000", "done at 100000 of 100000".
std::string DescribeState(const PlannedRun& run);

// The `ubsrl compare` command line that makes the same plan (the names as parsed).
std::string ReproduceCommand(const CompareOptions& options, const ComparePlan& plan);

// "600 env steps per run", and the runs whose budget differs from the most common one:
// "600 env steps per run (circle td3: 900)".
std::string BudgetText(const ComparePlan& plan);

// OUT/runs/SCENARIO/ALGO/sSEED.
std::string RunFolder(const std::string& out, const std::string& scenario, const std::string& algo,
                      uint64_t seed);

// The rows of a run's eval.csv (step, mean_return, mean_cost) and episodes.csv (step,
// wall_seconds), in file order. A missing file has no rows and a line that does not parse
// (one being written) is skipped; a header without these columns is FailedPrecondition naming
// the file.
absl::StatusOr<std::vector<EvalPoint>> ReadEvalPoints(const std::string& run_dir);
absl::StatusOr<std::vector<EpisodePoint>> ReadEpisodePoints(const std::string& run_dir);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_COMPARE_PLAN_H_
