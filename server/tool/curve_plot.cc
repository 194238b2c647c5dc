#include "server/tool/curve_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <string_view>
#include <utility>

#include "absl/status/statusor.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/io/atomic_file.h"
#include "common/io/xml_escape.h"
#include "common/status.h"
#include "server/tool/commands.h"
#include "server/tool/eval_curve.h"
#include "server/tool/plot_axis.h"

namespace ubsrl::tool {
namespace {

// Layout of the 900 x 700 figure: three panels stacked over one env-step axis, the legend in a
// column to their right.
constexpr double kWidth = 900, kHeight = 700;
constexpr double kLeft = 80, kRight = 690;  // plot area, x
constexpr double kTop = 54, kPanelHeight = 166, kPanelGap = 48;
constexpr double kLegendX = 704;
// Curves are clipped this far outside a panel's frame (a dot or a line on the frame stays whole).
constexpr double kClipMargin = 5;
// How far (a share of a tick step) the last evaluation may lie past the env-step axis's end
// before the axis takes another step: distributed runs evaluate a little past each multiple of
// eval_every, and the last one should not add an empty step.
constexpr double kStepSlack = 0.03;
constexpr const char* kColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                   "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
// A cost limit this far above the highest mean cost (or above 100, whichever is more) is not
// drawn, so that the costs keep the panel's height; the legend says so.
constexpr double kLimitRange = 4.0, kLimitFloor = 100.0;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The drawn quantities, in the order of the series of a GroupCurve.
enum Metric { kReturn, kCost, kSuccess, kRisk, kTimeout, kMetrics };
struct MetricInfo {
  const char* name;  // SVG class of its lines and bands
  std::vector<double> EvalCurve::*column;
  const char* dash;  // stroke-dasharray, "" for a solid line
};
constexpr MetricInfo kMetricInfo[kMetrics] = {{"return", &EvalCurve::mean_return, ""},
                                              {"cost", &EvalCurve::mean_cost, ""},
                                              {"success", &EvalCurve::success_rate, ""},
                                              {"risk", &EvalCurve::risk_rate, "7,4"},
                                              {"timeout", &EvalCurve::timeout_rate, "2,3"}};

// Per evaluation step, the mean, min and max over a group's runs of the finite values; NaN
// where no run has one.
struct Series {
  std::vector<double> mean, lo, hi;
};

struct GroupCurve {
  std::string label;
  int runs = 0;
  std::vector<double> steps;  // per evaluation, the mean over the runs of its env step
  Series series[kMetrics];
};

// One distinct run cost limit (algorithm.cost_limit x robots) and the groups whose runs have it.
struct CostLimit {
  double total = 0, per_robot = 0;
  int robots = 0;
  std::vector<std::string> labels;
  size_t group = 0;  // index of the first group with it
};

struct Figure {
  std::string scenario, scenario_run;  // the scenario, and the first run read of it
  std::vector<int> robot_counts;       // distinct
  std::vector<GroupCurve> groups;
  std::vector<CostLimit> limits;
  std::vector<std::string> notes;
};

Series Combine(const std::vector<EvalCurve>& runs, Metric metric, size_t steps) {
  Series s;
  for (size_t i = 0; i < steps; ++i) {
    double sum = 0, lo = kNaN, hi = kNaN;
    int n = 0;
    for (const EvalCurve& run : runs) {
      const double v = (run.*kMetricInfo[metric].column)[i];
      if (!std::isfinite(v)) continue;
      sum += v;
      lo = n == 0 ? v : std::min(lo, v);
      hi = n == 0 ? v : std::max(hi, v);
      ++n;
    }
    s.mean.push_back(n > 0 ? sum / n : kNaN);
    s.lo.push_back(lo);
    s.hi.push_back(hi);
  }
  return s;
}

void AddLimit(const EvalCurve& run, const std::string& label, size_t group,
              std::vector<CostLimit>* limits) {
  auto it = std::find_if(limits->begin(), limits->end(),
                         [&](const CostLimit& l) { return l.total == run.total_cost_limit(); });
  if (it == limits->end()) {
    limits->push_back({.total = run.total_cost_limit(),
                       .per_robot = run.cost_limit,
                       .robots = run.robots,
                       .labels = {},
                       .group = group});
    it = limits->end() - 1;
  }
  if (std::find(it->labels.begin(), it->labels.end(), label) == it->labels.end()) {
    it->labels.push_back(label);
  }
}

// Reads the runs of `group` into figure->groups (see PlotRunGroups for what is refused).
absl::Status LoadGroup(const RunGroup& group, Figure* figure) {
  if (group.run_dirs.empty()) {
    return absl::InvalidArgumentError(absl::StrFormat("group '%s' has no runs", group.label));
  }
  std::vector<EvalCurve> runs;
  for (const std::string& dir : group.run_dirs) {
    UBSRL_ASSIGN_OR_RETURN(EvalCurve run, ReadEvalCurve(dir));
    if (figure->scenario_run.empty()) {
      figure->scenario = run.scenario;
      figure->scenario_run = dir;
    }
    if (run.scenario != figure->scenario) {
      return absl::InvalidArgumentError(
          absl::StrFormat("cannot draw runs of two scenarios in one plot: '%s' is %s, '%s' is %s",
                          figure->scenario_run, figure->scenario, dir, run.scenario));
    }
    runs.push_back(std::move(run));
  }
  // Evaluation i of every run must be the one due at the same multiple of eval_every (a
  // distributed run evaluates at the first batch past it, so its steps differ a little).
  const EvalCurve& first = runs.front();
  size_t steps = first.steps.size();
  for (const EvalCurve& run : runs) steps = std::min(steps, run.steps.size());
  for (const EvalCurve& run : runs) {
    if (run.eval_every != first.eval_every) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "the runs of '%s' evaluated on different schedules: '%s' every %d env steps, '%s' "
          "every %d",
          group.label, first.run_dir, first.eval_every, run.run_dir, run.eval_every));
    }
    const int64_t every = std::max<int64_t>(first.eval_every, 1);
    for (size_t i = 0; i < steps; ++i) {
      if (run.steps[i] / every == first.steps[i] / every) continue;
      return absl::InvalidArgumentError(absl::StrFormat(
          "the runs of '%s' did not evaluate at the same steps: evaluation %d of '%s' is at env "
          "step %d, of '%s' at %d (eval_every %d)",
          group.label, i + 1, first.run_dir, first.steps[i], run.run_dir, run.steps[i],
          first.eval_every));
    }
  }
  size_t most = 0;
  std::vector<std::string> shortest;
  for (const EvalCurve& run : runs) {
    most = std::max(most, run.steps.size());
    if (run.steps.size() == steps) shortest.push_back("'" + run.run_dir + "'");
  }
  if (most > steps) {
    figure->notes.push_back(absl::StrFormat(
        "runs of '%s' have up to %d evaluations, but %s only %d: drawing the first %d, which all "
        "its runs have (is a run still training?)",
        group.label, most, absl::StrJoin(shortest, ", "), steps, steps));
  }
  for (const EvalCurve& run : runs) {
    if (run.dropped_partial_line) {
      figure->notes.push_back(absl::StrFormat(
          "the last line of '%s/eval.csv' is incomplete (being written?): left out", run.run_dir));
    }
    int non_finite = 0;
    for (const MetricInfo& m : kMetricInfo) {
      non_finite +=
          static_cast<int>(std::count_if((run.*m.column).begin(), (run.*m.column).begin() + steps,
                                         [](double v) { return !std::isfinite(v); }));
    }
    if (non_finite > 0) {
      figure->notes.push_back(
          absl::StrFormat("%d value%s in '%s/eval.csv' %s not finite: not drawn", non_finite,
                          non_finite == 1 ? "" : "s", run.run_dir, non_finite == 1 ? "is" : "are"));
    }
    AddLimit(run, group.label, figure->groups.size(), &figure->limits);
    if (std::find(figure->robot_counts.begin(), figure->robot_counts.end(), run.robots) ==
        figure->robot_counts.end()) {
      figure->robot_counts.push_back(run.robots);
    }
  }
  GroupCurve curve;
  curve.label = group.label;
  curve.runs = static_cast<int>(runs.size());
  for (size_t i = 0; i < steps; ++i) {
    double sum = 0;
    for (const EvalCurve& run : runs) sum += static_cast<double>(run.steps[i]);
    curve.steps.push_back(sum / static_cast<double>(runs.size()));
  }
  for (int m = 0; m < kMetrics; ++m) curve.series[m] = Combine(runs, Metric(m), steps);
  figure->groups.push_back(std::move(curve));
  return absl::OkStatus();
}

// Ranges [begin, end) of consecutive indices where `v` is finite.
std::vector<std::pair<size_t, size_t>> FiniteRuns(const std::vector<double>& v) {
  std::vector<std::pair<size_t, size_t>> runs;
  for (size_t i = 0; i < v.size();) {
    if (!std::isfinite(v[i])) {
      ++i;
      continue;
    }
    size_t end = i;
    while (end < v.size() && std::isfinite(v[end])) ++end;
    runs.emplace_back(i, end);
    i = end;
  }
  return runs;
}

const char* ColorOf(size_t group) { return kColors[group % std::size(kColors)]; }

// The band of group `g`'s `metric` (min..max over its runs), when it has two runs or more:
// a polygon along the max forward and the min back, or a vertical bar at a lone step.
void DrawBand(std::string& out, const GroupCurve& g, size_t index, Metric metric, const Axis& x,
              const Axis& y, double opacity) {
  if (g.runs < 2) return;
  const Series& s = g.series[metric];
  for (const auto& [begin, end] : FiniteRuns(s.mean)) {
    const char* name = kMetricInfo[metric].name;
    if (end - begin == 1) {
      const double px = x.Map(g.steps[begin]);
      absl::StrAppendFormat(
          &out,
          "<line class=\"band g%d %s\" x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" "
          "y2=\"%.2f\" stroke=\"%s\" stroke-width=\"6\" stroke-opacity=\"%.2f\"/>\n",
          index, name, px, y.Map(s.lo[begin]), px, y.Map(s.hi[begin]), ColorOf(index), opacity);
      continue;
    }
    std::string points;
    for (size_t i = begin; i < end; ++i) {
      absl::StrAppendFormat(&points, "%.2f,%.2f ", x.Map(g.steps[i]), y.Map(s.hi[i]));
    }
    for (size_t i = end; i-- > begin;) {
      absl::StrAppendFormat(&points, "%.2f,%.2f ", x.Map(g.steps[i]), y.Map(s.lo[i]));
    }
    points.pop_back();
    absl::StrAppendFormat(&out,
                          "<polygon class=\"band g%d %s\" points=\"%s\" fill=\"%s\" "
                          "fill-opacity=\"%.2f\" stroke=\"none\"/>\n",
                          index, name, points, ColorOf(index), opacity);
  }
}

// Group `g`'s mean of `metric`: a polyline per stretch of finite values, a dot at a lone one.
void DrawLine(std::string& out, const GroupCurve& g, size_t index, Metric metric, const Axis& x,
              const Axis& y) {
  const MetricInfo& info = kMetricInfo[metric];
  const std::string dash =
      *info.dash ? absl::StrFormat(" stroke-dasharray=\"%s\"", info.dash) : std::string();
  const Series& s = g.series[metric];
  for (const auto& [begin, end] : FiniteRuns(s.mean)) {
    if (end - begin == 1) {
      absl::StrAppendFormat(&out,
                            "<circle class=\"line g%d %s\" cx=\"%.2f\" cy=\"%.2f\" r=\"3.5\" "
                            "fill=\"%s\"/>\n",
                            index, info.name, x.Map(g.steps[begin]), y.Map(s.mean[begin]),
                            ColorOf(index));
      continue;
    }
    std::string points;
    for (size_t i = begin; i < end; ++i) {
      absl::StrAppendFormat(&points, "%.2f,%.2f ", x.Map(g.steps[i]), y.Map(s.mean[i]));
    }
    points.pop_back();
    absl::StrAppendFormat(&out,
                          "<polyline class=\"line g%d %s\" points=\"%s\" fill=\"none\" "
                          "stroke=\"%s\" stroke-width=\"2\" stroke-linejoin=\"round\"%s/>\n",
                          index, info.name, points, ColorOf(index), dash);
  }
}

// The frame, grid, ticks and caption of one panel; opens its <g id="panel-`id`"> and a
// clipped group for the curves (CloseAxes closes both).
void OpenAxes(std::string& out, const char* id, const std::string& caption, const Axis& x,
              const Axis& y) {
  const double top = y.p_hi, bottom = y.p_lo;
  absl::StrAppendFormat(&out, "<g id=\"panel-%s\">\n", id);
  absl::StrAppendFormat(&out,
                        "<text class=\"caption\" x=\"%.0f\" y=\"%.2f\" font-size=\"13\" "
                        "font-weight=\"bold\">%s</text>\n",
                        kLeft, top - 8, io::XmlEscape(caption));
  for (int k = 0; k < y.ticks(); ++k) {
    const double py = y.Map(y.tick(k));
    absl::StrAppendFormat(&out,
                          "<line x1=\"%.0f\" y1=\"%.2f\" x2=\"%.0f\" y2=\"%.2f\" "
                          "stroke=\"#e5e5e5\"/>\n",
                          kLeft, py, kRight, py);
    absl::StrAppendFormat(&out,
                          "<text class=\"tick-y\" x=\"%.0f\" y=\"%.2f\" font-size=\"11\" "
                          "text-anchor=\"end\" dominant-baseline=\"middle\">%s</text>\n",
                          kLeft - 6, py, TickLabel(y.tick(k), y));
  }
  for (int k = 0; k < x.ticks(); ++k) {
    const double px = x.Map(x.tick(k));
    absl::StrAppendFormat(&out,
                          "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" "
                          "stroke=\"#e5e5e5\"/>\n",
                          px, top, px, bottom);
    absl::StrAppendFormat(&out,
                          "<text class=\"tick-x\" x=\"%.2f\" y=\"%.2f\" font-size=\"11\" "
                          "text-anchor=\"middle\">%s</text>\n",
                          px, bottom + 16, StepLabel(x.tick(k), x));
  }
  absl::StrAppendFormat(&out,
                        "<rect x=\"%.0f\" y=\"%.2f\" width=\"%.0f\" height=\"%.2f\" fill=\"none\" "
                        "stroke=\"#888888\"/>\n",
                        kLeft, top, kRight - kLeft, bottom - top);
  absl::StrAppendFormat(&out,
                        "<clipPath id=\"clip-%s\"><rect x=\"%.0f\" y=\"%.2f\" width=\"%.0f\" "
                        "height=\"%.2f\"/></clipPath>\n<g clip-path=\"url(#clip-%s)\">\n",
                        id, kLeft - kClipMargin, top - kClipMargin,
                        kRight - kLeft + 2 * kClipMargin, bottom - top + 2 * kClipMargin, id);
}

void CloseAxes(std::string& out) { out += "</g>\n</g>\n"; }

// The pixel rows of panel `k` (0 at the top) as a y axis over [lo, hi].
Axis PanelAxis(int k, double lo, double hi, int target) {
  const double top = kTop + k * (kPanelHeight + kPanelGap);
  return NiceAxis(lo, hi, target, top + kPanelHeight, top);
}

// The range of the finite values of `metric` over every group's min..max.
std::pair<double, double> Range(const Figure& f, Metric metric) {
  double lo = kNaN, hi = kNaN;
  for (const GroupCurve& g : f.groups) {
    for (const std::vector<double>* v : {&g.series[metric].lo, &g.series[metric].hi}) {
      for (double x : *v) {
        if (!std::isfinite(x)) continue;
        lo = std::isnan(lo) ? x : std::min(lo, x);
        hi = std::isnan(hi) ? x : std::max(hi, x);
      }
    }
  }
  return {lo, hi};
}

bool LimitOnAxis(const CostLimit& limit, double cost_max) {
  return limit.total <= std::max(kLimitRange * cost_max, kLimitFloor);
}

void LegendEntry(std::string& out, double y, const char* color, const char* dash, double width,
                 const std::string& text, const std::string& detail) {
  absl::StrAppendFormat(&out,
                        "<line x1=\"%.0f\" y1=\"%.1f\" x2=\"%.0f\" y2=\"%.1f\" stroke=\"%s\" "
                        "stroke-width=\"%.1f\"%s/>\n",
                        kLegendX, y, kLegendX + 22, y, color, width,
                        *dash ? absl::StrFormat(" stroke-dasharray=\"%s\"", dash) : "");
  absl::StrAppendFormat(&out,
                        "<text class=\"legend\" x=\"%.0f\" y=\"%.1f\" font-size=\"12\" "
                        "dominant-baseline=\"middle\">%s</text>\n",
                        kLegendX + 28, y, io::XmlEscape(text));
  if (!detail.empty()) {
    absl::StrAppendFormat(&out,
                          "<text class=\"legend-detail\" x=\"%.0f\" y=\"%.1f\" font-size=\"10.5\" "
                          "fill=\"#555555\" dominant-baseline=\"middle\">%s</text>\n",
                          kLegendX + 28, y + 14, io::XmlEscape(detail));
  }
}

std::string Number(double v) { return absl::StrFormat("%g", v); }

// "cost limit 25", with the groups' labels when the figure has several limits.
std::string LimitLabel(const Figure& f, const CostLimit& l) {
  const std::string whose =
      f.limits.size() > 1 ? " (" + absl::StrJoin(l.labels, ", ") + ")" : std::string();
  return "cost limit " + Number(l.total) + whose;
}

// Dark grey; the group's colour when the figure has several limits and only that group has
// this one.
const char* LimitColor(const Figure& f, const CostLimit& l) {
  return f.limits.size() > 1 && l.labels.size() == 1 ? ColorOf(l.group) : "#333333";
}

std::string Svg(const Figure& f, const std::string& title) {
  double last_step = 1;
  for (const GroupCurve& g : f.groups) {
    if (!g.steps.empty()) last_step = std::max(last_step, g.steps.back());
  }
  const Axis x = NiceAxis(0, last_step, 6, kLeft, kRight, kStepSlack);
  auto [return_lo, return_hi] = Range(f, kReturn);
  if (std::isnan(return_lo)) return_lo = return_hi = 0;
  const Axis y_return = PanelAxis(0, return_lo, return_hi, 5);
  auto [cost_lo, cost_hi] = Range(f, kCost);
  if (std::isnan(cost_lo)) cost_lo = cost_hi = 0;
  const double cost_max = cost_hi;
  cost_lo = std::min(cost_lo, 0.0);
  for (const CostLimit& l : f.limits) {
    if (LimitOnAxis(l, cost_max)) cost_hi = std::max(cost_hi, l.total);
  }
  if (!(cost_hi > cost_lo)) cost_hi = cost_lo + 1;
  const Axis y_cost = PanelAxis(1, cost_lo, cost_hi, 5);
  const Axis y_rates = PanelAxis(2, 0, 1, 5);

  std::string out = absl::StrFormat(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
      "viewBox=\"0 0 %.0f %.0f\" font-family=\"sans-serif\">\n"
      "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
      "<text class=\"title\" x=\"%.0f\" y=\"26\" font-size=\"17\">%s</text>\n",
      kWidth, kHeight, kWidth, kHeight, kLeft, io::XmlEscape(title));

  OpenAxes(out, "return", "mean return per evaluation episode (sum over robots)", x, y_return);
  for (size_t i = 0; i < f.groups.size(); ++i)
    DrawBand(out, f.groups[i], i, kReturn, x, y_return, 0.2);
  for (size_t i = 0; i < f.groups.size(); ++i) DrawLine(out, f.groups[i], i, kReturn, x, y_return);
  CloseAxes(out);

  OpenAxes(out, "cost", "mean cost per evaluation episode (sum over robots)", x, y_cost);
  for (size_t i = 0; i < f.groups.size(); ++i) DrawBand(out, f.groups[i], i, kCost, x, y_cost, 0.2);
  // One limit is labelled at the right end above its line (below it at the top of the panel);
  // several are drawn in their group's colour, and the legend labels them (labels in the
  // panel would cover the costs or each other).
  for (const CostLimit& l : f.limits) {
    if (!LimitOnAxis(l, cost_max)) continue;
    const double py = y_cost.Map(l.total);
    absl::StrAppendFormat(&out,
                          "<line class=\"cost-limit\" x1=\"%.0f\" y1=\"%.2f\" x2=\"%.0f\" "
                          "y2=\"%.2f\" stroke=\"%s\" stroke-width=\"1.5\" "
                          "stroke-dasharray=\"6,4\"/>\n",
                          kLeft, py, kRight, py, LimitColor(f, l));
    if (f.limits.size() > 1) continue;
    absl::StrAppendFormat(&out,
                          "<text class=\"cost-limit-label\" x=\"%.0f\" y=\"%.2f\" "
                          "font-size=\"11\" text-anchor=\"end\" fill=\"%s\">%s</text>\n",
                          kRight - 4, py - 4 < y_cost.p_hi + 12 ? py + 13 : py - 4,
                          LimitColor(f, l), io::XmlEscape(LimitLabel(f, l)));
  }
  for (size_t i = 0; i < f.groups.size(); ++i) DrawLine(out, f.groups[i], i, kCost, x, y_cost);
  CloseAxes(out);

  // Three overlapping bands of one colour would hide the lines: only the success rate's.
  const bool bands = std::any_of(f.groups.begin(), f.groups.end(),
                                 [](const GroupCurve& g) { return g.runs >= 2; });
  OpenAxes(out, "rates",
           bands ? "outcome rates of the evaluation episodes (band: success rate)"
                 : "outcome rates of the evaluation episodes",
           x, y_rates);
  for (size_t i = 0; i < f.groups.size(); ++i) {
    DrawBand(out, f.groups[i], i, kSuccess, x, y_rates, 0.15);
  }
  for (size_t i = 0; i < f.groups.size(); ++i) {
    for (Metric m : {kSuccess, kRisk, kTimeout}) DrawLine(out, f.groups[i], i, m, x, y_rates);
  }
  CloseAxes(out);
  absl::StrAppendFormat(&out,
                        "<text class=\"axis-label\" x=\"%.0f\" y=\"%.0f\" font-size=\"12\" "
                        "text-anchor=\"middle\">env steps</text>\n",
                        (kLeft + kRight) / 2, y_rates.p_lo + 32);

  // Legend: the groups beside the return panel, the cost limits beside the cost panel, the
  // line styles of the rates beside the rates panel.
  double ly = y_return.p_hi + 6;
  for (size_t i = 0; i < f.groups.size(); ++i, ly += 34) {
    const GroupCurve& g = f.groups[i];
    LegendEntry(out, ly, ColorOf(i), "", 2.5, g.label,
                g.runs >= 2 ? absl::StrFormat("band: min–max over %d seeds", g.runs)
                            : std::string("1 run"));
  }
  ly = std::max(ly, y_cost.p_hi + 6);
  for (const CostLimit& l : f.limits) {
    const std::string detail =
        absl::StrFormat("%s per robot × %d robot%s%s", Number(l.per_robot), l.robots,
                        l.robots == 1 ? "" : "s", LimitOnAxis(l, cost_max) ? "" : ", off the axis");
    LegendEntry(out, ly, LimitColor(f, l), "6,4", 1.5, LimitLabel(f, l), detail);
    ly += 34;
  }
  ly = std::max(ly, y_rates.p_hi + 6);
  for (Metric m : {kSuccess, kRisk, kTimeout}) {
    LegendEntry(out, ly, "#333333", kMetricInfo[m].dash, 2, kMetricInfo[m].name, "");
    ly += 20;
  }
  out += "</svg>\n";
  return out;
}

std::string DefaultTitle(const Figure& f) {
  std::vector<std::string> labels;
  for (const GroupCurve& g : f.groups) labels.push_back(g.label);
  const std::string robots = f.robot_counts.size() == 1 && f.robot_counts.front() > 1
                                 ? absl::StrFormat(" (%d robots)", f.robot_counts.front())
                                 : std::string();
  return absl::StrFormat("%s%s: %s", f.scenario, robots, absl::StrJoin(labels, ", "));
}

}  // namespace

absl::Status PlotRunGroups(std::span<const RunGroup> groups, const PlotOptions& options,
                           const std::string& out_path, PlotReport* report) {
  if (groups.empty()) return absl::InvalidArgumentError("no runs to plot");
  Figure figure;
  for (const RunGroup& group : groups) UBSRL_RETURN_IF_ERROR(LoadGroup(group, &figure));
  for (const std::string& note : figure.notes) PrintError("note: " + note);
  const std::string svg = Svg(figure, options.title.empty() ? DefaultTitle(figure) : options.title);
  UBSRL_RETURN_IF_ERROR(io::WriteFileAtomically(out_path, svg));
  if (report != nullptr) {
    report->groups.clear();
    for (const GroupCurve& g : figure.groups) {
      report->groups.push_back(
          {.label = g.label, .runs = g.runs, .evaluations = static_cast<int>(g.steps.size())});
    }
  }
  return absl::OkStatus();
}

}  // namespace ubsrl::tool
