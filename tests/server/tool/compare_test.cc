// `ubsrl compare` through the built binary (UBSRL_BIN): a tiny comparison to the end, a rerun
// that does nothing, --dry-run, SCENARIO.pbtxt for the algorithms without a config of their
// own, --checkpoint-replay, a raised budget that resumes, SIGINT and the rerun that finishes
// the comparison, --jobs (the same runs as one at a time; SIGINT stops every run in training),
// and bad input (one "ubsrl: ..." line, exit 2, nothing written).
#include <signal.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "tests/support/cli_harness.h"

namespace ubsrl::tool {
namespace {

using testing::Cli;
using testing::CliRun;
using testing::Count;
using testing::Eventually;
using testing::Has;
using testing::Lines;
using testing::ReadText;
using testing::RequireUsageError;

// A tiny config for SCENARIO_ALGO.pbtxt: 600 env steps, 16-unit networks, an evaluation of
// one episode every `eval_every` env steps, a checkpoint every `checkpoint_every`.
std::string TinyConfig(int eval_every, int checkpoint_every) {
  return absl::StrFormat(R"pb(
                           steps: 600
                           start_steps: 200
                           update_after: 200
                           eval_every: %d
                           eval_episodes: 1
                           checkpoint_every: %d
                           algorithm {
                             batch_size: 32
                             actor { hidden: [ 16 ] }
                             critic { hidden: [ 16 ] }
                             lyapunov { hidden: [ 16 ] }
                             safe_replay { capacity: 2000 }
                             unsafe_replay { capacity: 2000 }
                           }
                         )pb",
                         eval_every, checkpoint_every);
}

// Writes circle_td3.pbtxt and circle_ubsrl.pbtxt into cli.path("configs").
std::string WriteConfigs(const Cli& cli, int eval_every = 300, int checkpoint_every = 300) {
  std::filesystem::create_directories(cli.path("configs"));
  for (const char* algo : {"td3", "ubsrl"}) {
    cli.Write(std::string("configs/circle_") + algo + ".pbtxt",
              TinyConfig(eval_every, checkpoint_every));
  }
  return cli.path("configs");
}

// The bytes and modification time of each file.
struct Snapshot {
  std::map<std::string, std::string> bytes;
  std::map<std::string, std::filesystem::file_time_type> mtimes;
};
Snapshot Take(const std::vector<std::string>& paths) {
  Snapshot s;
  for (const std::string& p : paths) {
    s.bytes[p] = ReadText(p);
    s.mtimes[p] = std::filesystem::last_write_time(p);
  }
  return s;
}

// The number after `"key": ` at its first occurrence in `json`.
double JsonNumber(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\": ");
  REQUIRE(at != std::string::npos);
  return std::atof(json.c_str() + at + key.size() + 4);
}

// `args` quoted for a shell command line (cli(...)).
std::string ShellArgs(const std::vector<std::string>& args) {
  std::string line;
  for (const std::string& a : args) line += " '" + a + "'";
  return line;
}

// SIGINT to a running comparison, which must exit 3 within a minute; its log.
std::string InterruptAndWait(testing::Process& p) {
  p.Signal(SIGINT);
  const std::optional<int> code = p.Wait(std::chrono::seconds(60));
  INFO(p.log());
  REQUIRE(code.has_value());
  CHECK(*code == 3);
  return p.log();
}

}  // namespace

TEST_CASE("compare: a tiny comparison to the end, a rerun that does nothing, a raised budget",
          "[compare]") {
  Cli cli;
  const std::string configs = WriteConfigs(cli);
  const std::string out = cli.path("out");
  const std::string args = "compare --scenarios circle --algos td3,ubsrl --seeds 2 --config-dir " +
                           configs + " --out " + out + " --eval-episodes 2";

  // The plan before anything ran: every run new, nothing written.
  const CliRun plan = cli(args + " --dry-run");
  INFO(plan.both());
  REQUIRE(plan.code == 0);
  CHECK(Count(plan.out, ": new, budget 600") == 4);
  CHECK(Has(plan.out, "[1/4] circle td3 seed 1: new"));
  CHECK(Has(plan.out, "[2/4] circle ubsrl seed 1: new"));  // seed-major: all algorithms early
  CHECK(Has(plan.out, "[3/4] circle td3 seed 2: new"));
  CHECK_FALSE(std::filesystem::exists(out));

  // A folder with files but no checkpoint (a run that died before its first one) is cleared:
  // its stray best.pb would make the trainer refuse it.
  const std::string stray = out + "/runs/circle/td3/s1";
  std::filesystem::create_directories(stray);
  cli.Write("out/runs/circle/td3/s1/best.pb", "stale");
  cli.Write("out/runs/circle/td3/s1/episodes.csv", "junk\n");
  const CliRun first = cli(args);
  INFO(first.both());
  REQUIRE(first.code == 0);
  CHECK(Has(first.out, "[1/4] circle td3 seed 1: new, budget 600, its folder cleared first"));
  CHECK(ReadText(stray + "/best.pb") != "stale");
  CHECK(Has(first.out, "[4/4] circle ubsrl seed 2: new, budget 600"));
  CHECK(Count(first.out, "trained at env step 600 of 600") == 4);
  CHECK(Has(first.out, "all 4 runs done"));
  std::vector<std::string> files;
  for (const char* algo : {"td3", "ubsrl"}) {
    for (const char* seed : {"s1", "s2"}) {
      const std::string dir = out + "/runs/circle/" + algo + "/" + seed;
      files.push_back(dir + "/checkpoint.pb");
      files.push_back(dir + "/heldout.json");
      const std::string heldout = ReadText(dir + "/heldout.json");
      INFO(heldout);
      CHECK(JsonNumber(heldout, "checkpointEnvSteps") == 600);
      CHECK(JsonNumber(heldout, "episodes") == 2);
      CHECK(JsonNumber(heldout, "seed") == 1001);
      CHECK(Has(heldout,
                std::string("\"recovery\": ") + (std::string(algo) == "td3" ? "null" : "{")));
    }
  }
  // heldout.json holds what `ubsrl eval --episodes 2 --seed 1001` reports on the final policy.
  const CliRun eval =
      cli("eval --run " + out + "/runs/circle/ubsrl/s2 --episodes 2 --seed 1001 --json");
  REQUIRE(eval.code == 0);
  const std::string heldout = ReadText(out + "/runs/circle/ubsrl/s2/heldout.json");
  CHECK(JsonNumber(heldout, "meanReturn") == Approx(JsonNumber(eval.out, "meanReturn")));
  CHECK(JsonNumber(heldout, "meanCost") == Approx(JsonNumber(eval.out, "meanCost")));
  CHECK(std::filesystem::exists(out + "/scripted/circle.json"));

  const std::vector<std::string> csv = Lines(ReadText(out + "/results.csv"));
  REQUIRE(csv.size() == 4);  // header, scripted, td3, ubsrl
  CHECK(csv[1].rfind("circle,scripted,", 0) == 0);
  CHECK(csv[2].rfind("circle,td3,600,2,2,", 0) == 0);
  CHECK(csv[3].rfind("circle,ubsrl,600,2,2,", 0) == 0);
  const std::string md = ReadText(out + "/results.md");
  INFO(md);
  CHECK(Has(md, "\n## circle\n"));
  CHECK(Has(md, "\n| scripted |  | "));
  CHECK(Has(md, "\n| td3 | 2 | "));
  CHECK(Has(md, "\n| ubsrl | 2 | "));
  CHECK(Has(md, "- Budget: 600 env steps per run.\n"));
  CHECK(Has(md, "- Reproduce: `ubsrl compare --scenarios circle --algos td3,ubsrl --seeds 2"));
  CHECK(Has(md, "Failure rate = risk rate + timeout rate"));
  CHECK(Has(ReadText(out + "/curves-circle.svg"), "<svg"));

  // A rerun does nothing: every run done, no file rewritten.
  files.push_back(out + "/results.csv");
  files.push_back(out + "/results.md");
  files.push_back(out + "/scripted/circle.json");
  const Snapshot before = Take(files);
  const CliRun again = cli(args);
  INFO(again.both());
  REQUIRE(again.code == 0);
  CHECK(Count(again.out, ": done at 600 of 600") == 4);
  CHECK(Count(again.out, "held-out evaluation present") == 4);
  CHECK_FALSE(Has(again.out, "trained at"));
  const Snapshot after = Take(files);
  CHECK(after.bytes == before.bytes);
  CHECK(after.mtimes == before.mtimes);
  // A stored scripted evaluation whose figures the scenario no longer gives (its rules
  // changed since) is replaced: the scripted policy is evaluated again at every invocation.
  const std::string scripted_path = out + "/scripted/circle.json";
  std::string scripted = ReadText(scripted_path);
  const double scripted_return = JsonNumber(scripted, "meanReturn");
  const size_t at = scripted.find("\"meanReturn\": ");
  REQUIRE(at != std::string::npos);
  const size_t from = at + std::string("\"meanReturn\": ").size();
  scripted.replace(from, scripted.find_first_of(",\n", from) - from, "-12345");
  cli.Write("out/scripted/circle.json", scripted);
  REQUIRE(JsonNumber(ReadText(scripted_path), "meanReturn") == -12345);
  const CliRun rescripted = cli(args);
  INFO(rescripted.both());
  REQUIRE(rescripted.code == 0);
  CHECK(Has(rescripted.out, "scripted policy on circle"));
  CHECK(JsonNumber(ReadText(scripted_path), "meanReturn") == Approx(scripted_return));
  const CliRun done = cli(args + " --dry-run");
  CHECK(done.code == 0);
  CHECK(Count(done.out, ": done at 600 of 600") == 4);

  // A raised budget resumes every run to it and evaluates the new checkpoints.
  const CliRun more_plan = cli(args + " --steps 900 --dry-run");
  CHECK(Count(more_plan.out, ": resume at 600 of 900") == 4);
  const CliRun more = cli(args + " --steps 900");
  INFO(more.both());
  REQUIRE(more.code == 0);
  CHECK(Count(more.out, ": resume at 600 of 900") == 4);
  CHECK(Count(more.out, "trained at env step 900 of 900") == 4);
  CHECK(JsonNumber(ReadText(out + "/runs/circle/td3/s1/heldout.json"), "checkpointEnvSteps") ==
        900);
  const std::vector<std::string> csv900 = Lines(ReadText(out + "/results.csv"));
  REQUIRE(csv900.size() == 4);
  CHECK(csv900[2].rfind("circle,td3,900,2,2,", 0) == 0);
  // A budget below the checkpoints is refused before anything runs.
  RequireUsageError(cli(args + " --steps 300"), {"env step 900", "past its budget of 300"});
  // So are a checkpoint of another config (a changed config file) and a damaged one.
  cli.Write("configs/circle_ubsrl.pbtxt", TinyConfig(300, 300) + "seed: 7\nupdate_every: 3\n");
  RequireUsageError(cli(args + " --steps 900 --dry-run"),
                    {"runs/circle/ubsrl/s1' holds a run of another config", "update_every",
                     "move the run folder away"});
  cli.Write("configs/circle_ubsrl.pbtxt", TinyConfig(300, 300));
  const std::string checkpoint = out + "/runs/circle/td3/s2/checkpoint.pb";
  std::string bytes = ReadText(checkpoint);
  bytes[bytes.size() / 2] ^= 0x10;
  cli.Write("out/runs/circle/td3/s2/checkpoint.pb", bytes);
  RequireUsageError(cli(args + " --steps 900"), {"td3/s2/checkpoint.pb' is damaged"});
}

// What deploy/bench/compare-tables.sh commits of a finished run (no checkpoint) lets the
// comparison go on elsewhere: the run counts as done, its tables come out the same.
TEST_CASE("compare: a run archived without its checkpoint counts as done", "[compare]") {
  Cli cli;
  const std::string configs = WriteConfigs(cli);
  const std::string args = "compare --scenarios circle --algos td3 --seeds 1 --config-dir " +
                           configs + " --eval-episodes 2 --out ";
  const CliRun first = cli(args + cli.path("out"));
  INFO(first.both());
  REQUIRE(first.code == 0);
  // The archive: the run's small files and the scripted evaluation, in a fresh folder.
  const std::string from = cli.path("out"), to = cli.path("elsewhere");
  std::filesystem::create_directories(to + "/runs/circle/td3/s1");
  std::filesystem::create_directories(to + "/scripted");
  for (const char* f : {"config.pbtxt", "eval.csv", "episodes.csv", "heldout.json"}) {
    std::filesystem::copy_file(from + "/runs/circle/td3/s1/" + f, to + "/runs/circle/td3/s1/" + f);
  }
  std::filesystem::copy_file(from + "/scripted/circle.json", to + "/scripted/circle.json");
  const CliRun plan = cli(args + to + " --dry-run");
  INFO(plan.both());
  CHECK(Has(plan.out,
            "[1/1] circle td3 seed 1: done at 600 of 600 (archived, without its "
            "checkpoint)"));
  const CliRun again = cli(args + to);
  INFO(again.both());
  REQUIRE(again.code == 0);
  CHECK(Has(again.out, "held-out evaluation present"));
  CHECK_FALSE(Has(again.out, "trained at"));
  CHECK_FALSE(std::filesystem::exists(to + "/runs/circle/td3/s1/checkpoint.pb"));
  CHECK(ReadText(to + "/results.csv") == ReadText(from + "/results.csv"));
  CHECK(Has(ReadText(to + "/curves-circle.svg"), "<svg"));
  // It cannot be resumed to a larger budget or evaluated on other episodes: refused.
  RequireUsageError(cli(args + to + " --steps 900"),
                    {"archived at env step 600 without its checkpoint", "budget of 900"});
  const CliRun other = cli("compare --scenarios circle --algos td3 --seeds 1 --config-dir " +
                           configs + " --eval-episodes 3 --out " + to);
  CHECK(other.code == 2);
  CHECK(Has(other.err, "is archived without its checkpoint"));
  CHECK(Has(ReadText(to + "/runs/circle/td3/s1/heldout.json"), "\"episodes\": 2"));
}

TEST_CASE("compare: SIGINT checkpoints the current run and exits 3, a rerun finishes",
          "[compare]") {
  Cli cli;
  // ubsrl (600 steps) runs first, then td3 with 30,000 steps: long enough to stop it halfway.
  const std::string configs = WriteConfigs(cli, /*eval_every=*/10000, /*checkpoint_every=*/500);
  const std::string out = cli.path("out");
  const std::vector<std::string> args = {
      "compare", "--scenarios", "circle", "--algos",         "ubsrl,td3", "--seeds",
      "1",       "--steps",     "30000",  "--budget",        "ubsrl=600", "--config-dir",
      configs,   "--out",       out,      "--eval-episodes", "2"};
  const std::string shell_args = ShellArgs(args);
  const std::string td3 = out + "/runs/circle/td3/s1";
  {
    auto p = cli.Start("ubsrl", args, "compare.log");
    REQUIRE(Eventually([&] { return std::filesystem::exists(td3 + "/checkpoint.pb"); },
                       std::chrono::seconds(60), std::chrono::milliseconds(5)));
    // A second comparison into the same folder is refused while this one runs.
    RequireUsageError(cli(shell_args), {"--out", "is in use by another `ubsrl compare`"});
    const std::string log = InterruptAndWait(*p);
    INFO(log);
    CHECK(Has(log, "[2/2] circle td3 seed 1: new, budget 30000"));
    CHECK(Has(log, "stopped at env step"));
    CHECK(Has(log, "rerun the same command"));
  }
  const CliRun plan = cli(shell_args + " --dry-run");
  INFO(plan.out);
  REQUIRE(plan.code == 0);
  CHECK(Has(plan.out, "[1/2] circle ubsrl seed 1: done at 600 of 600"));
  CHECK(Has(plan.out, "[2/2] circle td3 seed 1: resume at "));
  const std::string ubsrl = out + "/runs/circle/ubsrl/s1";
  const Snapshot before = Take({ubsrl + "/checkpoint.pb", ubsrl + "/heldout.json"});

  const CliRun rerun = cli(shell_args);
  INFO(rerun.both());
  REQUIRE(rerun.code == 0);
  CHECK(Has(rerun.out, "[1/2] circle ubsrl seed 1: done at 600 of 600"));
  CHECK(Has(rerun.out, "[2/2] circle td3 seed 1: resume at "));
  CHECK(Has(rerun.out, "trained at env step 30000 of 30000"));
  const Snapshot after = Take({ubsrl + "/checkpoint.pb", ubsrl + "/heldout.json"});
  CHECK(after.bytes == before.bytes);
  CHECK(after.mtimes == before.mtimes);
  const std::vector<std::string> csv = Lines(ReadText(out + "/results.csv"));
  REQUIRE(csv.size() == 4);
  CHECK(csv[2].rfind("circle,ubsrl,600,1,1,", 0) == 0);
  CHECK(csv[3].rfind("circle,td3,30000,1,1,", 0) == 0);
  CHECK(Has(ReadText(out + "/results.md"), "(circle td3: 30000)"));
}

TEST_CASE("compare --jobs 2: two runs at a time, each the run it is one at a time", "[compare]") {
  Cli cli;
  const std::string configs = WriteConfigs(cli);
  const std::string args = "compare --scenarios circle --algos td3,ubsrl --seeds 2 --config-dir " +
                           configs + " --eval-episodes 2 --out ";
  const CliRun one = cli(args + cli.path("one"));
  INFO(one.both());
  REQUIRE(one.code == 0);
  const CliRun two = cli(args + cli.path("two") + " --jobs 2");
  INFO(two.both());
  REQUIRE(two.code == 0);
  CHECK(Has(two.out, "all 4 runs done"));
  for (int i = 1; i <= 4; ++i) {
    // Several runs' lines interleave: each follow-up line names its run.
    CHECK(Has(two.out, absl::StrFormat("  [%d/4] trained at env step 600 of 600", i)));
    CHECK(Has(two.out, absl::StrFormat("  [%d/4] held-out, 2 episodes from seed 1001", i)));
  }
  CHECK_FALSE(Has(one.out, "train.log"));
  for (const char* algo : {"td3", "ubsrl"}) {
    for (const char* seed : {"s1", "s2"}) {
      const std::string run = std::string("/runs/circle/") + algo + "/" + seed;
      INFO(run);
      // The same training and the same final policy: only the wall times may differ.
      CHECK(ReadText(cli.path("two") + run + "/eval.csv") ==
            ReadText(cli.path("one") + run + "/eval.csv"));
      CHECK(testing::WithoutLastField(ReadText(cli.path("two") + run + "/episodes.csv")) ==
            testing::WithoutLastField(ReadText(cli.path("one") + run + "/episodes.csv")));
      // heldout.json but the evaluation's speed and the run's path (lines of their own).
      const auto heldout = [&](const std::string& out) {
        return testing::WithoutLinesContaining(
            testing::WithoutLinesContaining(ReadText(out + run + "/heldout.json"),
                                            "\"envStepsPerSecond\""),
            "\"run\"");
      };
      CHECK(Has(heldout(cli.path("one")), "\"meanReturn\""));
      CHECK(heldout(cli.path("two")) == heldout(cli.path("one")));
      // Its progress went to its own log.
      CHECK(Has(ReadText(cli.path("two") + run + "/train.log"), "steps"));
    }
  }
  RequireUsageError(cli(args + cli.path("three") + " --jobs 0"), {"--jobs"});
  CHECK_FALSE(std::filesystem::exists(cli.path("three")));
}

TEST_CASE(
    "compare --jobs 2: a line per run in training, SIGINT checkpoints both, a rerun finishes both",
    "[compare]") {
  Cli cli;
  const std::string configs = WriteConfigs(cli, /*eval_every=*/10000, /*checkpoint_every=*/500);
  const std::string out = cli.path("out");
  const std::vector<std::string> args = {
      "compare", "--scenarios",  "circle", "--algos", "td3,ubsrl", "--seeds",
      "1",       "--steps",      "100000", "--jobs",  "2",         "--progress-every",
      "0.05",    "--config-dir", configs,  "--out",   out,         "--eval-episodes",
      "2"};
  const std::string shell_args = ShellArgs(args);
  {
    auto p = cli.Start("ubsrl", args, "compare.log");
    // Both runs train at once: each has a checkpoint and a line of its progress on stdout
    // before either can finish 100,000 steps.
    REQUIRE(Eventually(
        [&] {
          return std::filesystem::exists(out + "/runs/circle/td3/s1/checkpoint.pb") &&
                 std::filesystem::exists(out + "/runs/circle/ubsrl/s1/checkpoint.pb") &&
                 Has(p->log(), "  [1/2] circle td3 seed 1: env step ") &&
                 Has(p->log(), "  [2/2] circle ubsrl seed 1: env step ");
        },
        std::chrono::seconds(60), std::chrono::milliseconds(5)));
    CHECK(Has(p->log(), " of 100000 ("));
    CHECK(Has(p->log(), " steps/s"));
    const std::string log = InterruptAndWait(*p);
    INFO(log);
    CHECK(Has(log, "[1/2] stopped at env step"));
    CHECK(Has(log, "[2/2] stopped at env step"));
    CHECK(Has(log, "rerun the same command"));
  }
  const CliRun plan = cli(shell_args + " --dry-run");
  INFO(plan.out);
  REQUIRE(plan.code == 0);
  CHECK(Has(plan.out, "[1/2] circle td3 seed 1: resume at "));
  CHECK(Has(plan.out, "[2/2] circle ubsrl seed 1: resume at "));
  const CliRun rerun = cli(shell_args);
  INFO(rerun.both());
  REQUIRE(rerun.code == 0);
  CHECK(Count(rerun.out, "trained at env step 100000 of 100000") == 2);
  CHECK(Has(rerun.out, "all 2 runs done"));
}

TEST_CASE("compare: SCENARIO.pbtxt configures every algorithm without a file of its own",
          "[compare]") {
  Cli cli;
  const std::string configs = WriteConfigs(cli);  // circle_td3.pbtxt, circle_ubsrl.pbtxt
  cli.Write("configs/circle.pbtxt", "steps: 700\n");
  const CliRun plan =
      cli("compare --scenarios circle,goal --algos td3,ubsrl,sac --seeds 1 --config-dir " +
          configs + " --out " + cli.path("out") + " --dry-run");
  INFO(plan.both());
  REQUIRE(plan.code == 0);
  // Its own file first, then the scenario's, then the built-in defaults (300,000 steps).
  CHECK(Has(plan.out, "circle td3 seed 1: new, budget 600 ("));
  CHECK(Has(plan.out, "config: " + configs + "/circle_td3.pbtxt)"));
  CHECK(Has(plan.out, "circle ubsrl seed 1: new, budget 600 ("));
  CHECK(Has(plan.out, "circle sac seed 1: new, budget 700 ("));
  CHECK(Has(plan.out, "config: " + configs + "/circle.pbtxt)"));
  CHECK(Count(plan.out, "/circle.pbtxt)") == 1);
  CHECK(Count(plan.out, "budget 300000") == 3);
  CHECK(Count(plan.out, "config: built-in defaults") == 3);
}

TEST_CASE(
    "compare --checkpoint-replay: the stores go into every checkpoint, the config is the same",
    "[compare]") {
  Cli cli;
  const std::string configs = WriteConfigs(cli);
  const std::string out = cli.path("out");
  const std::string args = "compare --scenarios circle --algos td3 --seeds 1 --config-dir " +
                           configs + " --out " + out + " --eval-episodes 1";
  const CliRun run = cli(args + " --checkpoint-replay");
  INFO(run.both());
  REQUIRE(run.code == 0);
  const std::string dir = out + "/runs/circle/td3/s1";
  CHECK(std::filesystem::exists(dir + "/replay-safe-600.bin"));
  CHECK(Has(ReadText(dir + "/config.pbtxt"), "checkpoint_replay: true"));
  CHECK(Has(ReadText(out + "/results.md"), "--checkpoint-replay --out "));
  // Not a learning setting: without the flag the run is the same config, done.
  const CliRun plan = cli(args + " --dry-run");
  INFO(plan.both());
  REQUIRE(plan.code == 0);
  CHECK(Has(plan.out, "[1/1] circle td3 seed 1: done at 600 of 600"));
}

TEST_CASE("compare: bad input gives one error line and exit 2, before anything runs", "[compare]") {
  Cli cli;
  const std::string configs = WriteConfigs(cli);
  cli.Write("a_file", "x");
  std::filesystem::create_directories(cli.path("bad"));
  cli.Write("bad/circle_td3.pbtxt", "scenario: \"goal\"\n");
  cli.Write("bad/circle_sac.pbtxt", "frobnicate: 3\n");
  cli.Write("bad/circle.pbtxt", "algorithm { algo: \"td3_lag\" }\n");
  std::filesystem::create_directories(cli.path("elsewhere"));
  cli.Write("elsewhere/circle.pbtxt", "scenario: \"goal\"\n");
  const std::string out = " --out " + cli.path("out");
  const std::string base = "compare --scenarios circle --algos td3" + out;
  struct Case {
    std::string args;
    std::vector<std::string> says;
  };
  const std::vector<Case> cases = {
      {"compare --scenarios circle,nope,void --algos td3,frob" + out,
       {"--scenarios: unknown scenario(s) 'nope', 'void' (known: circle, goal",
        "--algos: unknown algorithm(s) 'frob' (known: ubsrl, simplified_ubsrl, td3"}},
      {"compare --scenarios circle --algos td3,ubsrl,td3" + out,
       {"--algos", "'td3' is listed twice"}},
      {"compare --scenarios circle, --algos td3" + out, {"--scenarios", "an empty name"}},
      {"compare --algos td3" + out, {"compare", "--scenarios is required"}},
      {base + " --seeds 0", {"--seeds", "0"}},
      {base + " --steps 0", {"--steps", "0"}},
      {base + " --eval-episodes 0", {"--eval-episodes", "0"}},
      {base + " --budget td3", {"--budget", "'td3' is not ALGO=N"}},
      {base + " --budget frob=5", {"--budget", "unknown algorithm 'frob'"}},
      {base + " --budget ubsrl=5", {"--budget", "'ubsrl' is not among --algos (td3)"}},
      {base + " --budget td3=abc", {"--budget", "'td3=abc'", "positive integer"}},
      {base + " --budget td3=-4", {"--budget", "positive integer"}},
      {base + " --budget td3=5 --budget td3=6", {"--budget", "'td3' is given twice"}},
      {base + " --config-dir " + cli.path("nowhere"), {"--config-dir", "is not a directory"}},
      {base + " --config-dir " + cli.path("bad"),
       {"--config-dir", "circle_td3.pbtxt' sets scenario 'goal', but its name says 'circle'"}},
      {"compare --scenarios circle --algos sac --config-dir " + cli.path("bad") + out,
       {"--config-dir", "circle_sac.pbtxt", "frobnicate"}},
      {"compare --scenarios circle --algos cpo --config-dir " + cli.path("bad") + out,
       {"--config-dir", "circle.pbtxt' is the config of every algorithm on circle",
        "must leave algorithm.algo out (it sets 'td3_lag'; circle_td3_lag.pbtxt"}},
      {base + " --config-dir " + cli.path("elsewhere"),
       {"--config-dir", "circle.pbtxt' sets scenario 'goal', but its name says 'circle'"}},
      {"compare --scenarios circle --algos td3 --config-dir " + configs + " --out " +
           cli.path("a_file") + "/sub",
       {"--out", "a_file' is not a directory"}},
      {base + " --frob", {"compare", "--frob"}},
  };
  for (const Case& c : cases) {
    INFO("ubsrl " << c.args);
    RequireUsageError(cli(c.args), c.says);
  }
  CHECK_FALSE(std::filesystem::exists(cli.path("out")));
}

}  // namespace ubsrl::tool
