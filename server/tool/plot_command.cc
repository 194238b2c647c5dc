// `ubsrl plot --run DIR [--run DIR ...] [--out FILE.svg] [--title T]`: the learning curves of
// training runs as one SVG (curve_plot.h). Runs are grouped by (scenario, algorithm) from
// their config.pbtxt; each group is drawn as the mean over its runs with a min-max band.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "server/tool/commands.h"
#include "server/tool/curve_plot.h"
#include "server/tool/episode_report.h"
#include "server/tool/eval_curve.h"

namespace ubsrl::tool {
namespace {

struct PlotCommandOptions {
  std::vector<std::string> runs;
  std::string out, title;
};

// The runs grouped by (scenario, algorithm), groups in the order their first run was given,
// each labelled with its algorithm.
std::vector<RunGroup> GroupRuns(const std::vector<EvalCurve>& curves) {
  std::vector<std::pair<std::string, std::string>> keys;
  std::vector<RunGroup> groups;
  for (const EvalCurve& c : curves) {
    const std::pair<std::string, std::string> key(c.scenario, c.algo);
    size_t k = 0;
    while (k < keys.size() && keys[k] != key) ++k;
    if (k == keys.size()) {
      keys.push_back(key);
      groups.push_back({.label = c.algo, .run_dirs = {}});
    }
    groups[k].run_dirs.push_back(c.run_dir);
  }
  return groups;
}

int RunPlot(const PlotCommandOptions& o) {
  if (o.out.empty() && o.runs.size() > 1) {
    PrintError(
        absl::StrFormat("--out is required with several --run (%d runs given)", o.runs.size()));
    return kExitUsage;
  }
  std::vector<std::string> seen;
  for (const std::string& run : o.runs) {
    std::error_code error;
    std::string canonical = std::filesystem::weakly_canonical(run, error).string();
    if (error) canonical = run;
    if (std::find(seen.begin(), seen.end(), canonical) != seen.end()) {
      PrintError("--run: '" + run + "' is given twice");
      return kExitUsage;
    }
    seen.push_back(std::move(canonical));
  }
  if (!o.out.empty() && !CanWriteFile(o.out)) {
    PrintError("--out: cannot write '" + o.out + "'");
    return kExitUsage;
  }
  std::vector<EvalCurve> curves;
  for (const std::string& run : o.runs) {
    absl::StatusOr<EvalCurve> curve = ReadEvalCurve(run);
    if (!curve.ok()) {
      PrintError("--run: " + std::string(curve.status().message()));
      return kExitUsage;
    }
    curves.push_back(*std::move(curve));
  }
  const std::string out = o.out.empty() ? o.runs.front() + "/curves.svg" : o.out;
  if (o.out.empty() && !CanWriteFile(out)) {
    PrintError("cannot write '" + out + "' (choose another file with --out)");
    return kExitUsage;
  }
  const std::vector<RunGroup> groups = GroupRuns(curves);
  PlotReport report;
  if (absl::Status s = PlotRunGroups(groups, {.title = o.title}, out, &report); !s.ok()) {
    PrintError(std::string(s.message()));
    return absl::IsInvalidArgument(s) ? kExitUsage : kExitFailure;
  }
  std::vector<std::string> drawn;
  for (const PlotReport::Group& g : report.groups) {
    drawn.push_back(absl::StrFormat("%s (%d run%s, %d evaluation%s)", g.label, g.runs,
                                    g.runs == 1 ? "" : "s", g.evaluations,
                                    g.evaluations == 1 ? "" : "s"));
  }
  std::printf("wrote %s: %d group%s: %s\n", out.c_str(), static_cast<int>(report.groups.size()),
              report.groups.size() == 1 ? "" : "s", absl::StrJoin(drawn, ", ").c_str());
  return kExitOk;
}

}  // namespace

void AddPlotCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<PlotCommandOptions>();
  CLI::App* c = app.add_subcommand(
      "plot", "learning curves (return, cost, outcome rates) of training runs as an SVG");
  c->add_option("--run", o->runs,
                "a run directory written by `ubsrl train`; repeatable: the runs of one scenario "
                "and algorithm make one curve, their mean and min-max band")
      ->required()
      ->default_str("");
  c->add_option("--out", o->out, "the SVG file to write (default for one --run: DIR/curves.svg)");
  c->add_option("--title", o->title, "the figure's title (default: the scenario and algorithms)");
  c->callback([o, exit_code] { *exit_code = RunPlot(*o); });
}

}  // namespace ubsrl::tool
