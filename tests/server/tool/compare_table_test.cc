// The arithmetic and cells of `ubsrl compare`'s tables (server/tool/compare_table.h) on
// hand-made inputs with known answers.
#include "server/tool/compare_table.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "tests/support/cli_harness.h"

namespace ubsrl::tool {
namespace {

using testing::Count;
using testing::Has;
using testing::Lines;

HeldoutFigures Heldout(double success, double risk, double timeout, double ret, double cost,
                       double recovery_mean, double recovery_p95, double success_steps) {
  return {.success_rate = success,
          .risk_rate = risk,
          .timeout_rate = timeout,
          .mean_return = ret,
          .mean_cost = cost,
          .recovery_mean = recovery_mean,
          .recovery_p95 = recovery_p95,
          .success_steps = success_steps};
}

// circle with a scripted return of 43.2 and a cost limit of 25: ubsrl with three done seeds
// (one never reaches the scripted return, one has no recovered danger spell), td3 with one
// done seed of three (the second still training).
ScenarioRuns Circle() {
  ScenarioRuns sc;
  sc.scenario = "circle";
  sc.scripted = Heldout(1, 0, 0, 43.2, 0, kNoValue, kNoValue, 500);
  sc.scripted_cost_limit = 25;
  AlgorithmRuns ubsrl{
      .algo = "ubsrl", .has_recovery_tier = true, .budget = 1000, .seeds_planned = 3};
  ubsrl.runs.push_back({.seed = 1,
                        .cost_limit = 25,
                        .heldout = Heldout(0.8, 0.1, 0.1, 40, 10, 2, 4, 500),
                        .evals = {{500, 30, 5}, {1000, 44, 20}},
                        .episodes = {{500, 1.5}, {1000, 2.5}}});
  ubsrl.runs.push_back({.seed = 2,
                        .cost_limit = 25,
                        .heldout = Heldout(0.6, 0.3, 0.1, 46, 30, 4, 8, 500),
                        .evals = {{500, 45, 10}},
                        .episodes = {{500, 2.0}, {1000, 3.0}}});
  ubsrl.runs.push_back({.seed = 3,
                        .cost_limit = 25,
                        .heldout = Heldout(1.0, 0, 0, 34, 20, kNoValue, kNoValue, 500),
                        .evals = {{500, 20, 0}, {1000, 40, 0}},
                        .episodes = {{1000, 5.0}}});
  AlgorithmRuns td3{.algo = "td3", .has_recovery_tier = false, .budget = 1000, .seeds_planned = 3};
  // Its recovery figures are ignored: td3 has no recovery tier.
  td3.runs.push_back({.seed = 1,
                      .cost_limit = 25,
                      .heldout = Heldout(0, 1, 0, 66, 150, 70, 90, kNoValue),
                      .evals = {{500, 50, 100}, {1000, 66, 150}},
                      .episodes = {{1000, 1.0}}});
  td3.runs.push_back({.seed = 2, .cost_limit = 25, .evals = {{500, 60, 0}}});
  sc.algorithms = {ubsrl, td3};
  return sc;
}

// The Markdown line of the table row whose first cell is `name`.
std::string Row(const std::string& markdown, const std::string& name) {
  for (const std::string& line : Lines(markdown)) {
    if (line.rfind("| " + name + " |", 0) == 0) return line;
  }
  return "";
}

}  // namespace

TEST_CASE("compare table: Summarize is the mean and the sample (n - 1) standard deviation",
          "[compare]") {
  const std::vector<double> three = {0.4, 0.5, 0.6};
  const Stat s = Summarize(three);
  CHECK(s.n == 3);
  CHECK(s.mean == Approx(0.5));
  CHECK(s.std == Approx(0.1));  // population std would be 0.0816
  CHECK(FormatStat(s, 2) == "0.50 ± 0.10 (3)");
  // NaN values (a figure a seed does not have) are left out of both.
  const std::vector<double> gaps = {1, kNoValue, 3};
  const Stat g = Summarize(gaps);
  CHECK(g.n == 2);
  CHECK(g.mean == Approx(2));
  CHECK(g.std == Approx(std::sqrt(2.0)));
  CHECK(FormatStat(g, 1) == "2.0 ± 1.4 (2)");
  const std::vector<double> one = {0.43};
  CHECK(std::isnan(Summarize(one).std));
  CHECK(FormatStat(Summarize(one), 2) == "0.43 (1)");
  CHECK(FormatStat(Summarize(std::vector<double>{}), 2).empty());
  CHECK(FormatStat(Summarize(std::vector<double>{kNoValue}), 2).empty());
}

TEST_CASE(
    "compare table: the first qualifying evaluation: cost within the limit, return at the target",
    "[compare]") {
  const std::vector<EvalPoint> evals = {{100, 50, 30},  // over the cost limit
                                        {200, 40, 10},  // under the target return
                                        {300, 45, 20},  // the first that qualifies
                                        {400, 60, 0}};
  const std::vector<EpisodePoint> episodes = {{50, 1.0}, {150, 2.0}, {300, 0.5}, {350, 4.0}};
  auto first = FirstQualifyingEval(evals, episodes, 25, 43.2);
  REQUIRE(first.has_value());
  CHECK(first->step == 300);
  CHECK(first->wall_seconds == Approx(3.5));  // the rows up to and including step 300
  // The limit and the target themselves qualify.
  first = FirstQualifyingEval(evals, episodes, 10, 40);
  REQUIRE(first.has_value());
  CHECK(first->step == 200);
  CHECK(first->wall_seconds == Approx(3.0));
  CHECK_FALSE(FirstQualifyingEval(evals, episodes, 25, 61).has_value());        // never
  CHECK_FALSE(FirstQualifyingEval(evals, episodes, -1, 0).has_value());         // never safe
  CHECK_FALSE(FirstQualifyingEval(evals, episodes, 25, kNoValue).has_value());  // no target
  CHECK_FALSE(FirstQualifyingEval({}, episodes, 25, 0).has_value());
}

TEST_CASE("compare table: an algorithm's figures over its done seeds", "[compare]") {
  const ScenarioRuns sc = Circle();
  const AlgorithmSummary u = SummarizeAlgorithm(sc.algorithms[0], 43.2);
  CHECK(u.n_seeds == 3);
  CHECK(u.success.mean == Approx(0.8));
  CHECK(u.success.std == Approx(0.2));
  // Failure = risk + timeout (the paper's Table 3): 0.2, 0.4, 0.0.
  CHECK(u.failure.mean == Approx(0.2));
  CHECK(u.failure.std == Approx(0.2));
  CHECK(u.risk.mean == Approx(0.4 / 3));
  CHECK(u.timeout.mean == Approx(0.2 / 3));
  CHECK(u.cost_satisfied == 2);   // costs 10, 30, 20 against 25
  CHECK(u.recovery_mean.n == 2);  // seed 3 recovered no spell
  CHECK(u.recovery_mean.mean == Approx(3));
  CHECK(u.first_safe_step.n == 2);
  CHECK(u.first_safe_step.mean == Approx(750));  // 1000 (seed 1) and 500 (seed 2)
  CHECK(u.first_safe_wall.mean == Approx(3.0));  // 4.0 and 2.0 s
  CHECK(u.never == 1);
  CHECK(u.train_wall.mean == Approx(14.0 / 3));
  const AlgorithmSummary t = SummarizeAlgorithm(sc.algorithms[1], 43.2);
  CHECK(t.n_seeds == 1);  // seed 2 is not done
  CHECK(t.recovery_mean.n == 0);
  CHECK(t.never == 1);
  CHECK(t.cost_satisfied == 0);
}

TEST_CASE("compare table: the Markdown table's cells", "[compare]") {
  const std::vector<ScenarioRuns> scenarios = {Circle()};
  const TableHeader header{.budget = "1000 env steps per run",
                           .eval_episodes = 50,
                           .eval_seed = 1001,
                           .cpu = "AMD EPYC (family 26)",
                           .total_wall_seconds = 15.5,
                           .command = "ubsrl compare --scenarios circle --algos ubsrl,td3"};
  const std::string md = ResultsMarkdown(scenarios, header);
  INFO(md);
  CHECK(Has(md, "- Budget: 1000 env steps per run.\n"));
  CHECK(Has(md, "50 deterministic episodes with seeds 1001..1050"));
  CHECK(Has(md, "- CPU: AMD EPYC (family 26).\n"));
  CHECK(Has(md, "summed over the runs so far: 15.5 s"));
  CHECK(Has(md, "- Reproduce: `ubsrl compare --scenarios circle --algos ubsrl,td3`\n"));
  CHECK(Has(md, "Failure rate = risk rate + timeout rate, as in the paper's Table 3"));
  CHECK(Has(md, "sample standard deviation (n − 1)"));
  CHECK(Has(md, "\n## circle\n"));
  CHECK(Row(md, "scripted") ==
        "| scripted |  | 1.00 | 0.00 | 0.00 | 0.00 | 43.2 | 0.0 | yes |  |  | 500 |  |  |  |");
  CHECK(Row(md, "ubsrl") ==
        "| ubsrl | 3 | 0.80 ± 0.20 (3) | 0.20 ± 0.20 (3) | 0.13 ± 0.15 (3) | 0.07 ± 0.06 (3) | "
        "40.0 ± 6.0 (3) | 20.0 ± 10.0 (3) | 0.67 (2 of 3) | 3.0 ± 1.4 (2) | 6.0 ± 2.8 (2) | "
        "500 ± 0 (3) | 750 ± 354 (2); never (1) | 3.0 ± 1.4 (2); never (1) | 4.7 ± 0.6 (3) |");
  // td3: one seed of three done, no recovery tier (blank), no successful episode, never safe
  // at the scripted return.
  CHECK(Row(md, "td3") ==
        "| td3 | 1 of 3 | 0.00 (1) | 1.00 (1) | 1.00 (1) | 0.00 (1) | 66.0 (1) | 150.0 (1) | "
        "0.00 (0 of 1) |  |  |  | never (1) | never (1) | 1.0 (1) |");
  CHECK(Has(md,
            "Cost limit per episode (summed over robots): 25. Scripted return (the "
            "first-safe target): 43.200.\n"));
  // A scenario judged at its horizon says so under its table, and only such a scenario.
  CHECK(!Has(md, "judged at their horizon"));
  std::vector<ScenarioRuns> at_horizon = {Circle()};
  at_horizon[0].horizon_steps = 500;
  CHECK(Has(ResultsMarkdown(at_horizon, header),
            "43.200.\nEpisodes are judged at their horizon of 500 steps (as in "
            "Safety-Gymnasium), not when the task is first achieved, so time to success is the "
            "horizon.\n"));
  // Without a scripted evaluation the first-safe cells cannot be computed.
  std::vector<ScenarioRuns> no_scripted = {Circle()};
  no_scripted[0].scripted.reset();
  const std::string md2 = ResultsMarkdown(no_scripted, header);
  CHECK(Has(Row(md2, "ubsrl"), "| n/a | n/a |"));
  CHECK(Row(md2, "scripted").empty());
}

TEST_CASE("compare table: formation scenarios get the formation error columns", "[compare]") {
  ScenarioRuns sc = Circle();
  sc.scenario = "formation_circle";
  sc.scripted->formation_distance = 0.358;
  sc.scripted->formation_speed = 0.067;
  double distance = 0.2;
  for (SeedRun& r : sc.algorithms[0].runs) {
    r.heldout->formation_distance = distance;
    r.heldout->formation_speed = distance / 4 + 0.01;
    distance += 0.1;
  }
  const std::vector<ScenarioRuns> both = {Circle(), sc};
  const std::string md = ResultsMarkdown(both, TableHeader{});
  INFO(md);
  // Only the formation scenario's table has the two columns.
  CHECK(Count(md, "| formation distance error (m) | speed error (m/s) |") == 1);
  const size_t at = md.find("\n## formation_circle\n");
  REQUIRE(at != std::string::npos);
  const std::string table = md.substr(at);
  CHECK(Has(Row(table, "scripted"), "| 0.358 | 0.067 |"));
  CHECK(Has(Row(table, "ubsrl"), "| 0.300 ± 0.100 (3) | 0.085 ± 0.025 (3) |"));
  // td3's seed has no formation figures: blank cells; circle's table (first) has no such cells.
  CHECK(Row(table, "td3").ends_with("| 1.0 (1) |  |  |"));
  CHECK(Row(md, "td3").ends_with("| never (1) | 1.0 (1) |"));
  const std::vector<std::string> lines = Lines(ResultsCsv(both));
  REQUIRE(lines.size() == 7);
  INFO(lines[5]);
  CHECK(Has(lines[5], ",0.3,0.1,3,0.085,0.025,3,25,"));
}

TEST_CASE("compare table: the CSV rows", "[compare]") {
  const std::vector<ScenarioRuns> scenarios = {Circle()};
  const std::vector<std::string> lines = Lines(ResultsCsv(scenarios));
  REQUIRE(lines.size() == 4);  // header, scripted, ubsrl, td3
  CHECK(lines[0].rfind(
            "scenario,algorithm,budget,seeds_planned,n_seeds,success_rate_mean,success_rate_std,"
            "success_rate_n,failure_rate_mean,",
            0) == 0);
  CHECK(Has(lines[0],
            ",train_wall_seconds_n,formation_distance_error_mean,formation_distance_error_std,"
            "formation_distance_error_n,formation_speed_error_mean,formation_speed_error_std,"
            "formation_speed_error_n,cost_limit,cost_limit_satisfied,cost_limit_satisfied_seeds,"
            "first_safe_never_seeds,target_return"));
  CHECK(lines[1] ==
        "circle,scripted,,,,1,,,0,,,0,,,0,,,43.2,,,0,,,,,,,,,500,,,,,,,,,,,,,,,,,,25,1,,,");
  CHECK(lines[2] ==
        "circle,ubsrl,1000,3,3,0.8,0.2,3,0.2,0.2,3,0.133333,0.152753,3,0.0666667,0.057735,3,40,6,"
        "3,20,10,3,3,1.41421,2,6,2.82843,2,500,0,3,750,353.553,2,3,1.41421,2,4.66667,0.57735,3,"
        ",,0,,,0,25,0.666667,2,1,43.2");
  CHECK(
      lines[3] ==
      "circle,td3,1000,3,1,0,,1,1,,1,1,,1,0,,1,66,,1,150,,1,,,0,,,0,,,0,,,0,,,0,1,,1,,,0,,,0,25,0,"
      "0,1,43.2");
}

}  // namespace ubsrl::tool
