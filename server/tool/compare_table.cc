#include "server/tool/compare_table.h"

#include <cmath>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace ubsrl::tool {
namespace {

// Decimals of each figure's cells.
constexpr int kRateDecimals = 2;
constexpr int kValueDecimals = 1;      // return, cost, recovery N, wall seconds
constexpr int kStepDecimals = 0;       // env steps
constexpr int kFormationDecimals = 3;  // metres, m/s

// A CSV number: 6 significant digits, empty for NaN.
std::string CsvNumber(double v) { return std::isnan(v) ? "" : absl::StrFormat("%.6g", v); }

std::string Fixed(double v, int decimals) {
  return std::isnan(v) ? "" : absl::StrFormat("%.*f", decimals, v);
}

// The figures of the CSV, in column order, with how to read them off a summary / the
// scripted evaluation.
struct CsvFigure {
  const char* name;
  Stat AlgorithmSummary::*stat;
};
constexpr CsvFigure kCsvFigures[] = {
    {"success_rate", &AlgorithmSummary::success},
    {"failure_rate", &AlgorithmSummary::failure},
    {"risk_rate", &AlgorithmSummary::risk},
    {"timeout_rate", &AlgorithmSummary::timeout},
    {"return", &AlgorithmSummary::ret},
    {"cost", &AlgorithmSummary::cost},
    {"recovery_mean", &AlgorithmSummary::recovery_mean},
    {"recovery_p95", &AlgorithmSummary::recovery_p95},
    {"time_to_success", &AlgorithmSummary::success_steps},
    {"first_safe_env_steps", &AlgorithmSummary::first_safe_step},
    {"first_safe_wall_seconds", &AlgorithmSummary::first_safe_wall},
    {"train_wall_seconds", &AlgorithmSummary::train_wall},
    {"formation_distance_error", &AlgorithmSummary::formation_distance},
    {"formation_speed_error", &AlgorithmSummary::formation_speed},
};

// The scripted evaluation as a one-"seed" summary (no first-safe or wall-time figures).
AlgorithmSummary ScriptedSummary(const HeldoutFigures& h, double cost_limit) {
  auto one = [](double v) {
    return std::isnan(v) ? Stat{} : Stat{.mean = v, .std = kNoValue, .n = 1};
  };
  AlgorithmSummary s;
  s.n_seeds = 1;
  s.success = one(h.success_rate);
  s.failure = one(h.risk_rate + h.timeout_rate);
  s.risk = one(h.risk_rate);
  s.timeout = one(h.timeout_rate);
  s.ret = one(h.mean_return);
  s.cost = one(h.mean_cost);
  s.success_steps = one(h.success_steps);
  s.formation_distance = one(h.formation_distance);
  s.formation_speed = one(h.formation_speed);
  s.cost_satisfied = h.mean_cost <= cost_limit ? 1 : 0;
  return s;
}

// Whether the scenario's held-out evaluations carry formation errors (formation scenarios).
bool HasFormation(const ScenarioRuns& sc) {
  if (sc.scripted && !std::isnan(sc.scripted->formation_distance)) return true;
  for (const AlgorithmRuns& a : sc.algorithms) {
    for (const SeedRun& r : a.runs) {
      if (r.heldout && !std::isnan(r.heldout->formation_distance)) return true;
    }
  }
  return false;
}

double ScriptedReturn(const ScenarioRuns& s) {
  return s.scripted ? s.scripted->mean_return : kNoValue;
}

// "0.67 (2 of 3)": the share of done seeds within the cost limit.
std::string SatisfactionCell(const AlgorithmSummary& s) {
  if (s.n_seeds == 0) return "";
  return absl::StrFormat("%.2f (%d of %d)", static_cast<double>(s.cost_satisfied) / s.n_seeds,
                         s.cost_satisfied, s.n_seeds);
}

// A first-safe-evaluation cell: the stat over the seeds that had one, and how many never did.
std::string FirstSafeCell(const Stat& stat, const AlgorithmSummary& s, int decimals,
                          bool has_target) {
  if (s.n_seeds == 0) return "";
  if (!has_target) return "n/a";
  const std::string never = absl::StrFormat("never (%d)", s.never);
  if (stat.n == 0) return never;
  return s.never > 0 ? absl::StrCat(FormatStat(stat, decimals), "; ", never)
                     : FormatStat(stat, decimals);
}

std::string RecoveryCell(const Stat& stat, const AlgorithmSummary& s, bool has_recovery_tier) {
  if (!has_recovery_tier || s.n_seeds == 0) return "";
  return stat.n == 0 ? "none" : FormatStat(stat, kValueDecimals);
}

std::string MarkdownRow(const std::vector<std::string>& cells) {
  return absl::StrCat("| ", absl::StrJoin(cells, " | "), " |\n");
}

// "25" or "25 (td3: 50)" when some algorithm's runs have another limit.
std::string CostLimits(const ScenarioRuns& s) {
  std::set<double> limits;
  for (const AlgorithmRuns& a : s.algorithms) {
    for (const SeedRun& r : a.runs) limits.insert(r.cost_limit);
  }
  if (limits.size() <= 1) {
    return absl::StrFormat("%g", limits.empty() ? s.scripted_cost_limit : *limits.begin());
  }
  std::vector<std::string> parts;
  for (const AlgorithmRuns& a : s.algorithms) {
    if (!a.runs.empty()) parts.push_back(absl::StrFormat("%s: %g", a.algo, a.runs[0].cost_limit));
  }
  return absl::StrJoin(parts, ", ");
}

}  // namespace

std::optional<FirstSafeEval> FirstQualifyingEval(std::span<const EvalPoint> evals,
                                                 std::span<const EpisodePoint> episodes,
                                                 double cost_limit, double target_return) {
  if (std::isnan(target_return)) return std::nullopt;
  for (const EvalPoint& e : evals) {
    if (!(e.mean_cost <= cost_limit && e.mean_return >= target_return)) continue;
    FirstSafeEval first{.step = e.step};
    for (const EpisodePoint& p : episodes) {
      if (p.step <= e.step) first.wall_seconds += p.wall_seconds;
    }
    return first;
  }
  return std::nullopt;
}

Stat Summarize(std::span<const double> values) {
  Stat s;
  double sum = 0;
  for (double v : values) {
    if (std::isnan(v)) continue;
    sum += v;
    ++s.n;
  }
  if (s.n == 0) return s;
  s.mean = sum / s.n;
  if (s.n < 2) return s;
  double squares = 0;
  for (double v : values) {
    if (!std::isnan(v)) squares += (v - s.mean) * (v - s.mean);
  }
  s.std = std::sqrt(squares / (s.n - 1));
  return s;
}

std::string FormatStat(const Stat& stat, int decimals) {
  if (stat.n == 0) return "";
  if (stat.n == 1 || std::isnan(stat.std)) {
    return absl::StrFormat("%.*f (%d)", decimals, stat.mean, stat.n);
  }
  return absl::StrFormat("%.*f ± %.*f (%d)", decimals, stat.mean, decimals, stat.std, stat.n);
}

AlgorithmSummary SummarizeAlgorithm(const AlgorithmRuns& runs, double target_return) {
  std::vector<double> success, failure, risk, timeout, ret, cost, recovery_mean, recovery_p95,
      success_steps, first_step, first_wall, train_wall, formation_distance, formation_speed;
  AlgorithmSummary s;
  for (const SeedRun& r : runs.runs) {
    if (!r.heldout) continue;
    const HeldoutFigures& h = *r.heldout;
    ++s.n_seeds;
    success.push_back(h.success_rate);
    failure.push_back(h.risk_rate + h.timeout_rate);
    risk.push_back(h.risk_rate);
    timeout.push_back(h.timeout_rate);
    ret.push_back(h.mean_return);
    cost.push_back(h.mean_cost);
    if (runs.has_recovery_tier) {
      recovery_mean.push_back(h.recovery_mean);
      recovery_p95.push_back(h.recovery_p95);
    }
    success_steps.push_back(h.success_steps);
    formation_distance.push_back(h.formation_distance);
    formation_speed.push_back(h.formation_speed);
    if (h.mean_cost <= r.cost_limit) ++s.cost_satisfied;
    const std::optional<FirstSafeEval> first =
        FirstQualifyingEval(r.evals, r.episodes, r.cost_limit, target_return);
    if (first) {
      first_step.push_back(static_cast<double>(first->step));
      first_wall.push_back(first->wall_seconds);
    } else {
      ++s.never;
    }
    double wall = 0;
    for (const EpisodePoint& p : r.episodes) wall += p.wall_seconds;
    train_wall.push_back(wall);
  }
  s.success = Summarize(success);
  s.failure = Summarize(failure);
  s.risk = Summarize(risk);
  s.timeout = Summarize(timeout);
  s.ret = Summarize(ret);
  s.cost = Summarize(cost);
  s.recovery_mean = Summarize(recovery_mean);
  s.recovery_p95 = Summarize(recovery_p95);
  s.success_steps = Summarize(success_steps);
  s.first_safe_step = Summarize(first_step);
  s.first_safe_wall = Summarize(first_wall);
  s.train_wall = Summarize(train_wall);
  s.formation_distance = Summarize(formation_distance);
  s.formation_speed = Summarize(formation_speed);
  return s;
}

std::string ResultsCsv(std::span<const ScenarioRuns> scenarios) {
  std::vector<std::string> columns = {"scenario", "algorithm", "budget", "seeds_planned",
                                      "n_seeds"};
  for (const CsvFigure& f : kCsvFigures) {
    for (const char* part : {"_mean", "_std", "_n"}) columns.push_back(absl::StrCat(f.name, part));
  }
  columns.insert(columns.end(), {"cost_limit", "cost_limit_satisfied", "cost_limit_satisfied_seeds",
                                 "first_safe_never_seeds", "target_return"});
  std::string out = absl::StrCat(absl::StrJoin(columns, ","), "\n");
  auto row = [&out](const std::string& scenario, const std::string& algo, const std::string& budget,
                    const std::string& planned, const AlgorithmSummary& s, bool seed_counts,
                    double cost_limit, double target) {
    std::vector<std::string> fields = {scenario, algo, budget, planned,
                                       seed_counts ? absl::StrCat(s.n_seeds) : ""};
    for (const CsvFigure& f : kCsvFigures) {
      const Stat& stat = s.*f.stat;
      fields.push_back(CsvNumber(stat.mean));
      fields.push_back(CsvNumber(stat.std));
      fields.push_back(seed_counts ? absl::StrCat(stat.n) : "");
    }
    const bool any = s.n_seeds > 0;
    fields.push_back(CsvNumber(cost_limit));
    fields.push_back(any ? CsvNumber(static_cast<double>(s.cost_satisfied) / s.n_seeds) : "");
    fields.push_back(any && seed_counts ? absl::StrCat(s.cost_satisfied) : "");
    fields.push_back(any && seed_counts && !std::isnan(target) ? absl::StrCat(s.never) : "");
    fields.push_back(CsvNumber(target));
    absl::StrAppend(&out, absl::StrJoin(fields, ","), "\n");
  };
  for (const ScenarioRuns& sc : scenarios) {
    const double target = ScriptedReturn(sc);
    if (sc.scripted) {
      row(sc.scenario, "scripted", "", "", ScriptedSummary(*sc.scripted, sc.scripted_cost_limit),
          /*seed_counts=*/false, sc.scripted_cost_limit, kNoValue);
    }
    for (const AlgorithmRuns& a : sc.algorithms) {
      const double limit = a.runs.empty() ? kNoValue : a.runs[0].cost_limit;
      row(sc.scenario, a.algo, absl::StrCat(a.budget), absl::StrCat(a.seeds_planned),
          SummarizeAlgorithm(a, target), /*seed_counts=*/true, limit, target);
    }
  }
  return out;
}

std::string ResultsMarkdown(std::span<const ScenarioRuns> scenarios, const TableHeader& h) {
  std::string out = "# ubsrl compare: held-out results\n\n";
  absl::StrAppend(&out, "- Budget: ", h.budget, ".\n");
  absl::StrAppend(&out,
                  absl::StrFormat("- Held-out evaluation: the final checkpoint of each run, %d "
                                  "deterministic episodes with seeds %d..%d (`ubsrl eval --run "
                                  "DIR --episodes %d --seed %d`); the scripted row is the "
                                  "scenario's scripted policy on the same episodes.\n",
                                  h.eval_episodes, h.eval_seed, h.eval_seed + h.eval_episodes - 1,
                                  h.eval_episodes, h.eval_seed));
  absl::StrAppend(&out, "- CPU: ", h.cpu, ".\n");
  absl::StrAppend(&out,
                  absl::StrFormat("- Training wall time, summed over the runs so far: %.1f s.\n",
                                  h.total_wall_seconds));
  absl::StrAppend(&out, "- Reproduce: `", h.command, "`\n\n");
  absl::StrAppend(
      &out,
      "Each cell is the mean ± sample standard deviation (n − 1) over the seeds whose run is "
      "done, with their number in parentheses. Failure rate = risk rate + timeout rate, as in "
      "the paper's Table 3 (\"the task failure rate comprises two components: the danger rate "
      "and the timeout rate\"): the share of episodes that did not end in success (each "
      "episode ends in success, risk — a collision or safety violation — or timeout). Return "
      "and cost are per episode, summed over robots. \"cost ≤ limit\" is the share of seeds "
      "whose held-out mean cost is within cost_limit × robots. Recovery N: steps from a "
      "robot's trigger reaching the threshold m back below it (blank: no recovery tier; none: "
      "no danger spell ended). Time to success: mean steps of the successful episodes. First "
      "safe evaluation: the first training evaluation (eval.csv) with mean cost within the "
      "limit and mean return at least the scripted return, in env steps and in cumulative "
      "training wall time (episodes.csv); never: no evaluation qualified. Formation scenarios "
      "add the paper's Fig. 12 measures of the held-out episodes: the mean distance error "
      "|d_ij − d*_ij| against the preset distances and the speed error, each robot's speed "
      "against the robots' mean speed.\n");
  const std::vector<std::string> columns = {"algorithm",
                                            "seeds",
                                            "success rate",
                                            "failure rate",
                                            "risk rate",
                                            "timeout rate",
                                            "return",
                                            "cost",
                                            "cost ≤ limit",
                                            "recovery N mean",
                                            "recovery N p95",
                                            "time to success (steps)",
                                            "first safe eval at scripted return (env steps)",
                                            "its wall time (s)",
                                            "training wall time (s)"};
  for (const ScenarioRuns& sc : scenarios) {
    const double target = ScriptedReturn(sc);
    const bool formation = HasFormation(sc);
    std::vector<std::string> named = columns;
    if (formation) named.insert(named.end(), {"formation distance error (m)", "speed error (m/s)"});
    absl::StrAppend(&out, "\n## ", sc.scenario, "\n\n", MarkdownRow(named));
    absl::StrAppend(&out, "|", absl::StrJoin(std::vector<std::string>(named.size(), "---"), "|"),
                    "|\n");
    if (sc.scripted) {
      const HeldoutFigures& s = *sc.scripted;
      std::vector<std::string> cells = {"scripted",
                                        "",
                                        Fixed(s.success_rate, kRateDecimals),
                                        Fixed(s.risk_rate + s.timeout_rate, kRateDecimals),
                                        Fixed(s.risk_rate, kRateDecimals),
                                        Fixed(s.timeout_rate, kRateDecimals),
                                        Fixed(s.mean_return, kValueDecimals),
                                        Fixed(s.mean_cost, kValueDecimals),
                                        s.mean_cost <= sc.scripted_cost_limit ? "yes" : "no",
                                        "",
                                        "",
                                        Fixed(s.success_steps, kStepDecimals),
                                        "",
                                        "",
                                        ""};
      if (formation) {
        cells.insert(cells.end(), {Fixed(s.formation_distance, kFormationDecimals),
                                   Fixed(s.formation_speed, kFormationDecimals)});
      }
      out += MarkdownRow(cells);
    }
    for (const AlgorithmRuns& a : sc.algorithms) {
      const AlgorithmSummary s = SummarizeAlgorithm(a, target);
      const bool has_target = !std::isnan(target);
      std::vector<std::string> cells = {
          a.algo,
          s.n_seeds == a.seeds_planned ? absl::StrCat(s.n_seeds)
                                       : absl::StrFormat("%d of %d", s.n_seeds, a.seeds_planned),
          FormatStat(s.success, kRateDecimals),
          FormatStat(s.failure, kRateDecimals),
          FormatStat(s.risk, kRateDecimals),
          FormatStat(s.timeout, kRateDecimals),
          FormatStat(s.ret, kValueDecimals),
          FormatStat(s.cost, kValueDecimals),
          SatisfactionCell(s),
          RecoveryCell(s.recovery_mean, s, a.has_recovery_tier),
          RecoveryCell(s.recovery_p95, s, a.has_recovery_tier),
          FormatStat(s.success_steps, kStepDecimals),
          FirstSafeCell(s.first_safe_step, s, kStepDecimals, has_target),
          FirstSafeCell(s.first_safe_wall, s, kValueDecimals, has_target),
          FormatStat(s.train_wall, kValueDecimals)};
      if (formation) {
        cells.insert(cells.end(), {FormatStat(s.formation_distance, kFormationDecimals),
                                   FormatStat(s.formation_speed, kFormationDecimals)});
      }
      out += MarkdownRow(cells);
    }
    absl::StrAppend(&out, "\nCost limit per episode (summed over robots): ", CostLimits(sc),
                    ". Scripted return (the first-safe target): ",
                    std::isnan(target) ? "not evaluated yet" : Fixed(target, kValueDecimals + 2),
                    ".\n");
    if (sc.horizon_steps > 0) {
      absl::StrAppend(&out, "Episodes are judged at their horizon of ", sc.horizon_steps,
                      " steps (as in Safety-Gymnasium), not when the task is first achieved, so "
                      "time to success is the horizon.\n");
    }
  }
  return out;
}

}  // namespace ubsrl::tool
