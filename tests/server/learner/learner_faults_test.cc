// Issue 12's acceptance tests of faults, with real processes on loopback
// (tests/support/learner_harness.h): an actor killed mid-stream and started again, the
// learner killed under two actors and resumed on the same port, and a stream dropped and
// resumed with resends, where every transition received must be accounted for exactly.
#include <signal.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "server/trainer/run_dir.h"
#include "tests/support/cli_harness.h"
#include "tests/support/learner_harness.h"

namespace ubsrl::testing {
namespace {

bool Connected(const v1::LearnerStatus& s, const std::string& id) {
  const v1::ActorStatus* a = FindActor(s, id);
  return a != nullptr && a->connected();
}

// The largest step in the first column of a run's CSV log (-1 if none).
int64_t LastLoggedStep(const std::string& path) {
  int64_t last = -1;
  std::istringstream in(ReadText(path));
  std::string line;
  std::getline(in, line);  // the header
  while (std::getline(in, line)) {
    if (!line.empty()) last = std::max<int64_t>(last, std::stoll(line.substr(0, line.find(','))));
  }
  return last;
}

int64_t StepsOf(const v1::LearnerStatus& s, const std::string& id) {
  const v1::ActorStatus* a = FindActor(s, id);
  return a != nullptr ? a->env_steps() : 0;
}

TEST_CASE("learner faults: an actor killed mid-stream, then started again with its id",
          "[learner][faults]") {
  Cli cli;
  const std::string config = cli.Write("tiny.pbtxt", TinyLearnerConfig(10'000'000));
  LearnerProcess learner =
      StartLearner(cli, "learner.log",
                   {"--config", config, "--out", cli.path("run"), "--address", "127.0.0.1:0"});
  std::unique_ptr<Process> victim = StartActor(cli, learner.address, "actor-1", 2);
  std::unique_ptr<Process> other = StartActor(cli, learner.address, "actor-2", 2);
  LearnerClient client(learner.address);

  v1::LearnerStatus before = client.StatusWhen(
      [](const v1::LearnerStatus& s) {
        return Connected(s, "actor-1") && Connected(s, "actor-2") && StepsOf(s, "actor-1") > 0 &&
               StepsOf(s, "actor-2") > 0;
      },
      seconds(60), "both actors streaming");
  const v1::ActorStatus first = *FindActor(before, "actor-1");

  // kill -9: the learner sees the stream end, and carries on with the other actor.
  CHECK(victim->KillAndWait() == 128 + SIGKILL);
  const v1::LearnerStatus gone =
      client.StatusWhen([](const v1::LearnerStatus& s) { return !Connected(s, "actor-1"); },
                        seconds(30), "the killed actor shown not connected");
  const int64_t frozen = StepsOf(gone, "actor-1");
  const v1::LearnerStatus later = client.StatusWhen(
      [&](const v1::LearnerStatus& s) {
        return s.env_steps() > gone.env_steps() && StepsOf(s, "actor-2") > StepsOf(gone, "actor-2");
      },
      seconds(30), "env steps rising from the other actor");
  CHECK(Connected(later, "actor-2"));
  CHECK_FALSE(Connected(later, "actor-1"));
  CHECK(StepsOf(later, "actor-1") == frozen);
  CHECK(later.state() == "training");

  // The same id again: a new process, so a new stream epoch, in the record kept for the id.
  std::unique_ptr<Process> again = StartActor(cli, learner.address, "actor-1", 2);
  const v1::LearnerStatus back = client.StatusWhen(
      [&](const v1::LearnerStatus& s) {
        return Connected(s, "actor-1") && StepsOf(s, "actor-1") > frozen;
      },
      seconds(60), "the restarted actor connected and streaming");
  const v1::ActorStatus& second = *FindActor(back, "actor-1");
  CHECK(second.stream_epoch() != first.stream_epoch());
  CHECK(second.actor_index() == first.actor_index());
  CHECK(back.actors_size() == 2);
  CHECK(RefusedTotal(back) == 0);
  CHECK(back.ingest().duplicate_transitions() == 0);

  learner.process->Stop();
  const std::optional<int> learner_code = learner.process->Wait(seconds(60));
  const std::optional<int> other_code = other->Wait(seconds(30));
  const std::optional<int> again_code = again->Wait(seconds(30));
  INFO("learner log:\n" << learner.process->log());
  INFO("actor-2 log:\n" << other->log());
  INFO("restarted actor-1 log:\n" << again->log());
  CHECK(learner_code == 0);
  CHECK(other_code == 0);
  CHECK(again_code == 0);
  CHECK(Has(again->log(), "the learner is shutting down (stop requested)"));
}

TEST_CASE("learner faults: the learner killed under two actors resumes on its port",
          "[learner][faults]") {
  Cli cli;
  // Room after the restart for both actors to come back: one reconnected actor streams ~6k
  // env steps/s, and the other may still be in a backoff of up to 5 s (actors/backoff.h) plus
  // gRPC's own connect time; at 40,000 the resumed run once reached its budget on one actor.
  constexpr int64_t kSteps = 120000;
  const std::string config =
      cli.Write("tiny.pbtxt", TinyLearnerConfig(kSteps, "checkpoint_every: 5000"));
  const std::string out = cli.path("run");
  LearnerProcess first = StartLearner(
      cli, "learner1.log", {"--config", config, "--out", out, "--address", "127.0.0.1:0"});
  std::unique_ptr<Process> a1 = StartActor(cli, first.address, "actor-1");
  std::unique_ptr<Process> a2 = StartActor(cli, first.address, "actor-2");

  v1::LearnerStatus before;
  {
    LearnerClient client(first.address);
    before = client.StatusWhen(
        [&](const v1::LearnerStatus& s) {
          return s.env_steps() >= 12000 && Connected(s, "actor-1") && Connected(s, "actor-2") &&
                 std::filesystem::exists(out + "/checkpoint.pb");
        },
        seconds(60), "training past a checkpoint");
  }
  CHECK(first.process->KillAndWait() == 128 + SIGKILL);
  // What the resumed run starts from, and what the killed one had logged past it.
  const absl::StatusOr<proto::Checkpoint> at_kill = trainer::ReadCheckpoint(out + "/checkpoint.pb");
  REQUIRE(at_kill.ok());
  const int64_t logged =
      std::max(LastLoggedStep(out + "/episodes.csv"), LastLoggedStep(out + "/eval.csv"));
  const int64_t expected_lost = std::max<int64_t>(0, logged - at_kill->env_steps());
  const size_t log1_at_kill = a1->log().size(), log2_at_kill = a2->log().size();

  // The actors live on, backing off between attempts to reach the learner.
  const auto backing_off = [](Process& a, size_t from) {
    return Eventually([&] { return a.log().find("; retry ", from) != std::string::npos; },
                      seconds(30));
  };
  {
    INFO("actor-1 log:\n" << a1->log());
    INFO("actor-2 log:\n" << a2->log());
    CHECK(backing_off(*a1, log1_at_kill));
    CHECK(backing_off(*a2, log2_at_kill));
    CHECK(a1->Running());
    CHECK(a2->Running());
  }

  // The same run folder and port; the actors find it by themselves.
  LearnerProcess second =
      StartLearner(cli, "learner2.log", {"--out", out, "--resume", "--address", first.address});
  CHECK(second.port == first.port);
  LearnerClient client(second.address);
  const v1::LearnerStatus resumed = client.StatusWhen(
      [](const v1::LearnerStatus& s) {
        return Connected(s, "actor-1") && Connected(s, "actor-2") && StepsOf(s, "actor-1") > 0 &&
               StepsOf(s, "actor-2") > 0;
      },
      seconds(60), "both actors reconnected and streaming");
  INFO("resumed status: " << resumed.ShortDebugString());
  CHECK(resumed.experiment_id() == before.experiment_id());
  CHECK(resumed.resumed_from() == out + "/checkpoint.pb");
  CHECK(resumed.env_steps() > at_kill->env_steps());
  CHECK(resumed.env_steps_lost() == expected_lost);
  CHECK(expected_lost > 0);  // killed between checkpoints, after episodes were logged
  CHECK(resumed.parameter_version() >= at_kill->parameter_version());
  CHECK(RefusedTotal(resumed) == 0);  // the resends were accepted
  for (const char* id : {"actor-1", "actor-2"}) {
    INFO(id);
    // The same processes: the same epochs, continued.
    CHECK(FindActor(resumed, id)->stream_epoch() == FindActor(before, id)->stream_epoch());
  }

  // The run completes; the actors stop on its Shutdown.
  const std::optional<int> learner_code = second.process->Wait(seconds(120));
  const std::optional<int> code1 = a1->Wait(seconds(30));
  const std::optional<int> code2 = a2->Wait(seconds(30));
  INFO("learner1 log:\n" << first.process->log());
  INFO("learner2 log:\n" << second.process->log());
  INFO("actor-1 log:\n" << a1->log());
  INFO("actor-2 log:\n" << a2->log());
  CHECK(learner_code == 0);
  CHECK(Has(second.process->log(), "done at env step"));
  // The counters went on from the checkpoint (the state itself is restored byte for byte,
  // tests/server/trainer/local_trainer_test.cc "Resume continues from the checkpoint").
  const absl::StatusOr<proto::Checkpoint> final_checkpoint =
      trainer::ReadCheckpoint(out + "/checkpoint.pb");
  REQUIRE(final_checkpoint.ok());
  CHECK(final_checkpoint->env_steps() >= kSteps);
  CHECK(final_checkpoint->update_rounds() > at_kill->update_rounds());
  CHECK(final_checkpoint->parameter_version() > at_kill->parameter_version());
  CHECK(final_checkpoint->experiment_id() == at_kill->experiment_id());
  CHECK(code1 == 0);
  CHECK(code2 == 0);
  for (Process* a : {a1.get(), a2.get()}) {
    // The restarted learner starts each epoch's sequence at the oldest batch held unacked.
    CHECK(Has(a->log(), "reconnected: the learner holds sequence <= "));
    CHECK_FALSE(Has(a->log(), "out of order"));
    CHECK_FALSE(Has(a->log(), "ended the stream"));
    CHECK(Has(a->log(), "the learner is shutting down (done)"));
  }
}

TEST_CASE("learner faults: resends across a dropped stream keep every transition counted",
          "[learner][faults]") {
  Cli cli;
  const std::string config = cli.Write("tiny.pbtxt", TinyLearnerConfig(10'000'000));
  LearnerProcess learner =
      StartLearner(cli, "learner.log",
                   {"--config", config, "--out", cli.path("run"), "--address", "127.0.0.1:0"});
  LearnerClient client(learner.address);
  const std::string build =
      client
          .StatusWhen([](const v1::LearnerStatus& s) { return s.state() == "training"; },
                      seconds(60), "the learner training")
          .build_version();
  constexpr uint64_t kEpoch = 77;
  constexpr int kRows = 25;

  v1::Experiment experiment;
  {  // Batches 1..3, acked; then the stream fails (cancelled, no half-close).
    ActorStream stream(client);
    experiment = stream.Handshake(TestHello("flaky", kEpoch, build));
    for (uint64_t seq = 1; seq <= 3; ++seq) {
      REQUIRE(stream.SendBatch(ZeroBatch(experiment, kEpoch, seq, kRows)));
    }
    REQUIRE(stream.WaitAck(3));
    stream.Drop();
  }
  {  // The same epoch again, holding 2..5 unacked: 2 and 3 are resends.
    ActorStream stream(client);
    const v1::Experiment e = stream.Handshake(TestHello("flaky", kEpoch, build, 2));
    CHECK(e.acked_sequence() == 3);
    for (uint64_t seq = 2; seq <= 5; ++seq) {
      REQUIRE(stream.SendBatch(ZeroBatch(experiment, kEpoch, seq, kRows)));
    }
    REQUIRE(stream.WaitAck(5));
    stream.Drop();
  }
  {  // And one refused: batch 6 with a NaN.
    ActorStream stream(client);
    CHECK(stream.Handshake(TestHello("flaky", kEpoch, build, 6)).acked_sequence() == 5);
    v1::TransitionBatch bad = ZeroBatch(experiment, kEpoch, 6, kRows);
    SetValue(&bad, 0, 0, std::nanf(""));
    stream.SendBatch(bad);
    CHECK(stream.Finish().error_code() == grpc::StatusCode::INVALID_ARGUMENT);
  }

  const v1::LearnerStatus s = client.StatusWhen(
      [](const v1::LearnerStatus& st) {
        return st.ingest().queued_batches() == 0 && st.ingest().transitions_stored() == 5 * kRows;
      },
      seconds(30), "the five accepted batches stored");
  const v1::IngestStatus& i = s.ingest();
  INFO(i.DebugString());
  CHECK(i.batches_received() == 3 + 4 + 1);
  CHECK(i.transitions_received() == 8 * kRows);
  CHECK(i.duplicate_transitions() == 2 * kRows);
  CHECK(Refused(s, "non_finite") == kRows);
  CHECK(RefusedTotal(s) == kRows);
  CHECK(i.discarded_transitions() == 0);
  CheckIngestIdentity(s);
  CHECK(FindActor(s, "flaky")->env_steps() == 5 * kRows);
  CHECK(FindActor(s, "flaky")->resent_transitions() == 2 * kRows);

  learner.process->Stop();
  INFO("learner log:\n" << learner.process->log());
  CHECK(learner.process->Wait(seconds(60)) == 0);
}

}  // namespace
}  // namespace ubsrl::testing
