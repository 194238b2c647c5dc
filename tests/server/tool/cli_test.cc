// The `ubsrl` tool through the built binary (UBSRL_BIN, set by ubsrl_test): `scenarios`,
// `sim` and `eval` output, pictures, help and version, and for every kind of bad input one
// "ubsrl: ..." line naming the problem with exit code 2 (tests/support/cli_harness.h).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/cli_harness.h"
#include "tests/support/tiny_run.h"

namespace ubsrl::tool {
namespace {

using testing::Cli;
using testing::CliRun;
using testing::Count;
using testing::Has;
using testing::RequireUsageError;
using testing::TrainTinyRun;
using Run = CliRun;

}  // namespace

TEST_CASE("scenarios lists all eight, as text and JSON", "[cli]") {
  Cli cli;
  const Run text = cli("scenarios");
  CHECK(text.code == 0);
  for (const char* name : {"circle", "goal", "button", "formation_circle", "coop_search",
                           "formation_nav", "crowd_search", "pursuit"}) {
    CHECK(text.out.find(name) != std::string::npos);
  }
  const Run json = cli("scenarios --json");
  CHECK(json.code == 0);
  CHECK(Count(json.out, "\"obsDim\"") == 8);
  CHECK(json.out.find("\"name\": \"goal\"") != std::string::npos);
}

TEST_CASE("sim prints one line per episode, a summary, JSON and a picture", "[cli]") {
  Cli cli;
  const Run r = cli("sim --scenario goal --policy scripted --episodes 3 --seed 7 --render " +
                    cli.path("goal.svg"));
  INFO(r.out);
  CHECK(r.code == 0);
  CHECK(r.out.find("summary: return") != std::string::npos);
  CHECK(r.out.find("rendered 3 of 3") != std::string::npos);
  std::ifstream svg(cli.path("goal.svg"));
  std::stringstream content;
  content << svg.rdbuf();
  CHECK(content.str().rfind("<svg", 0) == 0);
  CHECK(Count(content.str(), "seed ") == 3);  // one caption per panel
  const Run json = cli("sim --scenario formation_circle --robots 4 --episodes 2 --json");
  CHECK(json.code == 0);
  CHECK(json.out.find("\"robots\": 4") != std::string::npos);
  CHECK(Count(json.out, "\"outcome\"") == 2);
}

TEST_CASE("bad input gives one error line naming the problem and exit code 2", "[cli]") {
  Cli cli;
  struct Case {
    std::string args;
    std::vector<std::string> says;
  };
  const std::vector<Case> cases = {
      {"", {"a command is required", "scenarios, sim, train, eval, status"}},
      {"frobnicate", {"unknown command 'frobnicate'", "scenarios, sim, train, eval, status"}},
      {"--frob", {"--frob"}},
      {"sim --scenario nope", {"--scenario", "unknown scenario 'nope'"}},
      {"sim --scenario circle --robots 3",
       {"--robots", "scenario circle has exactly 1 robot(s), not 3"}},
      {"sim --scenario formation_nav --robots 9", {"--robots", "formation_nav takes", "not 9"}},
      {"sim --scenario goal --robots -2", {"sim", "--robots", "-2"}},
      {"sim --scenario goal --episodes -1", {"--episodes", "-1"}},
      {"sim --scenario goal --episodes 0", {"--episodes", "0", "1 to 1000000"}},
      {"sim --scenario goal --episodes", {"--episodes", "missing"}},
      {"sim --scenario goal --episodes abc", {"--episodes", "abc"}},
      {"sim --scenario goal --seed -1", {"--seed", "-1"}},
      {"sim --scenario goal --policy clever", {"--policy", "clever"}},
      {"sim", {"sim", "--scenario is required"}},
      {"sim --scenario goal extra", {"sim", "not expected", "extra"}},
      {"sim --scenario goal --frob 3", {"sim", "not expected", "--frob"}},
      {"sim --scenario goal --render /nonexistent-dir/x.svg",
       {"--render", "cannot write '/nonexistent-dir/x.svg'"}},
      {"sim --scenario goal --render /tmp", {"--render", "cannot write '/tmp'"}},
      // A flag of another command is refused by name, not silently ignored.
      {"sim --scenario goal --run x", {"sim", "not expected", "--run"}},
      {"scenarios --scenario goal", {"scenarios", "not expected", "--scenario"}},
      {"eval", {"eval", "--run is required"}},
      {"eval --run /nonexistent-run-dir",
       {"--run", "'/nonexistent-run-dir' is not a run directory"}},
      {"eval --run /nonexistent-run-dir --policy scripted", {"eval", "not expected", "--policy"}},
      {"eval --run /nonexistent-run-dir --episodes 0", {"--episodes", "0"}},
      {"eval --run /nonexistent-run-dir --trace /nonexistent-dir/trace.csv",
       {"--trace", "cannot write '/nonexistent-dir/trace.csv'"}},
      {"train --local --out " + cli.path("r") + " --render f.svg",
       {"train", "not expected", "--render"}},
  };
  for (const Case& c : cases) {
    INFO("ubsrl " << c.args);
    RequireUsageError(cli(c.args), c.says);
  }
  CHECK_FALSE(std::filesystem::exists(cli.path("r")));
  CHECK_FALSE(std::filesystem::exists("f.svg"));
}

TEST_CASE("ubsrl --help and --version print to stdout and exit 0", "[cli]") {
  Cli cli;
  const Run top = cli("--help");
  INFO(top.both());
  CHECK(top.code == 0);
  CHECK(top.err.empty());
  CHECK(Has(top.out, "Usage: ubsrl [OPTIONS] SUBCOMMAND"));
  for (const char* command : {"scenarios", "sim", "train", "eval", "status"}) {
    CHECK(Has(top.out, command));
  }
  struct Flags {
    std::string command;
    std::vector<std::string> shows;  // flags with their defaults, as CLI11 prints them
  };
  const std::vector<Flags> commands = {
      {"scenarios", {"--json"}},
      {"sim",
       {"--scenario TEXT REQUIRED", "--robots", "--seed UINT:NONNEGATIVE=1", "--episodes", "=10",
        "--policy", "=random", "--render", "--json"}},
      {"train",
       {"--local", "--out TEXT REQUIRED", "--config", "--resume", "--scenario", "--algo", "--steps",
        "--seed", "--robots", "exit 3"}},
      {"eval",
       {"--run TEXT REQUIRED", "--episodes", "=10", "--seed UINT:NONNEGATIVE=1", "--best",
        "--render", "--json", "--critic", "--trace"}},
  };
  for (const Flags& f : commands) {
    INFO(f.command);
    const Run help = cli(f.command + " --help");
    INFO(help.both());
    CHECK(help.code == 0);
    CHECK(help.err.empty());
    CHECK(Has(help.out, "Usage: ubsrl " + f.command + " [OPTIONS]"));
    for (const std::string& flag : f.shows) CHECK(Has(help.out, flag));
    // Only its own flags: no other command's.
    if (f.command != "eval") CHECK_FALSE(Has(help.out, "--critic"));
    if (f.command != "sim") CHECK_FALSE(Has(help.out, "--policy"));
  }
  const Run version = cli("--version");
  CHECK(version.code == 0);
  CHECK(version.out == std::string("ubsrl ") + UBSRL_TEST_VERSION + " (" + UBSRL_TEST_BUILD_TYPE +
                           " build, " + UBSRL_TEST_CODEGEN + " code, sanitizer " +
                           UBSRL_TEST_SANITIZER + ")\n");
}

// docs/cli.md is the tools' own help: each `ubsrl CMD --help`, `ubsrl-learner --help` and
// `ubsrl-actor --help` appears in it verbatim, so the two cannot drift apart.
TEST_CASE("docs/cli.md matches ubsrl CMD --help", "[cli]") {
  Cli cli;
  const std::string doc = testing::ReadText(std::string(UBSRL_TEST_SOURCE_DIR) + "/docs/cli.md");
  REQUIRE_FALSE(doc.empty());
  for (const char* command : {"scenarios", "sim", "train", "eval", "status"}) {
    const Run help = cli(std::string(command) + " --help");
    REQUIRE(help.code == 0);
    INFO("ubsrl " << command << " --help printed:\n" << help.out);
    CHECK(Has(doc, "$ ubsrl " + std::string(command) + " --help\n" + help.out));
  }
  for (const char* binary : {"ubsrl-learner", "ubsrl-actor"}) {
    const Run help = cli.Shell("\"$BINDIR/" + std::string(binary) + "\" --help");
    REQUIRE(help.code == 0);
    INFO(binary << " --help printed:\n" << help.out);
    CHECK(Has(doc, "$ " + std::string(binary) + " --help\n" + help.out));
  }
}

TEST_CASE("eval runs a trained checkpoint deterministically", "[cli]") {
  Cli cli;
  TrainTinyRun(cli);
  const Run a = cli("eval --run " + cli.path("run") + " --episodes 2 --json");
  const Run b = cli("eval --run " + cli.path("run") + " --episodes 2 --json");
  INFO(a.out);
  CHECK(a.code == 0);
  CHECK(Count(a.out, "\"outcome\"") == 2);
  // Same episodes, same numbers (all but the wall-clock speed line).
  auto without_speed = [](const std::string& s) {
    return testing::WithoutLinesContaining(s, "envStepsPerSecond");
  };
  CHECK(without_speed(a.out) == without_speed(b.out));
  // The JSON carries what the text says: the checkpoint and its step, and the tier shares.
  CHECK(Has(a.out, "\"checkpoint\": \"checkpoint.pb\""));
  CHECK(Has(a.out, "\"checkpointEnvSteps\": \"1500\""));
  CHECK(Has(a.out, "\"recoveryTierShare\": "));
  CHECK(Has(a.out, "\"evolutionTierShare\": "));
  CHECK_FALSE(Has(a.out, "\"robot\": "));  // no critic report without --critic
  const Run critic_json = cli("eval --run " + cli.path("run") + " --episodes 2 --critic --json");
  INFO(critic_json.out);
  CHECK(critic_json.code == 0);
  CHECK(Count(critic_json.out, "\"meanQ\": ") == 1);  // one robot
  CHECK(Has(critic_json.out, "\"steps\": \"602\""));  // as in the text report below
  CHECK(Has(critic_json.out, "\"criticGamma\": 0.99"));
  const Run text =
      cli("eval --run " + cli.path("run") + " --episodes 1 --render " + cli.path("eval.svg"));
  CHECK(text.code == 0);
  CHECK(text.out.find("recovery tier acted in") != std::string::npos);
  CHECK(std::filesystem::exists(cli.path("eval.svg")));
  // The value-bias report: one line per robot whose bias is mean Q minus mean return.
  const Run critic = cli("eval --run " + cli.path("run") + " --episodes 2 --critic");
  INFO(critic.out);
  CHECK(critic.code == 0);
  const size_t at = critic.out.find("robot 0: mean Q ");
  REQUIRE(at != std::string::npos);
  double q = 0, g = 0, bias = 0, abs_error = 0;
  long long steps = 0;
  REQUIRE(std::sscanf(critic.out.c_str() + at,
                      "robot 0: mean Q %lf, mean return %lf, bias %lf, mean |error| %lf (%lld", &q,
                      &g, &bias, &abs_error, &steps) == 5);
  CHECK(bias == Approx(q - g).margin(2e-3));
  CHECK(abs_error >= std::abs(bias) - 2e-3);
  // circle never ends early: 2 episodes of 500 steps, each counted while >= 200 steps are
  // left (t = 0..300).
  CHECK(steps == 602);
}

TEST_CASE("eval --trace writes every robot-step, consistent with the episode report", "[cli]") {
  Cli cli;
  TrainTinyRun(cli);
  const Run r = cli("eval --run " + cli.path("run") + " --episodes 2 --seed 7 --trace " +
                    cli.path("trace.csv"));
  INFO(r.out);
  REQUIRE(r.code == 0);

  // The report's episode lines: episode, seed, return, cost, steps, outcome.
  std::vector<double> returns, costs;
  {
    std::stringstream in(r.out);
    std::string line;
    while (std::getline(in, line)) {
      int episode = 0, steps = 0;
      unsigned long long seed = 0;
      double ret = 0, cost = 0;
      if (std::sscanf(line.c_str(), " %d %llu %lf %lf %d", &episode, &seed, &ret, &cost, &steps) ==
          5) {
        returns.push_back(ret);
        costs.push_back(cost);
      }
    }
  }
  REQUIRE(returns.size() == 2);
  const size_t at = r.out.find("recovery tier acted in ");
  REQUIRE(at != std::string::npos);
  const double share = std::atof(r.out.c_str() + at + 23) / 100;

  std::ifstream trace(cli.path("trace.csv"));
  std::string line;
  REQUIRE(std::getline(trace, line));
  CHECK(line == "step,seed,robot,x,y,yaw,vx,vy,trigger,tier,a0,a1,q,lyapunov,reward,cost");
  int rows = 0, recovery = 0;
  double ret[2] = {0, 0}, cost[2] = {0, 0};
  while (std::getline(trace, line)) {
    const std::vector<std::string> f = testing::CsvFields(line);
    REQUIRE(f.size() == 16);
    const int episode = rows / 500;
    REQUIRE(episode < 2);
    INFO(line);
    CHECK(std::stoi(f[0]) == rows % 500);   // steps in order, from 0
    CHECK(std::stoi(f[1]) == 7 + episode);  // the episode's seed
    CHECK(f[2] == "0");                     // one robot
    const double trigger = std::stod(f[8]);
    // The tier the robot acted with follows its trigger (m = 0.5, the default).
    CHECK(f[9] == (trigger >= 0.5 ? "recovery" : "evolution"));
    recovery += f[9] == "recovery";
    for (int k : {10, 11}) CHECK(std::abs(std::stod(f[k])) <= 1.0);
    CHECK(std::isfinite(std::stod(f[12])));
    const double lyapunov = std::stod(f[13]);  // sum of squares: never negative
    CHECK(std::isfinite(lyapunov));
    CHECK(lyapunov >= 0.0);
    ret[episode] += std::stod(f[14]);
    cost[episode] += std::stod(f[15]);
    ++rows;
  }
  CHECK(rows == 1000);  // circle never ends early
  for (int e = 0; e < 2; ++e) {
    CHECK(ret[e] == Approx(returns[e]).margin(2e-3));
    CHECK(cost[e] == costs[e]);
  }
  CHECK(recovery / 1000.0 == Approx(share).margin(6e-4));
}

TEST_CASE("train reports its best safe evaluation and eval --best runs it", "[cli]") {
  Cli cli;
  const std::string tiny = R"pb(
    scenario: "circle"
    steps: 1000
    start_steps: 500
    update_after: 500
    eval_every: 1000
    algorithm {
      algo: "td3"
      batch_size: 32
      cost_limit: 1e9
      actor { hidden: [ 16 ] }
      critic { hidden: [ 16 ] }
      safe_replay { capacity: 2000 }
    }
  )pb";
  std::ofstream(cli.path("tiny.pbtxt")) << tiny << "eval_episodes: 1\n";
  const Run train =
      cli("train --local --config " + cli.path("tiny.pbtxt") + " --out " + cli.path("run"));
  INFO(train.out);
  REQUIRE(train.code == 0);
  CHECK(train.out.find("best safe evaluation: env step 1000") != std::string::npos);
  // TD3 has no recovery tier: no unsafe-store or recovery-tier figures anywhere.
  CHECK(Has(train.out, "done at env step 1000: 2 episodes, 251 updates in "));
  CHECK_FALSE(Has(train.out, "unsafe"));
  const Run best = cli("eval --run " + cli.path("run") + " --episodes 1 --best");
  INFO(best.out);
  CHECK(best.code == 0);
  CHECK(best.out.find("best safe policy at env step 1000") != std::string::npos);
  CHECK_FALSE(Has(best.out, "recovery tier"));
  const Run best_json = cli("eval --run " + cli.path("run") + " --episodes 1 --best --json");
  CHECK(best_json.code == 0);
  CHECK(Has(best_json.out, "\"checkpoint\": \"best.pb\""));
  CHECK(Has(best_json.out, "\"evolutionTierShare\": 1"));
  CHECK_FALSE(Has(best_json.out, "recoveryTierShare"));

  // Without evaluations there is no best.pb, and --best says why.
  std::ofstream(cli.path("none.pbtxt")) << tiny << "eval_episodes: 0\n";
  const Run none =
      cli("train --local --config " + cli.path("none.pbtxt") + " --out " + cli.path("none"));
  INFO(none.out);
  REQUIRE(none.code == 0);
  CHECK(none.out.find("best safe evaluation") == std::string::npos);
  RequireUsageError(cli("eval --run " + cli.path("none") + " --best"),
                    {"best.pb", "made no evaluation", "eval_episodes is 0"});
}

}  // namespace ubsrl::tool
