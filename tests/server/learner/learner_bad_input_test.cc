// Issue 12's acceptance test of what the learner refuses: a test client speaking the Connect
// protocol through the generated stub (tests/support/learner_harness.h ActorStream) against
// a real ubsrl-learner process, while a real ubsrl-actor streams beside it. Each bad batch or
// handshake goes on a stream of its own, which the learner must end with the fitting gRPC
// code and a message naming the problem; nothing of a refused batch may be stored, every
// refusal is counted under its reason, and the real actor must not notice any of it.
#include <grpcpp/grpcpp.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "tests/support/cli_harness.h"
#include "tests/support/learner_harness.h"

namespace ubsrl::testing {
namespace {

constexpr int kMaxBatch = 64;  // --max-batch-transitions
constexpr int kRows = 10;      // rows of each test batch
constexpr uint64_t kEpoch = 0x5eedf00d;
const char* const kProbe = "probe";

// `status` is the refusal `code` whose message has each of `words`.
void CheckRefusal(const grpc::Status& status, grpc::StatusCode code,
                  const std::vector<std::string>& words) {
  INFO("status " << status.error_code() << ": " << status.error_message());
  CHECK(status.error_code() == code);
  for (const std::string& w : words) {
    INFO("expected words: " << w);
    CHECK(Has(status.error_message(), w));
  }
}

TEST_CASE("learner bad input: refused batches and handshakes end their stream, by reason",
          "[learner][bad_input]") {
  Cli cli;
  const std::string config = cli.Write("tiny.pbtxt", TinyLearnerConfig(10'000'000));
  LearnerProcess learner =
      StartLearner(cli, "learner.log",
                   {"--config", config, "--out", cli.path("run"), "--address", "127.0.0.1:0",
                    "--max-batch-transitions", std::to_string(kMaxBatch)});
  std::unique_ptr<Process> steady = StartActor(cli, learner.address, "steady", 2);
  LearnerClient client(learner.address);

  // The real actor streams before the first bad client connects, and after each: its steps
  // keep rising, on the same stream (connected, same epoch).
  v1::LearnerStatus status = client.StatusWhen(
      [](const v1::LearnerStatus& s) {
        const v1::ActorStatus* a = FindActor(s, "steady");
        return a != nullptr && a->connected() && a->env_steps() > 0;
      },
      seconds(60), "the steady actor streaming");
  const uint64_t steady_epoch = FindActor(status, "steady")->stream_epoch();
  int64_t steady_steps = FindActor(status, "steady")->env_steps();
  const auto check_steady = [&](const std::string& after) {
    INFO("after: " << after);
    INFO("steady actor log:\n" << steady->log());
    REQUIRE(steady->Running());
    const v1::LearnerStatus now = client.StatusWhen(
        [&](const v1::LearnerStatus& s) {
          const v1::ActorStatus* a = FindActor(s, "steady");
          return a != nullptr && a->connected() && a->env_steps() > steady_steps;
        },
        seconds(30), "the steady actor's steps rising");
    CHECK(FindActor(now, "steady")->stream_epoch() == steady_epoch);
    steady_steps = FindActor(now, "steady")->env_steps();
  };

  const std::string build = status.build_version();
  const std::string experiment_id = status.experiment_id();

  // A good stream first: hello, experiment, snapshot, batches 1..3 acked.
  v1::Experiment experiment;
  {
    ActorStream stream(client);
    experiment = stream.Handshake(TestHello(kProbe, kEpoch, build));
    CHECK(experiment.experiment_id() == experiment_id);
    CHECK(experiment.build_version() == build);
    CHECK(experiment.acked_sequence() == 0);
    CHECK(experiment.max_batch_transitions() == kMaxBatch);
    CHECK(experiment.robots() == 3);
    REQUIRE(experiment.transition_width() > 0);
    for (uint64_t seq = 1; seq <= 3; ++seq) {
      REQUIRE(stream.SendBatch(ZeroBatch(experiment, kEpoch, seq, kRows)));
    }
    REQUIRE(stream.WaitAck(3));
    CHECK(stream.Close().ok());
  }
  const int width = experiment.transition_width();
  uint64_t accepted = 3;  // the probe's highest accepted sequence
  int64_t good_rows = 3 * kRows;
  std::map<std::string, int64_t> refused;  // what the learner must count, by reason

  // One bad batch on a stream of its own (after a good hello): the status it ends with.
  const auto send_bad = [&](const std::function<void(v1::TransitionBatch*)>& spoil) {
    ActorStream stream(client);
    const v1::Experiment e = stream.Handshake(TestHello(kProbe, kEpoch, build, accepted + 1));
    CHECK(e.acked_sequence() == accepted);
    v1::TransitionBatch b = ZeroBatch(experiment, kEpoch, accepted + 1, kRows);
    spoil(&b);
    stream.SendBatch(b);  // may fail once the learner has ended the stream
    return stream.Finish();
  };

  {  // Each refusal on its own stream, then the counts.
    CheckRefusal(
        send_bad([&](v1::TransitionBatch* b) {
          b->set_width(width + 1);
          b->mutable_rows()->resize(static_cast<size_t>(kRows) * (width + 1) * 4);
        }),
        grpc::StatusCode::INVALID_ARGUMENT,
        {"shape", "width " + std::to_string(width + 1), std::to_string(width) + " floats"});
    refused["shape"] += kRows;
    check_steady("a wrong width");

    CheckRefusal(send_bad([&](v1::TransitionBatch* b) {
                   b->mutable_rows()->resize(static_cast<size_t>(kRows - 1) * width * 4);
                 }),
                 grpc::StatusCode::INVALID_ARGUMENT, {"shape", "bytes of rows"});
    refused["shape"] += kRows;
    check_steady("count and rows that disagree");

    CheckRefusal(send_bad([&](v1::TransitionBatch* b) {
                   b->set_count(kMaxBatch + 1);
                   b->mutable_rows()->resize(static_cast<size_t>(kMaxBatch + 1) * width * 4);
                 }),
                 grpc::StatusCode::INVALID_ARGUMENT, {"shape", "count 65", "[1, 64]"});
    refused["shape"] += kMaxBatch + 1;
    check_steady("more rows than --max-batch-transitions");

    CheckRefusal(send_bad([&](v1::TransitionBatch* b) {
                   SetValue(b, 3, 5, std::numeric_limits<float>::quiet_NaN());
                 }),
                 grpc::StatusCode::INVALID_ARGUMENT, {"non_finite", "row 3 column 5", "nan"});
    refused["non_finite"] += kRows;
    check_steady("a NaN");

    CheckRefusal(send_bad([&](v1::TransitionBatch* b) {
                   SetValue(b, kRows - 1, width - 1, std::numeric_limits<float>::infinity());
                 }),
                 grpc::StatusCode::INVALID_ARGUMENT,
                 {"non_finite", "row " + std::to_string(kRows - 1), "inf"});
    refused["non_finite"] += kRows;
    check_steady("an infinity");

    CheckRefusal(
        send_bad([&](v1::TransitionBatch* b) { b->set_experiment_id("someone-elses-run"); }),
        grpc::StatusCode::FAILED_PRECONDITION, {"experiment", "someone-elses-run", experiment_id});
    refused["experiment"] += kRows;
    check_steady("a wrong experiment id");

    CheckRefusal(send_bad([&](v1::TransitionBatch* b) { b->set_stream_epoch(kEpoch + 1); }),
                 grpc::StatusCode::FAILED_PRECONDITION, {"epoch"});
    refused["epoch"] += kRows;
    check_steady("a wrong stream epoch");

    CheckRefusal(send_bad([&](v1::TransitionBatch* b) { b->set_sequence(accepted + 2); }),
                 grpc::StatusCode::FAILED_PRECONDITION,
                 {"sequence", "out of order", "holds up to " + std::to_string(accepted)});
    refused["sequence"] += kRows;
    check_steady("a gap in the sequence");

    {  // The same batch twice on one stream: the first is stored, the repeat refused.
      ActorStream stream(client);
      stream.Handshake(TestHello(kProbe, kEpoch, build, accepted + 1));
      const v1::TransitionBatch b = ZeroBatch(experiment, kEpoch, accepted + 1, kRows);
      REQUIRE(stream.SendBatch(b));
      REQUIRE(stream.WaitAck(accepted + 1));
      stream.SendBatch(b);
      CheckRefusal(stream.Finish(), grpc::StatusCode::FAILED_PRECONDITION,
                   {"sequence", "a duplicate"});
      ++accepted;
      good_rows += kRows;
      refused["sequence"] += kRows;
    }
    check_steady("a repeat on one stream");

    // Bigger than the learner's largest message (a full batch plus 1 MiB): gRPC refuses it
    // before the learner reads it, so it is neither received nor refused by reason.
    CheckRefusal(
        send_bad([&](v1::TransitionBatch* b) {
          b->mutable_rows()->resize(static_cast<size_t>(kMaxBatch) * width * 4 + (2 << 20));
        }),
        grpc::StatusCode::RESOURCE_EXHAUSTED, {"larger than max"});
    check_steady("an oversized message");

    {  // A stream that does not begin with a hello.
      ActorStream stream(client);
      stream.SendBatch(ZeroBatch(experiment, kEpoch, accepted + 1, kRows));
      CheckRefusal(stream.Finish(), grpc::StatusCode::INVALID_ARGUMENT,
                   {"handshake", "first message", "hello"});
    }
    {  // Another build.
      ActorStream stream(client);
      v1::ActorMessage m;
      *m.mutable_hello() = TestHello("other-build", 7, "ubsrl 0.0.1 (another build)");
      stream.Send(m);
      CheckRefusal(stream.Finish(), grpc::StatusCode::FAILED_PRECONDITION,
                   {"handshake", "ubsrl 0.0.1 (another build)", build, "same build"});
    }
    {  // A hello that breaks its own rules.
      ActorStream stream(client);
      v1::ActorMessage m;
      *m.mutable_hello() = TestHello("no spaces allowed", 7, build);
      stream.Send(m);
      CheckRefusal(stream.Finish(), grpc::StatusCode::INVALID_ARGUMENT,
                   {"handshake", "actor_id", "[A-Za-z0-9._-]"});
    }
    check_steady("bad handshakes");

    {  // A reconnect of the same epoch that resends: the learner says what it holds, drops
       // the batches it has as duplicates (counted) and takes the next.
      ActorStream stream(client);
      const v1::Experiment e = stream.Handshake(TestHello(kProbe, kEpoch, build, accepted - 1));
      CHECK(e.acked_sequence() == accepted);
      for (uint64_t seq = accepted - 1; seq <= accepted + 1; ++seq) {
        REQUIRE(stream.SendBatch(ZeroBatch(experiment, kEpoch, seq, kRows)));
      }
      REQUIRE(stream.WaitAck(accepted + 1));
      CHECK(stream.Close().ok());
      ++accepted;
      good_rows += kRows;
    }
    const int64_t duplicates = 2 * kRows;
    check_steady("a resend");

    // The counts, exactly: by reason, duplicates, and the probe's stored rows. The probe's
    // last stream has ended on this side; the learner marks it gone in the reactor's OnDone,
    // which may run a moment later.
    status = client.StatusWhen(
        [](const v1::LearnerStatus& s) {
          const v1::ActorStatus* p = FindActor(s, kProbe);
          return p != nullptr && !p->connected();
        },
        seconds(10), "the probe's last stream marked gone");
    INFO(status.ingest().DebugString());
    const std::map<std::string, int64_t> counted(status.ingest().refused_transitions().begin(),
                                                 status.ingest().refused_transitions().end());
    CHECK(counted == refused);
    CHECK(status.ingest().duplicate_transitions() == duplicates);
    const v1::ActorStatus* probe = FindActor(status, kProbe);
    REQUIRE(probe != nullptr);
    CHECK_FALSE(probe->connected());
    CHECK(probe->env_steps() == good_rows);
    CHECK(probe->resent_transitions() == duplicates);
    CHECK(probe->stream_epoch() == kEpoch);
    CHECK(FindActor(status, "other-build") == nullptr);

    // The steady actor stops (and says so with 0); once the queue is drained, the store
    // holds exactly what the actors had accepted: nothing of a refused batch.
    steady->Stop();
    CHECK(steady->Wait(seconds(30)) == 0);
    status = client.StatusWhen(
        [](const v1::LearnerStatus& s) {
          int64_t accepted_rows = 0;
          for (const v1::ActorStatus& a : s.actors()) accepted_rows += a.env_steps();
          return s.ingest().queued_batches() == 0 && !FindActor(s, "steady")->connected() &&
                 s.ingest().transitions_stored() == accepted_rows;
        },
        seconds(60), "the queue drained: stored == what the actors had accepted");
    CheckIngestIdentity(status);
    CHECK(status.ingest().discarded_transitions() == 0);
    CHECK(FindActor(status, kProbe)->env_steps() == good_rows);
  }

  learner.process->Stop();
  INFO("learner log:\n" << learner.process->log());
  CHECK(learner.process->Wait(seconds(60)) == 0);
  CHECK(steady->Wait(seconds(30)) == 0);
}

TEST_CASE("a lockstep learner takes one actor of one env and says so in the experiment",
          "[learner][bad_input]") {
  Cli cli;
  const std::string config = cli.Write("tiny.pbtxt", TinyLearnerConfig(10'000'000));
  LearnerProcess learner = StartLearner(
      cli, "learner.log",
      {"--config", config, "--out", cli.path("run"), "--address", "127.0.0.1:0", "--lockstep"});
  LearnerClient client(learner.address);
  const std::string build = client
                                .StatusWhen([](const v1::LearnerStatus&) { return true; },
                                            seconds(30), "the learner answering")
                                .build_version();
  {  // More than one env: refused before it is registered.
    ActorStream stream(client);
    v1::ActorMessage m;
    *m.mutable_hello() = TestHello("wide", 7, build);
    m.mutable_hello()->set_envs(2);
    stream.Send(m);
    CheckRefusal(stream.Finish(), grpc::StatusCode::FAILED_PRECONDITION,
                 {"handshake", "lockstep", "2 envs", "--envs 1"});
  }
  ActorStream first(client);
  const v1::Experiment e = first.Handshake(TestHello("first", 8, build));
  CHECK(e.lockstep());
  CHECK(e.actor_index() == 0);
  {  // A second actor while the first is attached.
    ActorStream stream(client);
    v1::ActorMessage m;
    *m.mutable_hello() = TestHello("second", 9, build);
    stream.Send(m);
    CheckRefusal(stream.Finish(), grpc::StatusCode::FAILED_PRECONDITION,
                 {"handshake", "lockstep with one actor", "'second'"});
  }
  {  // The first actor's reconnect is its own stream again.
    ActorStream again(client);
    CHECK(again.Handshake(TestHello("first", 8, build)).actor_index() == 0);
  }
  const v1::LearnerStatus status =
      client.StatusWhen([](const v1::LearnerStatus& s) { return s.actors_size() == 1; },
                        seconds(30), "one actor registered");
  CHECK(status.actors(0).actor_id() == "first");
}

}  // namespace
}  // namespace ubsrl::testing
