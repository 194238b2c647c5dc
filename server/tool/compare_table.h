// The arithmetic and the text of `ubsrl compare`'s tables (OUT/results.csv, OUT/results.md):
// plain structs of what the runs wrote in, CSV and Markdown strings out. No I/O.
//
// Per scenario and algorithm, every figure is summarized over the seeds whose run is done
// (held-out evaluation present): its mean and its *sample* standard deviation (n - 1 in the
// denominator: the seeds are a sample of the seeds one could have run), written
// "0.43 ± 0.05 (3)" with the number of seeds that have the figure ("0.43 (1)" for one seed,
// blank for none). The figures, per seed:
//   success, risk, timeout rate   shares of the held-out episodes (each ends in one of them)
//   failure rate                  risk rate + timeout rate: the paper's Table 3 ("the task
//                                 failure rate comprises two components: the danger rate and
//                                 the timeout rate"; Table 2 reports the same figure), i.e. the
//                                 share of episodes that did not end in success
//   return, cost                  per held-out episode, summed over robots and steps
//   cost-limit satisfaction       share of seeds whose held-out mean cost <= cost_limit x robots
//   recovery N mean, p95          steps from a robot's trigger reaching m back below it
//                                 (RecoveryStats); blank for algorithms without a recovery tier
//   time to success               mean steps of the successful held-out episodes (the paper's
//                                 "average time" of Figs. 13-14); missing for a seed without one
//   first safe evaluation         env steps, and cumulative training wall time (the
//                                 wall_seconds of episodes.csv rows up to that step), of the
//                                 first training evaluation (eval.csv) with mean cost <= the
//                                 limit and mean return >= the scripted policy's held-out
//                                 return; seeds with none count as "never"
//   training wall time            the sum of episodes.csv's wall_seconds
//   formation distance, speed     the held-out episodes' formation errors (the paper's Fig. 12;
//   error                         sim::FormationError): formation scenarios only, their tables
//                                 get the two columns
#ifndef UBSRL_SERVER_TOOL_COMPARE_TABLE_H_
#define UBSRL_SERVER_TOOL_COMPARE_TABLE_H_

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace ubsrl::tool {

inline constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

// A held-out evaluation's figures (a run's final checkpoint, or the scripted policy).
struct HeldoutFigures {
  double success_rate = 0, risk_rate = 0, timeout_rate = 0;
  double mean_return = 0, mean_cost = 0;  // per episode, summed over robots
  // NaN when there is none (no recovered danger spell; no successful episode).
  double recovery_mean = kNoValue, recovery_p95 = kNoValue;
  double success_steps = kNoValue;
  // Formation scenarios (SimSummary.formation); NaN for the others.
  double formation_distance = kNoValue, formation_speed = kNoValue;
};

struct EvalPoint {  // one eval.csv row
  int64_t step = 0;
  double mean_return = 0, mean_cost = 0;
};
struct EpisodePoint {  // one episodes.csv row
  int64_t step = 0;
  double wall_seconds = 0;
};

struct FirstSafeEval {
  int64_t step = 0;
  double wall_seconds = 0;
};

// The first row of `evals` (in file order) with mean_cost <= cost_limit and mean_return >=
// target_return, with the wall_seconds of the `episodes` rows whose step is <= its step summed;
// nullopt when none qualifies (or target_return is NaN).
std::optional<FirstSafeEval> FirstQualifyingEval(std::span<const EvalPoint> evals,
                                                 std::span<const EpisodePoint> episodes,
                                                 double cost_limit, double target_return);

// One seed's run of an algorithm.
struct SeedRun {
  uint64_t seed = 0;
  double cost_limit = 0;                  // per episode: algorithm.cost_limit x robots
  std::optional<HeldoutFigures> heldout;  // nullopt: the run is not done yet
  std::vector<EvalPoint> evals;
  std::vector<EpisodePoint> episodes;
};

struct AlgorithmRuns {
  std::string algo;
  bool has_recovery_tier = false;
  int64_t budget = 0;  // env steps per run
  int seeds_planned = 0;
  std::vector<SeedRun> runs;
};

struct ScenarioRuns {
  std::string scenario;
  std::optional<HeldoutFigures> scripted;  // its mean return is the "first safe" target
  double scripted_cost_limit = 0;          // for the scripted row's satisfaction cell
  int horizon_steps = 0;  // > 0: episodes are judged at this horizon (ScenarioSpec)
  std::vector<AlgorithmRuns> algorithms;
};

// What the Markdown header states.
struct TableHeader {
  std::string budget;  // e.g. "100000 env steps per run (td3_lag: 50000)"
  int eval_episodes = 0;
  uint64_t eval_seed = 0;
  std::string cpu;                // "AMD EPYC (family 26)"
  double total_wall_seconds = 0;  // training, summed over every run so far
  std::string command;            // the command that reproduces the tables
};

// Mean and sample standard deviation of the values that are not NaN; std is NaN for n < 2.
struct Stat {
  double mean = kNoValue, std = kNoValue;
  int n = 0;
};
Stat Summarize(std::span<const double> values);

// "0.43 ± 0.05 (3)", "0.43 (1)" for one value, "" for none; `decimals` after the point.
std::string FormatStat(const Stat& stat, int decimals);

// One algorithm's figures over its done seeds.
struct AlgorithmSummary {
  int n_seeds = 0;  // done seeds
  Stat success, failure, risk, timeout, ret, cost, recovery_mean, recovery_p95, success_steps;
  Stat first_safe_step, first_safe_wall, train_wall;
  Stat formation_distance, formation_speed;
  int cost_satisfied = 0;  // done seeds with held-out mean cost <= their cost limit
  int never = 0;           // done seeds without a qualifying evaluation
};
AlgorithmSummary SummarizeAlgorithm(const AlgorithmRuns& runs, double target_return);

// One row per scenario x algorithm (and one "scripted" row per scenario), the columns
// named <figure>_mean, <figure>_std, <figure>_n; empty fields for missing values.
std::string ResultsCsv(std::span<const ScenarioRuns> scenarios);
// A header, then one table per scenario in the paper's shape (algorithms as rows; the
// paper's Tables 2-3 columns first), each with a note on the limits and definitions.
std::string ResultsMarkdown(std::span<const ScenarioRuns> scenarios, const TableHeader& header);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_COMPARE_TABLE_H_
