// Learning curves of training runs as one SVG figure (`ubsrl plot`, `ubsrl compare`): mean
// return, mean cost (with the run's cost limit) and the success / risk / timeout rates of the
// deterministic evaluations in each run's eval.csv, against env steps.
#ifndef UBSRL_SERVER_TOOL_CURVE_PLOT_H_
#define UBSRL_SERVER_TOOL_CURVE_PLOT_H_

#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace ubsrl::tool {

// Runs drawn as one curve: typically the seeds of one (scenario, algorithm).
struct RunGroup {
  std::string label;                  // legend text
  std::vector<std::string> run_dirs;  // run folders written by `ubsrl train`
};

struct PlotOptions {
  std::string title;  // empty: "<scenario>: <label>, <label>, ..."
};

// What PlotRunGroups drew, per group in the order given.
struct PlotReport {
  struct Group {
    std::string label;
    int runs = 0;
    int evaluations = 0;  // evaluation steps drawn (common to all its runs)
  };
  std::vector<Group> groups;
};

// Reads each run's eval.csv and config.pbtxt (ReadEvalCurve), draws the curves, writes
// `out_path` atomically (io::WriteFileAtomically): a 900 x 700 self-contained SVG with three
// panels over a common env-step axis — mean return, mean cost with each distinct cost limit
// (algorithm.cost_limit x robots) as a dashed line, and the three outcome rates (solid
// success, dashed risk, dotted timeout). One colour per group: its line is the mean over its
// runs at each evaluation step, and with two or more runs a shaded band spans their min..max.
//
// The runs of a group must share their evaluation steps: evaluation k of each is the one due at
// the same multiple of eval_every (local runs evaluate exactly there, distributed ones at the
// first batch past it), and the group's point k is drawn at the mean of their steps. When
// some runs have fewer evaluations (a run still training), the evaluations all of them have
// are drawn. A value that is not finite is not drawn (the line breaks where no run of the group
// has a finite one). Such things are said on stderr, one "ubsrl: note: ..." line each, once
// the input has been read.
//
// InvalidArgument for bad input (ReadEvalCurve's refusals; no groups, a group without runs;
// runs of two scenarios, naming both; runs of one group with different eval_every or whose
// evaluation k lies in different eval_every intervals); a
// failure writing `out_path` is the writer's error (io::WriteFileAtomically; it names the file).
// `report`, when given, receives what was drawn.
absl::Status PlotRunGroups(std::span<const RunGroup> groups, const PlotOptions& options,
                           const std::string& out_path, PlotReport* report = nullptr);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_CURVE_PLOT_H_
