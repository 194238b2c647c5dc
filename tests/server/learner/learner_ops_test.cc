// Issue 13's operations acceptance tests, with real processes on loopback
// (tests/support/learner_harness.h): SIGTERM to a training learner (health turns NOT_SERVING,
// a checkpoint, exit 0 within 10 s, its actors exit 0), the Prometheus endpoint checked by
// Debian's promtool, and --resume-if-present for service managers.
#include <signal.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "server/trainer/run_dir.h"
#include "tests/support/cli_harness.h"
#include "tests/support/learner_harness.h"

namespace ubsrl::testing {
namespace {

int64_t StepsOf(const v1::LearnerStatus& s, const std::string& id) {
  const v1::ActorStatus* a = FindActor(s, id);
  return a != nullptr ? a->env_steps() : 0;
}

// promtool: $UBSRL_PROMTOOL, else the one deploy/test.sh unpacks into build/tools, else PATH.
std::string Promtool() {
  if (const char* p = std::getenv("UBSRL_PROMTOOL")) return p;
  const std::string unpacked = std::string(std::getenv("UBSRL_BIN")) + "/../tools/usr/bin/promtool";
  if (std::filesystem::exists(unpacked)) return unpacked;
  return "promtool";
}

TEST_CASE("learner ops: SIGTERM while training: NOT_SERVING, a checkpoint, exit 0 within 10 s",
          "[learner][ops]") {
  Cli cli;
  const std::string config = cli.Write("tiny.pbtxt", TinyLearnerConfig(10'000'000));
  const std::string out = cli.path("run");
  LearnerProcess learner = StartLearner(
      cli, "learner.log", {"--config", config, "--out", out, "--address", "127.0.0.1:0"});
  std::unique_ptr<Process> a1 = StartActor(cli, learner.address, "actor-1", 2);
  std::unique_ptr<Process> a2 = StartActor(cli, learner.address, "actor-2", 2);
  LearnerClient client(learner.address);
  const v1::LearnerStatus training = client.StatusWhen(
      [](const v1::LearnerStatus& s) {
        return s.safe_update_rounds() > 0 && StepsOf(s, "actor-1") > 0 && StepsOf(s, "actor-2") > 0;
      },
      seconds(60), "both actors streaming and update rounds running");

  CHECK(cli("status --learner " + learner.address + " --health").out == "SERVING\n");
  // The health Watch stream sees every change until the learner goes away.
  std::unique_ptr<Process> watch = cli.Start(
      "ubsrl", {"status", "--learner", learner.address, "--health", "--watch"}, "health.log");
  const bool watching = Eventually([&] { return Has(watch->log(), "SERVING\n"); }, seconds(30));
  INFO("health watch:\n" << watch->log());
  REQUIRE(watching);

  const auto sent = std::chrono::steady_clock::now();
  learner.process->Stop();
  const std::optional<int> code = learner.process->Wait(seconds(10));
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  INFO("learner log:\n" << learner.process->log());
  REQUIRE(code.has_value());  // within 10 s
  CHECK(*code == 0);
  INFO("stopped in " << took << " s");
  CHECK(Has(learner.process->log(), "SIGTERM: stopping"));
  CHECK(Has(learner.process->log(), "stopped at env step"));
  for (Process* a : {a1.get(), a2.get()}) {
    const std::optional<int> actor_code = a->Wait(seconds(15));
    INFO("actor log:\n" << a->log());
    CHECK(actor_code == 0);
    CHECK(Has(a->log(), "the learner is shutting down (stop requested)"));
  }
  const absl::StatusOr<proto::Checkpoint> checkpoint =
      trainer::ReadCheckpoint(trainer::RunDir(out).checkpoint());
  REQUIRE(checkpoint.ok());
  CHECK(checkpoint->env_steps() >= training.env_steps());
  CHECK(checkpoint->update_rounds() >= training.safe_update_rounds());

  const std::optional<int> watch_code = watch->Wait(seconds(10));
  INFO("health watch:\n" << watch->log());
  CHECK(watch_code == 0);
  CHECK(Has(watch->log(), "SERVING\nNOT_SERVING\n"));
  // Gone: the check fails with exit 1.
  CHECK(cli("status --learner " + learner.address + " --health --timeout 2").code == 1);
}

TEST_CASE("learner ops: the metrics endpoint serves Prometheus text that promtool accepts",
          "[learner][ops][metrics]") {
  Cli cli;
  const std::string promtool = Promtool();
  INFO("promtool: " << promtool << " (deploy/test.sh unpacks Debian's into build/tools)");
  REQUIRE(cli.Shell("'" + promtool + "' --version").code == 0);

  const std::string config = cli.Write("tiny.pbtxt", TinyLearnerConfig(10'000'000));
  LearnerProcess learner = StartLearner(cli, "learner.log",
                                        {"--config", config, "--out", cli.path("run"), "--address",
                                         "127.0.0.1:0", "--metrics-address", "127.0.0.1:0"});
  std::unique_ptr<Process> actor = StartActor(cli, learner.address, "actor-1", 2);
  LearnerClient client(learner.address);
  client.StatusWhen(
      [](const v1::LearnerStatus& s) { return s.safe_update_rounds() > 0 && s.episodes() > 0; },
      seconds(60), "training with an episode ended");
  // "metrics on http://127.0.0.1:PORT/metrics"
  const std::string log = learner.process->log();
  const size_t at = log.find("metrics on http://");
  REQUIRE(at != std::string::npos);
  const std::string url = log.substr(at + 11, log.find('\n', at) - at - 11);
  INFO("url: " << url);

  const std::string fetch =
      "python3 -c \"import sys, urllib.request as u; sys.stdout.write("
      "u.urlopen(sys.argv[1], timeout=10).read().decode())\" ";
  const CliRun got = cli.Shell(fetch + "'" + url + "' > \"$DIR/metrics.txt\"");
  INFO(got.both());
  REQUIRE(got.code == 0);
  const std::string text = ReadText(cli.path("metrics.txt"));
  INFO(text);
  const CliRun check = cli.Shell("'" + promtool + "' check metrics < \"$DIR/metrics.txt\"");
  INFO("promtool: " << check.both());
  CHECK(check.code == 0);
  CHECK(check.both().empty());  // no lint complaints either

  const v1::LearnerStatus status = client.RequireStatus();
  CHECK(Has(text, "# TYPE ubsrl_env_steps_total counter\n"));
  CHECK(Has(text, "ubsrl_update_rounds_total{tier=\"evolution\"} "));
  CHECK(Has(text, "ubsrl_replay_size_transitions{store=\"safe\"} "));
  CHECK(Has(text, "ubsrl_actor_env_steps_total{actor=\"actor-1\"} "));
  CHECK(Has(text, "ubsrl_actors_connected 1\n"));
  CHECK(Has(text, "ubsrl_learner_info{experiment_id=\"" + status.experiment_id() + "\""));
  // The counter is the status's env steps at the time of the scrape (they only rise).
  const size_t steps_at = text.find("\nubsrl_env_steps_total ");
  REQUIRE(steps_at != std::string::npos);
  const int64_t scraped = std::stoll(text.substr(steps_at + 23));
  CHECK(scraped > 0);
  CHECK(scraped <= status.env_steps());

  // Other paths and methods.
  const std::string code_of =
      "python3 -c \"import sys, urllib.request as u, urllib.error as e\n"
      "try: u.urlopen(u.Request(sys.argv[1], method=sys.argv[2]), "
      "timeout=10)\nexcept e.HTTPError as x: print(x.code)\" ";
  CHECK(cli.Shell(code_of + "'" + url.substr(0, url.size() - 8) + "/nothing' GET").out == "404\n");
  CHECK(cli.Shell(code_of + "'" + url + "' POST").out == "405\n");
  learner.process->Stop();
  CHECK(learner.process->Wait(seconds(30)) == 0);
  CHECK(actor->Wait(seconds(30)) == 0);
}

TEST_CASE("learner ops: --resume-if-present starts, resumes, and leaves a finished run alone",
          "[learner][ops]") {
  Cli cli;
  // With the replay stores in the checkpoint: the resumed learner holds them again.
  const std::string config =
      cli.Write("tiny.pbtxt", TinyLearnerConfig(4000, "checkpoint_replay: true"));
  const std::string out = cli.path("run");
  const std::vector<std::string> flags = {
      "--config", config, "--out", out, "--address", "127.0.0.1:0", "--resume-if-present"};
  // No checkpoint yet: a fresh run, to its budget.
  LearnerProcess first = StartLearner(cli, "learner1.log", flags);
  std::unique_ptr<Process> actor = StartActor(cli, first.address, "actor-1", 2);
  REQUIRE(first.process->Wait(seconds(120)) == 0);
  CHECK(actor->Wait(seconds(30)) == 0);
  INFO(first.process->log());
  CHECK(Has(first.process->log(), "done at env step"));
  CHECK_FALSE(Has(first.process->log(), "resumed"));

  // Started again on the finished run (a reboot): nothing to do, exit 0.
  const CliRun again = cli.Shell("\"$BINDIR/ubsrl-learner\" --config '" + config + "' --out '" +
                                 out + "' --address 127.0.0.1:0 --resume-if-present");
  INFO(again.both());
  CHECK(again.code == 0);
  CHECK(Has(again.err, "is complete (env step"));

  // A larger budget: it resumes.
  const std::string longer =
      cli.Write("longer.pbtxt", TinyLearnerConfig(8000, "checkpoint_replay: true"));
  const absl::StatusOr<proto::Checkpoint> done =
      trainer::ReadCheckpoint(trainer::RunDir(out).checkpoint());
  REQUIRE(done.ok());
  CHECK_FALSE(done->safe_replay_file().empty());
  LearnerProcess second = StartLearner(
      cli, "learner2.log",
      {"--config", longer, "--out", out, "--address", "127.0.0.1:0", "--resume-if-present"});
  LearnerClient client(second.address);
  const v1::LearnerStatus resumed = client.RequireStatus();
  CHECK(resumed.resumed_from() == out + "/checkpoint.pb");
  CHECK(resumed.env_steps_lost() == 0);  // the run before ended cleanly
  // Every stored transition is in one of the stores (capacity 20,000 > 4,000 steps).
  CHECK(resumed.safe_store().size() + resumed.unsafe_store().size() == done->env_steps());
  CHECK(resumed.safe_store().size() > 0);
  second.process->Stop();
  CHECK(second.process->Wait(seconds(30)) == 0);

  // --resume and --resume-if-present exclude each other.
  RequireUsageError(
      cli.Shell("\"$BINDIR/ubsrl-learner\" --out '" + out + "' --resume --resume-if-present"),
      {"--resume"}, "ubsrl-learner: ");
}

}  // namespace
}  // namespace ubsrl::testing
