// The `ubsrl` tool through the built binary (UBSRL_BIN, set by ubsrl_test): `scenarios`,
// `sim` and `eval` output, pictures, and one clear error line with exit code 2 for every
// kind of bad input.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace ubsrl::tool {
namespace {

struct Run {
  int code = -1;
  std::string out;  // stdout + stderr
};

class Cli {
 public:
  Cli()
      : dir_((std::filesystem::temp_directory_path() / ("ubsrl_cli_" + std::to_string(getpid())))
                 .string()) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    const char* bin = std::getenv("UBSRL_BIN");
    REQUIRE(bin != nullptr);
    binary_ = std::string(bin) + "/ubsrl";
  }
  ~Cli() { std::filesystem::remove_all(dir_); }

  Run operator()(const std::string& args) const {
    Run r;
    FILE* p = popen((binary_ + " " + args + " 2>&1").c_str(), "r");
    REQUIRE(p != nullptr);
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.out.append(buf, n);
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
  }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }

 private:
  std::string dir_, binary_;
};

int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

size_t Count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

// Splits one CSV line at commas (the trace has no quoted fields).
std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) out.push_back(field);
  return out;
}

// Trains a tiny UBSRL run on circle (1,500 steps) into cli.path("run").
void TrainTinyRun(const Cli& cli) {
  std::ofstream(cli.path("tiny.pbtxt")) << R"pb(
    scenario: "circle"
    steps: 1500
    start_steps: 500
    update_after: 500
    eval_every: 1500
    eval_episodes: 1
    algorithm {
      algo: "ubsrl"
      batch_size: 32
      actor { hidden: [ 16 ] }
      critic { hidden: [ 16 ] }
      lyapunov { hidden: [ 16 ] }
      safe_replay { capacity: 2000 }
      unsafe_replay { capacity: 2000 }
    }
  )pb";
  const Run train =
      cli("train --local --config " + cli.path("tiny.pbtxt") + " --out " + cli.path("run"));
  INFO(train.out);
  REQUIRE(train.code == 0);
}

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

TEST_CASE("bad input gives one error line and exit code 2", "[cli]") {
  Cli cli;
  const char* bad[] = {
      "sim --scenario nope",
      "sim --scenario circle --robots 3",
      "sim --scenario formation_nav --robots 9",
      "sim --scenario goal --episodes -1",
      "sim --scenario goal --episodes 0",
      "sim --scenario goal --policy clever",
      "sim",
      "sim --scenario goal extra",
      "sim --scenario goal --render /nonexistent-dir/x.svg",
      "frobnicate",
      "eval",
      "eval --run /nonexistent-run-dir",
      "eval --run /nonexistent-run-dir --trace /nonexistent-dir/trace.csv",
  };
  for (const char* args : bad) {
    INFO(args);
    const Run r = cli(args);
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(Lines(r.out) == 1);
    CHECK(r.out.rfind("ubsrl: ", 0) == 0);
  }
  CHECK(cli("").code == 2);  // usage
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
    std::stringstream in(s);
    std::string line, kept;
    while (std::getline(in, line)) {
      if (line.find("envStepsPerSecond") == std::string::npos) kept += line + "\n";
    }
    return kept;
  };
  CHECK(without_speed(a.out) == without_speed(b.out));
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
    const std::vector<std::string> f = Fields(line);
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
  const Run best = cli("eval --run " + cli.path("run") + " --episodes 1 --best");
  INFO(best.out);
  CHECK(best.code == 0);
  CHECK(best.out.find("best safe policy at env step 1000") != std::string::npos);

  // Without evaluations there is no best.pb, and --best says why.
  std::ofstream(cli.path("none.pbtxt")) << tiny << "eval_episodes: 0\n";
  const Run none =
      cli("train --local --config " + cli.path("none.pbtxt") + " --out " + cli.path("none"));
  INFO(none.out);
  REQUIRE(none.code == 0);
  CHECK(none.out.find("best safe evaluation") == std::string::npos);
  const Run missing = cli("eval --run " + cli.path("none") + " --best");
  INFO(missing.out);
  CHECK(missing.code == 2);
  CHECK(missing.out.find("best.pb") != std::string::npos);
  CHECK(missing.out.find("algorithm.cost_limit per robot") != std::string::npos);
}

}  // namespace ubsrl::tool
