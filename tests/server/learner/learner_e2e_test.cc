// Issue 12's acceptance test, end to end: a real ubsrl-learner and two ubsrl-actor processes
// on loopback train the tiny formation_circle run (tests/support/learner_harness.h) to its
// budget. While it trains, `ubsrl status --json` is polled; the learner's last word comes
// from a WatchStatus stream that stays open while the learner stops (it answers until its
// server shuts down). Nothing is mocked.
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "common/concurrency/mutex.h"
#include "server/learner/rate_limiter.h"
#include "tests/support/cli_harness.h"
#include "tests/support/learner_harness.h"

namespace ubsrl::testing {
namespace {

constexpr int64_t kSteps = 30000;

bool NoneConnected(const v1::LearnerStatus& s) {
  return std::none_of(s.actors().begin(), s.actors().end(),
                      [](const v1::ActorStatus& a) { return a.connected(); });
}

void CheckStore(const v1::StoreStatus& store) {
  INFO(store.ShortDebugString());
  CHECK(store.size() == std::min(store.inserted(), store.capacity()));
}

TEST_CASE("learner e2e: a learner and two actors train formation_circle to the budget",
          "[learner][e2e]") {
  Cli cli;
  const std::string config = cli.Write("tiny.pbtxt", TinyLearnerConfig(kSteps));
  const std::string out = cli.path("run");
  LearnerProcess learner = StartLearner(
      cli, "learner.log", {"--config", config, "--out", out, "--address", "127.0.0.1:0"});
  std::unique_ptr<Process> actor1 = StartActor(cli, learner.address, "actor-1");
  std::unique_ptr<Process> actor2 = StartActor(cli, learner.address, "actor-2");
  LearnerClient client(learner.address);

  // A watcher thread reads WatchStatus until the learner is done and both actors have gone;
  // meanwhile this thread runs `ubsrl status --json` about every second, until the learner
  // stops answering new calls (it does once it is done).
  grpc::ClientContext watch;
  // Generous: the run takes ~10 s, but deploy/test-tsan.sh runs this under ThreadSanitizer.
  watch.set_deadline(std::chrono::system_clock::now() + seconds(400));
  Mutex mu;
  v1::LearnerStatus last;  // the watcher's newest
  bool watching = true;
  std::thread watcher([&] {
    v1::WatchStatusRequest request;
    request.set_interval_seconds(0.1);
    std::unique_ptr<grpc::ClientReader<v1::LearnerStatus>> reader =
        client.stub().WatchStatus(&watch, request);
    for (v1::LearnerStatus s; reader->Read(&s);) {
      MutexLock lock(&mu);
      last = s;
      if (s.state() == "done" && NoneConnected(s)) break;
    }
    watch.TryCancel();
    reader->Finish();
    MutexLock lock(&mu);
    watching = false;
  });
  std::vector<v1::LearnerStatus> polls;  // from `ubsrl status --json`, while training
  std::vector<CliRun> failed_polls;
  while (true) {
    {
      MutexLock lock(&mu);
      if (!watching ||
          (!last.state().empty() && last.state() != "training" && last.state() != "starting")) {
        break;
      }
    }
    const CliRun status = cli("status --learner " + learner.address + " --json");
    v1::LearnerStatus parsed;
    if (status.code != 0 ||
        !google::protobuf::util::JsonStringToMessage(status.out, &parsed).ok()) {
      failed_polls.push_back(status);
      break;  // the learner stopped answering: it is stopping
    }
    if (parsed.state() == "training") polls.push_back(std::move(parsed));
    std::this_thread::sleep_for(seconds(1));
  }
  watcher.join();
  INFO("last status: " << last.DebugString());
  // A poll may fail only because the learner was done by then.
  for (const CliRun& f : failed_polls) {
    INFO(f.both());
    CHECK(f.code == 1);
    CHECK(Has(f.err, "no learner answered"));
    CHECK(last.state() == "done");
  }

  // Learner, then actors: all end by themselves with 0 (the actors on the learner's Shutdown).
  const std::optional<int> learner_code = learner.process->Wait(seconds(60));
  const std::optional<int> code1 = actor1->Wait(seconds(30));
  const std::optional<int> code2 = actor2->Wait(seconds(30));
  INFO("learner log:\n" << learner.process->log());
  INFO("actor-1 log:\n" << actor1->log());
  INFO("actor-2 log:\n" << actor2->log());
  CHECK(learner_code == 0);
  CHECK(code1 == 0);
  CHECK(code2 == 0);
  CHECK(Has(actor1->log(), "the learner is shutting down (done)"));
  CHECK(Has(actor2->log(), "the learner is shutting down (done)"));

  {  // What the polls while training showed.
    INFO(polls.size() << " status polls while training");
    REQUIRE(polls.size() >= 2);
    const std::string experiment = polls.front().experiment_id();
    bool both_connected = false, stores_filling = false;
    std::map<std::string, std::pair<uint64_t, uint64_t>> actor_versions;  // min, max
    for (const v1::LearnerStatus& p : polls) {
      CHECK(p.experiment_id() == experiment);
      CHECK(p.scenario() == "formation_circle");
      CHECK(p.robots() == 3);
      CheckStore(p.safe_store());
      CheckStore(p.unsafe_store());
      const v1::ActorStatus* a1 = FindActor(p, "actor-1");
      const v1::ActorStatus* a2 = FindActor(p, "actor-2");
      both_connected |= a1 != nullptr && a2 != nullptr && a1->connected() && a2->connected();
      stores_filling |= p.safe_store().size() > 0 && p.unsafe_store().size() > 0;
      for (const v1::ActorStatus& a : p.actors()) {
        auto [it, fresh] =
            actor_versions.try_emplace(a.actor_id(), a.policy_version(), a.policy_version());
        it->second.first = std::min(it->second.first, a.policy_version());
        it->second.second = std::max(it->second.second, a.policy_version());
      }
    }
    CHECK(both_connected);
    CHECK(stores_filling);
    // The learner's version rises across polls, and so does the one each actor acts with.
    CHECK(polls.back().parameter_version() > polls.front().parameter_version());
    REQUIRE(actor_versions.size() == 2);
    for (const auto& [id, range] : actor_versions) {
      INFO(id << " reported policy versions " << range.first << " to " << range.second);
      CHECK(range.second > range.first);
    }
  }

  // The learner's last status: done, everything it got accounted for.
  REQUIRE(last.state() == "done");
  CHECK(NoneConnected(last));
  REQUIRE(last.actors_size() == 2);
  const v1::IngestStatus& ingest = last.ingest();
  CheckIngestIdentity(last);
  CHECK(RefusedTotal(last) == 0);
  CHECK(ingest.duplicate_transitions() == 0);
  CHECK(ingest.queued_batches() == 0);
  // Each accepted transition is stored, or discarded when the budget was reached.
  int64_t accepted = 0;
  for (const v1::ActorStatus& a : last.actors()) {
    CHECK(a.env_steps() > 0);
    CHECK(a.resent_transitions() == 0);
    CHECK(a.dropped_batches() == 0);
    accepted += a.env_steps();
  }
  CHECK(accepted == ingest.transitions_stored() + ingest.discarded_transitions());
  // Every stored transition is an env step, in exactly one of U_S and U_D.
  CHECK(last.env_steps() >= kSteps);
  CHECK(last.env_steps_budget() == kSteps);
  CHECK(last.env_steps() == ingest.transitions_stored());
  CHECK(last.safe_store().inserted() + last.unsafe_store().inserted() == last.env_steps());
  CheckStore(last.safe_store());
  CheckStore(last.unsafe_store());
  CHECK(last.safe_store().size() > 0);
  CHECK(last.unsafe_store().size() > 0);
  // The local trainer's replay ratio: one round per update_every steps after update_after,
  // taken in both tiers, the last ones at the budget.
  const int64_t due = learner::RateLimiter(2000, 2, 256).RoundsDue(last.env_steps());
  CHECK(due > 0);
  CHECK(last.safe_update_rounds() == due);
  CHECK(last.unsafe_update_rounds() == due);
  CHECK(last.parameter_version() > 0);
  CHECK(last.episodes() > 0);
  REQUIRE(last.has_last_eval());
  CHECK(last.last_eval().env_steps() == last.env_steps());  // the evaluation at the budget
  CHECK(last.last_eval().episodes() == 1);

  // The run folder, and a policy `ubsrl eval` can run.
  for (const char* file :
       {"episodes.csv", "eval.csv", "config.pbtxt", "checkpoint.pb", "best.pb"}) {
    INFO(file);
    CHECK(std::filesystem::exists(out + "/" + file));
  }
  CHECK(static_cast<int64_t>(Lines(ReadText(out + "/episodes.csv")).size()) == last.episodes() + 1);
  const std::vector<std::string> evals = Lines(ReadText(out + "/eval.csv"));
  REQUIRE(evals.size() >= 2);
  CHECK(evals.back().rfind(std::to_string(last.env_steps()) + ",", 0) == 0);
  const CliRun eval = cli("eval --run " + out + " --episodes 1");
  INFO(eval.both());
  CHECK(eval.code == 0);
}

}  // namespace
}  // namespace ubsrl::testing
