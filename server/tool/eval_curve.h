// One training run's learning curve: the rows of its eval.csv (one per deterministic
// evaluation, written by LearningLoop) with the columns a plot needs, and the few fields of
// its config.pbtxt that say what was trained (server/trainer/run_dir.h).
#ifndef UBSRL_SERVER_TOOL_EVAL_CURVE_H_
#define UBSRL_SERVER_TOOL_EVAL_CURVE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace ubsrl::tool {

struct EvalCurve {
  std::string run_dir;
  std::string scenario;    // config.pbtxt: scenario
  std::string algo;        // config.pbtxt: algorithm.algo
  int robots = 0;          // config.pbtxt: robots (the scenario's default when 0)
  double cost_limit = 0;   // config.pbtxt: algorithm.cost_limit, per robot and episode
  int64_t eval_every = 0;  // config.pbtxt: eval_every
  // The run's cost limit on an evaluation's mean cost (summed over robots), as
  // LearningLoop::SaveBestIfBetter uses it.
  double total_cost_limit() const { return cost_limit * robots; }

  // One entry per evaluation, in file order; `steps` strictly increase. A value that is not
  // finite in the file ("nan", "inf") is kept as it was read; `non_finite` counts them.
  std::vector<int64_t> steps;
  std::vector<double> success_rate, risk_rate, timeout_rate, mean_return, mean_cost;
  int non_finite = 0;
  // Whether the file's last line had no newline and did not parse (a row being written while
  // it was read); it is left out.
  bool dropped_partial_line = false;
};

// The eval.csv columns ReadEvalCurve needs (any others, such as the algorithm's metrics, are
// ignored).
inline constexpr const char* kEvalCurveColumns[] = {"step",         "success_rate", "risk_rate",
                                                    "timeout_rate", "mean_return",  "mean_cost"};

// Reads `run_dir`/config.pbtxt and `run_dir`/eval.csv. Every refusal is InvalidArgument and
// names the folder or file: a folder that does not exist or has no config.pbtxt (not a run
// folder), a config that does not parse, a missing eval.csv or one without any evaluation row
// (no evaluations yet), a header without one of kEvalCurveColumns, and a malformed row
// ("<file>:<line>: ..."): a wrong number of fields, a field that is not a number, a step that
// is not a non-negative integer or does not increase.
absl::StatusOr<EvalCurve> ReadEvalCurve(const std::string& run_dir);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_EVAL_CURVE_H_
