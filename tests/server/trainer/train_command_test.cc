// `ubsrl train` through the built binary (UBSRL_BIN, set by ubsrl_test): exit codes, error
// lines, a tiny run, resume, and a clean stop on SIGINT.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "server/trainer/run_dir.h"
#include "tests/support/cli_harness.h"

namespace ubsrl::trainer {
namespace {

const char* kTinyConfig = R"pb(
  scenario: "circle"
  steps: 3000
  start_steps: 1000
  update_after: 1000
  eval_every: 1500
  eval_episodes: 1
  checkpoint_every: 1000
  algorithm {
    algo: "td3"
    batch_size: 32
    actor { hidden: [ 16, 16 ] }
    critic { hidden: [ 16, 16 ] }
    safe_replay { capacity: 5000 }
  }
)pb";

// A shell snippet: waits (at most 30 s) until the learner of the backgrounded $pid wrote its
// port to `port`, or $pid ended.
std::string WaitForPort(const std::string& port) {
  return "for i in $(seq 1500); do [ -s '" + port +
         "' ] && break; kill -0 $pid 2>/dev/null || break; sleep 0.02; done; ";
}

using testing::CliRun;
using testing::Has;
using testing::RequireUsageError;

// A test directory with the tiny config in it; Train() runs `ubsrl train FLAGS`.
class TrainCli {
 public:
  TrainCli() { cli_.Write("tiny.pbtxt", kTinyConfig); }
  std::string config() const { return cli_.path("tiny.pbtxt"); }
  std::string out() const { return cli_.path("run"); }
  testing::Cli& cli() { return cli_; }
  CliRun Train(const std::string& flags) const { return cli_("train " + flags); }
  CliRun Shell(const std::string& script) const { return cli_.Shell(script); }
  // Runs `command` in the background as $pid, waits (at most 120 s, or until it ended) for its
  // first logged episode (the run is training), then runs `signal` (e.g. "kill -INT $pid") and
  // waits for it to end.
  CliRun InterruptAfterFirstEpisode(const std::string& command, const std::string& signal) const {
    return Shell(command + " & pid=$!; for i in $(seq 2400); do [ \"$(wc -l < '" +
                 RunDir(out()).episodes() +
                 "' 2>/dev/null || echo 0)\" -ge 2 ] && break; kill -0 $pid 2>/dev/null || break; "
                 "sleep 0.05; done; " +
                 signal + "; wait $pid");
  }

 private:
  testing::Cli cli_;
};

TEST_CASE("train rejects bad input with exit code 2 and one line naming the cause",
          "[trainer][cli]") {
  TrainCli t;
  const std::string out = " --out '" + t.out() + "'";
  struct Case {
    std::string flags;
    std::vector<std::string> says;
  };
  const std::vector<Case> cases = {
      {"--local --actors 2" + out, {"--actors is for the learner and actor processes"}},
      {"--local --envs 2" + out, {"--envs is for the learner and actor processes"}},
      {"--local --batch-transitions 8" + out,
       {"--batch-transitions is for the learner and actor processes"}},
      {"--local --max-unacked-batches 8" + out,
       {"--max-unacked-batches is for the learner and actor processes"}},
      {"--local --queue-batches 8" + out,
       {"--queue-batches is for the learner and actor processes"}},
      {"--local --tolerance-rounds 8" + out,
       {"--tolerance-rounds is for the learner and actor processes"}},
      {"--local --snapshot-every 1" + out,
       {"--snapshot-every is for the learner and actor processes"}},
      {"--snapshot-every 0" + out, {"--snapshot-every", "0"}},
      {"--local --lockstep" + out, {"--lockstep is for the learner and actor processes"}},
      {"--lockstep --actors 2" + out, {"--lockstep", "not with --actors other than 1"}},
      {"--lockstep --envs 4" + out, {"--lockstep", "not with --envs other than 1"}},
      {"--lockstep --snapshot-every 2" + out, {"--lockstep", "not with --snapshot-every"}},
      {"--lockstep --tolerance-rounds 2" + out, {"--lockstep", "not with --tolerance-rounds"}},
      {"--lockstep --resume" + out, {"--lockstep", "not with --resume"}},
      {"--actors 0" + out, {"--actors", "0"}},
      {"--queue-batches 1" + out, {"--queue-batches", "1"}},
      {"--batch-transitions 0" + out, {"--batch-transitions", "0"}},
      {"--envs 100 --max-unacked-batches 3" + out,
       {"--max-unacked-batches 3 cannot hold one step of 100 envs in batches of 32 rows",
        "at least 4"}},
      {"--local --scenario circle", {"train", "--out is required"}},
      {"--local extra" + out, {"train", "not expected", "extra"}},
      {"--local --algo ppo" + out, {"--algo", "ppo"}},
      {"--local --steps -5" + out, {"--steps", "-5"}},
      {"--local --steps 0" + out, {"--steps", "0"}},
      {"--local --steps" + out, {"--steps"}},
      {"--local --scenario nowhere" + out, {"--scenario: unknown scenario 'nowhere'"}},
      {"--local --robots 3 --scenario circle" + out,
       {"--robots: scenario circle has exactly 1 robot(s), not 3"}},
      {"--local --config /no/such/file.pbtxt" + out,
       {"--config: cannot open config file '/no/such/file.pbtxt'"}},
      {"--local --config /tmp" + out, {"--config", "'/tmp' is a directory, not a regular file"}},
      {"--local --resume" + out, {"--resume: no checkpoint in '" + t.out() + "'"}},
      {"--local --episodes 3" + out, {"train", "not expected", "--episodes"}},
  };
  for (const Case& c : cases) {
    INFO("ubsrl train " << c.flags);
    RequireUsageError(t.Train(c.flags), c.says);
  }
  t.cli().Write("tiny.pbtxt", "scenario: \"circle\"\nsteps: many\n");
  RequireUsageError(
      t.Train("--local --config '" + t.config() + "'" + out),
      {"--config: " + t.config() + ":2:8: Expected integer, got: many (in 'steps: many')"});
  // A field set in the config file is named as such, not as a flag.
  t.cli().Write("robots.pbtxt", "scenario: \"circle\"\nrobots: 3\n");
  const CliRun robots = t.Train("--local --config '" + t.cli().path("robots.pbtxt") + "'" + out);
  RequireUsageError(robots, {"robots (set in the config file '" + t.cli().path("robots.pbtxt") +
                             "'): scenario circle has exactly 1 robot(s), not 3"});
  CHECK_FALSE(Has(robots.err, "--robots"));
  t.cli().Write("algo.pbtxt", "algorithm { algo: \"ppo\" }\n");
  RequireUsageError(t.Train("--local --config '" + t.cli().path("algo.pbtxt") + "'" + out),
                    {"algorithm.algo 'ppo' is unknown"});
  CHECK_FALSE(std::filesystem::exists(t.out()));
}

TEST_CASE("train refuses a config too large for the machine before allocating", "[trainer][cli]") {
  TrainCli t;
  const std::string out = " --out '" + t.out() + "'";
  // 1e10 rows of circle transitions: hundreds of GiB. Refused by name, with the bytes, and
  // without creating the run directory (no std::bad_alloc, no empty run folder).
  t.cli().Write("big.pbtxt", "algorithm { algo: \"td3\" safe_replay { capacity: 10000000000 } }\n");
  const CliRun big = t.Train("--local --config '" + t.cli().path("big.pbtxt") + "'" + out);
  RequireUsageError(big, {"algorithm.safe_replay.capacity 10000000000 needs about", "bytes",
                          "more than the", "of memory this machine has"});
  t.cli().Write("wide.pbtxt",
                "algorithm { algo: \"ubsrl\" critic { hidden: [ 65536, 65536 ] } }\n");
  RequireUsageError(t.Train("--local --config '" + t.cli().path("wide.pbtxt") + "'" + out),
                    {"algorithm.critic.hidden [65536, 65536] needs about", "GiB"});
  t.cli().Write("unsafe.pbtxt",
                "algorithm { algo: \"ubsrl\" unsafe_replay { capacity: 10000000000 } }\n");
  RequireUsageError(t.Train("--local --config '" + t.cli().path("unsafe.pbtxt") + "'" + out),
                    {"algorithm.unsafe_replay.capacity 10000000000"});
  CHECK_FALSE(std::filesystem::exists(t.out()));
}

// On-policy through the learner (server/learner/learner.cc Ingest): only rows acted with the
// current parameter version join the rollout, each full rollout is one update and the next
// version, the rest are counted stale.
TEST_CASE("train trains an on-policy algorithm through the learner, one version per rollout",
          "[trainer][cli][distributed]") {
  TrainCli t;
  t.cli().Write("rollout.pbtxt",
                "algorithm { algo: \"ppo_lag\" rollout_steps: 300 update_iters: 1 "
                "actor { hidden: 16 } critic { hidden: 16 } }\neval_every: 30000\n"
                "eval_episodes: 1\n");
  const std::string port = t.out() + "/.learner.port";
  const CliRun r = t.Shell(
      "\"$BIN\" train --config '" + t.cli().path("rollout.pbtxt") + "' --steps 60000 --actors 1 " +
      "--out '" + t.out() + "' > '" + t.out() + ".log' 2>&1 & pid=$!; " + WaitForPort(port) +
      "for i in $(seq 40); do \"$BIN\" status --learner " + "127.0.0.1:$(cat '" + port +
      "') --json 2>/dev/null && echo '@@'; sleep 0.05; done; " + "wait $pid");
  const std::string log = testing::ReadText(t.out() + ".log");
  INFO(log);
  REQUIRE(r.code == 0);
  const auto checkpoint = ReadCheckpoint(RunDir(t.out()).checkpoint());
  REQUIRE(checkpoint.ok());
  CHECK(checkpoint->env_steps() >= 60000);
  // Every version after 0 is one learned rollout, and a rollout is full before it is learned.
  const int64_t rollouts = checkpoint->env_steps() / 300;
  CHECK(Has(log, std::to_string(rollouts) + " rollout updates"));
  CHECK(checkpoint->parameter_version() == static_cast<uint64_t>(rollouts));
  // The actor acted with the versions as they came: the last rollout was filled with rows of
  // version rollouts - 1, and the actor may have had the last one too.
  const std::string actor = testing::ReadText(t.out() + "/actor-1.log");
  const size_t at = actor.rfind("last policy version ");
  REQUIRE(at != std::string::npos);
  const int64_t last = std::stoll(actor.substr(at + 20));
  CHECK(last >= rollouts - 1);
  CHECK(last <= rollouts);
  // Status while it trained: the rollout instead of the stores, and the received transitions
  // accounted for.
  int samples = 0;
  size_t from = 0;
  for (size_t end = r.out.find("@@", from); end != std::string::npos;
       from = end + 2, end = r.out.find("@@", from)) {
    const std::string json = r.out.substr(from, end - from);
    if (!Has(json, "\"state\": \"training\"")) continue;
    INFO(json);
    ++samples;
    CHECK(Has(json, "\"capacity\": \"300\""));
    CHECK_FALSE(Has(json, "\"safeStore\""));
    auto number = [&](const std::string& key) -> int64_t {
      const size_t key_at = json.find("\"" + key + "\": \"");
      return key_at == std::string::npos ? 0 : std::stoll(json.substr(key_at + key.size() + 5));
    };
    // Received but not yet stored or dropped: at most the batch a stream holds back, the
    // queue's 2 and the one being ingested, of 32 rows each.
    const int64_t pending = number("transitionsReceived") -
                            (number("transitionsStored") + number("duplicateTransitions") +
                             number("discardedTransitions") + number("staleTransitions"));
    CHECK(pending >= 0);
    CHECK(pending <= 4 * 32);
  }
  CHECK(samples >= 3);
  const CliRun eval = t.cli()("eval --run '" + t.out() + "' --episodes 1");
  INFO(eval.both());
  CHECK(eval.code == 0);
}

TEST_CASE("train --lockstep is the --local run, update for update", "[trainer][cli][distributed]") {
  // Off-policy with both stores, the warm-up, concurrent tiers and a checkpoint (the acting
  // stream re-seeded) inside the run; a Lagrangian with a stochastic policy, whose multiplier
  // follows the episode ends; on-policy, a rollout per version.
  const std::pair<const char*, const char*> configs[] = {
      {"ubsrl", R"pb(scenario: "circle"
                     steps: 3000
                     start_steps: 700
                     update_after: 900
                     eval_every: 1000
                     eval_episodes: 1
                     checkpoint_every: 1100
                     algorithm {
                       algo: "ubsrl"
                       batch_size: 32
                       concurrent_tiers: true
                       actor { hidden: [ 16 ] }
                       critic { hidden: [ 16 ] }
                       lyapunov { hidden: [ 16 ] }
                     })pb"},
      {"sac_lag", R"pb(scenario: "circle"
                       steps: 2500
                       start_steps: 500
                       update_after: 500
                       update_every: 3
                       eval_every: 1250
                       eval_episodes: 1
                       checkpoint_every: 1000
                       algorithm {
                         algo: "sac_lag"
                         batch_size: 32
                         actor { hidden: [ 16 ] }
                         critic { hidden: [ 16 ] }
                       })pb"},
      {"ppo_lag", R"pb(scenario: "circle"
                       steps: 1800
                       eval_every: 900
                       eval_episodes: 1
                       checkpoint_every: 700
                       algorithm {
                         algo: "ppo_lag"
                         rollout_steps: 300
                         update_iters: 1
                         actor { hidden: [ 16 ] }
                         critic { hidden: [ 16 ] }
                       })pb"}};
  for (const auto& [name, text] : configs) {
    INFO(name);
    TrainCli t;
    const std::string config = t.cli().Write(std::string(name) + ".pbtxt", text);
    const std::string local = t.cli().path("local"), lockstep = t.cli().path("lockstep");
    const CliRun a = t.Train("--local --config '" + config + "' --out '" + local + "'");
    INFO(a.both());
    REQUIRE(a.code == 0);
    const CliRun b = t.Train("--lockstep --config '" + config + "' --out '" + lockstep + "'");
    INFO(b.both());
    INFO(testing::ReadText(lockstep + "/actor-1.log"));
    REQUIRE(b.code == 0);
    const std::string evals = testing::ReadText(RunDir(local).eval());
    REQUIRE(std::count(evals.begin(), evals.end(), '\n') >= 3);  // header and 2+ evaluations
    CHECK(testing::ReadText(RunDir(lockstep).eval()) == evals);
    const std::string episodes =
        testing::WithoutLastField(testing::ReadText(RunDir(local).episodes()));
    REQUIRE(std::count(episodes.begin(), episodes.end(), '\n') >= 4);
    CHECK(testing::WithoutLastField(testing::ReadText(RunDir(lockstep).episodes())) == episodes);
  }
}

TEST_CASE("train runs, refuses to overwrite, and resumes", "[trainer][cli]") {
  TrainCli t;
  const std::string base = "--local --config '" + t.config() + "' --out '" + t.out() + "'";
  const CliRun first = t.Train(base + " --seed 3");
  INFO(first.both());
  REQUIRE(first.code == 0);
  // update_after 1000, update_every 2 (default): rounds at steps 1000, 1002, ..., 3000.
  CHECK(Has(first.out, "done at env step 3000: 6 episodes, 1001 updates in "));
  const RunDir run(t.out());
  CHECK(std::filesystem::exists(run.episodes()));
  CHECK(std::filesystem::exists(run.eval()));
  CHECK(std::filesystem::exists(run.config()));
  auto checkpoint = ReadCheckpoint(run.checkpoint());
  REQUIRE(checkpoint.ok());
  CHECK(checkpoint->config().seed() == 3);  // the flag overrides the file
  CHECK(checkpoint->env_steps() == 3000);

  RequireUsageError(t.Train(base + " --seed 3"), {"already holds a checkpoint"});
  RequireUsageError(t.Train(base + " --seed 3 --algo sac --resume"),
                    {"differs from the checkpoint's", "algorithm.algo"});
  // A budget at or below the checkpoint's step is refused, not shown as 100% or more.
  for (const char* steps : {"3000", "2000"}) {
    INFO(steps);
    RequireUsageError(
        t.Train("--local --resume --steps " + std::string(steps) + " --out '" + t.out() + "'"),
        {"the checkpoint is at env step 3000", "steps must be above that",
         std::string("got ") + steps});
  }

  // Without --config, --resume starts from the checkpoint's config.
  const CliRun resumed = t.Train("--local --resume --steps 4000 --out '" + t.out() + "'");
  INFO(resumed.both());
  REQUIRE(resumed.code == 0);
  CHECK(Has(resumed.out, "resuming td3 on circle"));
  checkpoint = ReadCheckpoint(run.checkpoint());
  REQUIRE(checkpoint.ok());
  CHECK(checkpoint->env_steps() == 4000);
  CHECK(checkpoint->config().seed() == 3);
}

TEST_CASE("train warns when update_after leaves no update round", "[trainer][cli]") {
  TrainCli t;
  const CliRun r =
      t.Train("--local --config '" + t.config() + "' --steps 800 --out '" + t.out() + "'");
  INFO(r.both());
  REQUIRE(r.code == 0);
  CHECK(Has(r.err,
            "ubsrl: warning: update_after (1000) is not below steps (800): this run "
            "takes no update round and will not learn"));
  CHECK(Has(r.out, "done at env step 800: 1 episodes, 0 updates in "));
  const CliRun learns = t.Train("--local --config '" + t.config() + "' --steps 1200 --out '" +
                                t.cli().path("learns") + "'");
  CHECK(learns.code == 0);
  CHECK_FALSE(Has(learns.err, "will not learn"));
}

TEST_CASE("SIGINT stops train with a final checkpoint and exit code 3", "[trainer][cli]") {
  TrainCli t;
  const RunDir run(t.out());
  const CliRun r = t.InterruptAfterFirstEpisode("\"$BIN\" train --local --config '" + t.config() +
                                                    "' --steps 100000000 --out '" + t.out() + "'",
                                                "kill -INT $pid");
  INFO(r.both());
  CHECK(r.code == 3);
  CHECK(Has(r.out, "stopped at env step"));
  CHECK(Has(r.out, "--resume"));
  const auto checkpoint = ReadCheckpoint(run.checkpoint());
  REQUIRE(checkpoint.ok());
  // At least the logged episode's 500 steps, far from the budget.
  CHECK(checkpoint->env_steps() >= 500);
  CHECK(checkpoint->env_steps() < 100000000);
  const size_t at = r.out.find("stopped at env step ");
  REQUIRE(at != std::string::npos);
  CHECK(std::stoll(r.out.substr(at + 20)) == checkpoint->env_steps());
}

TEST_CASE("train without --local runs a learner and actor processes on loopback",
          "[trainer][cli][distributed]") {
  TrainCli t;
  const RunDir run(t.out());
  // 30,000 steps: long enough for both actors to connect (the tiny config's 3,000 can be done
  // by the first actor before the second has started).
  const CliRun r =
      t.Train("--config '" + t.config() + "' --steps 30000 --actors 2 --out '" + t.out() + "'");
  INFO(r.both());
  REQUIRE(r.code == 0);
  CHECK(Has(r.out, "training with 2 actor process(es) of 1 env(s) each; learner on 127.0.0.1:"));
  const auto checkpoint = ReadCheckpoint(run.checkpoint());
  REQUIRE(checkpoint.ok());
  // The learner stops at the first batch that reaches the budget (batches of 32 by default).
  CHECK(checkpoint->env_steps() >= 30000);
  CHECK(checkpoint->env_steps() < 30000 + 32);
  CHECK(Has(r.out, "done at env step " + std::to_string(checkpoint->env_steps())));
  CHECK_FALSE(checkpoint->experiment_id().empty());
  for (const char* log : {"actor-1.log", "actor-2.log"}) {
    const std::string text = testing::ReadText(t.out() + "/" + log);
    INFO(log << ": " << text);
    CHECK(Has(text, "the learner is shutting down (done)"));
  }
  // The same run folder as --local: eval loads it.
  const CliRun eval = t.cli()("eval --run '" + t.out() + "' --episodes 1");
  INFO(eval.both());
  CHECK(eval.code == 0);
}

// `ubsrl train` keeps its actors close behind the learner (train_command.cc): an actor's
// transitions not yet stored are at most (4 unacked + 1 open) batches of 32, one its stream
// holds back and the queue's 2, and the rate limiter lets 16 rounds of 2 env steps in ahead:
// about 290 env steps or 145 update rounds, with a snapshot every 20 rounds a lag of at most 8
// versions, 9 with the snapshot in flight, 10 with the warm-up's extra version. The
// standalone binaries' window (--batch-transitions 256 --max-unacked-batches 64
// --queue-batches 16 --tolerance-rounds 256) showed lags of 87-240 on this config.
TEST_CASE("train's actors act within a few parameter versions of the learner",
          "[trainer][cli][distributed]") {
  TrainCli t;
  const std::string port = t.out() + "/.learner.port";
  // Status until 10 samples show the actor (at most ~60 s), then Ctrl-C.
  const CliRun r = t.Shell(
      "\"$BIN\" train --config '" + t.config() + "' --steps 100000000 --actors 1 --out '" +
      t.out() + "' >/dev/null 2>&1 & pid=$!; " + WaitForPort(port) +
      "n=0; for i in $(seq 600); do s=$(\"$BIN\" status --learner 127.0.0.1:$(cat '" + port +
      "') --json 2>/dev/null); case \"$s\" in *versionLag*) echo \"$s\"; n=$((n+1));; esac; "
      "[ $n -ge 10 ] && break; sleep 0.05; done; kill -INT $pid; wait $pid");
  INFO(r.both());
  REQUIRE(r.code == 3);  // stopped
  int samples = 0;
  int64_t worst = 0;
  for (size_t at = r.out.find("\"versionLag\": \""); at != std::string::npos;
       at = r.out.find("\"versionLag\": \"", at + 1)) {
    const int64_t lag = std::stoll(r.out.substr(at + 15));
    CHECK(lag >= 0);
    worst = std::max(worst, lag);
    ++samples;
  }
  CHECK(samples == 10);
  CHECK(worst <= 10);
}

TEST_CASE("Ctrl-C stops a distributed train with a checkpoint and exit code 3",
          "[trainer][cli][distributed]") {
  TrainCli t;
  const RunDir run(t.out());
  // setsid: the run gets a process group of its own, which the "Ctrl-C" (SIGINT to the
  // group) reaches as a terminal's would: the tool, the learner and the actors.
  const CliRun r =
      t.InterruptAfterFirstEpisode("setsid \"$BIN\" train --config '" + t.config() +
                                       "' --steps 100000000 --actors 1 --out '" + t.out() + "'",
                                   "kill -INT -$pid");
  INFO(r.both());
  CHECK(r.code == 3);
  CHECK(Has(r.out, "stopped at env step"));
  CHECK(Has(r.out, "--resume"));
  const auto checkpoint = ReadCheckpoint(run.checkpoint());
  REQUIRE(checkpoint.ok());
  CHECK(checkpoint->env_steps() >= 500);
  CHECK(checkpoint->env_steps() < 100000000);
}

// On a terminal the progress line is rewritten in place: each rewrite must fit the width,
// or the terminal wraps it and leaves stale lines behind.
TEST_CASE("the progress line fits an 80-column terminal", "[trainer][cli]") {
  TrainCli t;
  // script(1) gives the run a pseudo-terminal of 80 columns and records what it wrote.
  const CliRun r =
      t.Shell("script -qefc \"stty cols 80 rows 24; '$BIN' train --local --config '" + t.config() +
              "' --out '" + t.out() + "'\" '" + t.cli().path("tty.log") + "' > /dev/null");
  INFO(r.both());
  REQUIRE(r.code == 0);
  const std::string tty = testing::ReadText(t.cli().path("tty.log"));
  size_t rewrites = 0;
  size_t start = 0;
  while ((start = tty.find("\rstep ", start)) != std::string::npos) {
    ++start;
    const size_t end = tty.find_first_of("\r\n\033", start);
    const std::string line = tty.substr(start, end - start);
    INFO(line);
    CHECK(line.size() <= 79);
    CHECK(line.rfind("step ", 0) == 0);
    ++rewrites;
  }
  CHECK(rewrites >= 1);
}

}  // namespace
}  // namespace ubsrl::trainer
