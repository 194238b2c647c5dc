// The learner's end-to-end tests' harness: a real `ubsrl-learner` and `ubsrl-actor` processes
// on loopback (started through cli_harness.h Process, so every one is stopped by its pid),
// a tiny formation_circle config, and the test's own side of the wire API
// (proto/ubsrl/v1/learner_service.proto) through the generated stub: GetStatus, and
// ActorStream, a hand-driven Connect stream for sending exactly the batches a test wants.
// Header-only; uses Catch2 assertions, so call it from inside a test case. Not thread-safe.
#ifndef UBSRL_TESTS_SUPPORT_LEARNER_HARNESS_H_
#define UBSRL_TESTS_SUPPORT_LEARNER_HARNESS_H_

#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tests/support/cli_harness.h"
#include "ubsrl/v1/learner_service.grpc.pb.h"
#include "ubsrl/v1/learner_service.pb.h"

namespace ubsrl::testing {

using std::chrono::milliseconds;
using std::chrono::seconds;

// UBSRL on formation_circle (3 robots) with 32-wide networks, batch 64 and stores of 20,000:
// about 4,000 env steps/s with two 4-env actors on a quiet core. `fields` are appended at top
// level (e.g. "checkpoint_every: 5000").
inline std::string TinyLearnerConfig(int64_t steps, const std::string& fields = "") {
  std::string config = "scenario: \"formation_circle\"\nsteps: " + std::to_string(steps) + "\n";
  config += R"(start_steps: 2000
update_after: 2000
eval_every: 10000
eval_episodes: 1
algorithm {
  algo: "ubsrl"
  batch_size: 64
  cost_limit: 1e9
  actor { hidden: 32 }
  critic { hidden: 32 }
  lyapunov { hidden: 32 }
  safe_replay { capacity: 20000 }
  unsafe_replay { capacity: 20000 }
}
)";
  return config + fields + "\n";
}

// A learner process and where it listens.
struct LearnerProcess {
  std::unique_ptr<Process> process;
  int port = 0;
  std::string address;  // 127.0.0.1:PORT
};

// Starts ubsrl-learner with `flags` plus --port-file (cli.path(log + ".port"), replaced), and
// waits (bounded) for the port it writes there. `flags` name --address; 127.0.0.1:0 picks a
// free port.
inline LearnerProcess StartLearner(const Cli& cli, const std::string& log,
                                   std::vector<std::string> flags) {
  const std::string port_file = cli.path(log + ".port");
  std::filesystem::remove(port_file);
  flags.insert(flags.end(), {"--port-file", port_file});
  LearnerProcess l;
  l.process = cli.Start("ubsrl-learner", flags, log);
  const bool listening = Eventually(
      [&] {
        const std::string text = ReadText(port_file);
        if (text.empty() || text.back() != '\n') return !l.process->Running();
        l.port = std::stoi(text);
        return true;
      },
      seconds(60));
  INFO(l.process->log());
  REQUIRE(listening);
  REQUIRE(l.port > 0);
  l.address = "127.0.0.1:" + std::to_string(l.port);
  return l;
}

// Starts ubsrl-actor --learner ADDRESS --id ID --envs ENVS (plus `flags`), logging to
// cli.path(id + N + ".log").
inline std::unique_ptr<Process> StartActor(const Cli& cli, const std::string& address,
                                           const std::string& id, int envs = 4,
                                           const std::vector<std::string>& flags = {}) {
  static int serial = 0;
  std::vector<std::string> args = {"--learner", address, "--id", id};
  args.insert(args.end(), {"--envs", std::to_string(envs)});
  args.insert(args.end(), flags.begin(), flags.end());
  return cli.Start("ubsrl-actor", args, id + "-" + std::to_string(serial++) + ".log");
}

// The actor `id` in `status`, or null.
inline const v1::ActorStatus* FindActor(const v1::LearnerStatus& status, const std::string& id) {
  for (const v1::ActorStatus& a : status.actors()) {
    if (a.actor_id() == id) return &a;
  }
  return nullptr;
}

// The transitions refused for `reason` (0: none), and for every reason.
inline int64_t Refused(const v1::LearnerStatus& status, const std::string& reason) {
  const auto& m = status.ingest().refused_transitions();
  const auto it = m.find(reason);
  return it == m.end() ? 0 : it->second;
}

inline int64_t RefusedTotal(const v1::LearnerStatus& status) {
  int64_t n = 0;
  for (const auto& [reason, count] : status.ingest().refused_transitions()) n += count;
  return n;
}

// The delivery contract's identity: every transition received is stored, a duplicate,
// refused or discarded at the stop.
inline void CheckIngestIdentity(const v1::LearnerStatus& status) {
  const v1::IngestStatus& i = status.ingest();
  INFO(i.DebugString());
  CHECK(i.transitions_received() == i.transitions_stored() + i.duplicate_transitions() +
                                        RefusedTotal(status) + i.discarded_transitions());
}

// The learner's stub over its own channel.
class LearnerClient {
 public:
  explicit LearnerClient(const std::string& address)
      : LearnerClient(address, grpc::InsecureChannelCredentials()) {}
  // With these credentials (TLS or not), "authorization: <authorization>" on every call when
  // not empty, and a TLS name override when `server_name` is not empty.
  LearnerClient(const std::string& address, std::shared_ptr<grpc::ChannelCredentials> credentials,
                std::string authorization = "", const std::string& server_name = "")
      : authorization_(std::move(authorization)) {
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(64 << 20);  // snapshots
    if (!server_name.empty()) args.SetSslTargetNameOverride(server_name);
    channel_ = grpc::CreateCustomChannel(address, std::move(credentials), args);
    stub_ = v1::Learner::NewStub(channel_);
  }

  v1::Learner::Stub& stub() { return *stub_; }
  // Adds this client's authorization to a context of its own (streams).
  void Authorize(grpc::ClientContext* context) const {
    if (!authorization_.empty()) context->AddMetadata("authorization", authorization_);
  }

  // GetStatus, or nullopt when the learner does not answer within `timeout` (the status the
  // call ended with is last_error() then).
  std::optional<v1::LearnerStatus> Status(milliseconds timeout = seconds(5)) {
    grpc::ClientContext context;
    Authorize(&context);
    context.set_deadline(std::chrono::system_clock::now() + timeout);
    v1::LearnerStatus status;
    last_error_ = stub_->GetStatus(&context, v1::GetStatusRequest(), &status);
    if (!last_error_.ok()) return std::nullopt;
    return status;
  }
  const grpc::Status& last_error() const { return last_error_; }

  // GetStatus, REQUIRE'd to answer.
  v1::LearnerStatus RequireStatus() {
    std::optional<v1::LearnerStatus> s = Status();
    REQUIRE(s.has_value());
    return *s;
  }

  // Polls GetStatus until `condition` holds of it (bounded by `timeout`); returns the status
  // it held of, REQUIRE'd.
  v1::LearnerStatus StatusWhen(const std::function<bool(const v1::LearnerStatus&)>& condition,
                               milliseconds timeout, const std::string& what) {
    std::optional<v1::LearnerStatus> last;
    const bool held = Eventually(
        [&] {
          if (std::optional<v1::LearnerStatus> s = Status()) {
            last = std::move(s);
            return condition(*last);
          }
          return false;
        },
        timeout, milliseconds(100));
    INFO("waiting for: " << what);
    INFO("last status: " << (last ? last->ShortDebugString() : "none"));
    REQUIRE(held);
    return *last;
  }

 private:
  std::string authorization_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Learner::Stub> stub_;
  grpc::Status last_error_;
};

// One Connect stream driven by the test, as an actor would (or would not) drive it. Every
// blocking call is bounded by the stream's deadline.
class ActorStream {
 public:
  explicit ActorStream(LearnerClient& client, seconds deadline = seconds(60)) {
    client.Authorize(&context_);
    context_.set_deadline(std::chrono::system_clock::now() + deadline);
    stream_ = client.stub().Connect(&context_);
  }
  ~ActorStream() {
    if (!finished_) {
      context_.TryCancel();
      Finish();
    }
  }
  ActorStream(const ActorStream&) = delete;
  ActorStream& operator=(const ActorStream&) = delete;

  bool Send(const v1::ActorMessage& message) { return stream_->Write(message); }
  bool SendBatch(const v1::TransitionBatch& batch) {
    v1::ActorMessage m;
    *m.mutable_batch() = batch;
    return Send(m);
  }

  // Sends `hello` and reads up to the Experiment and the first snapshot after it; REQUIREs
  // both.
  v1::Experiment Handshake(const v1::Hello& hello) {
    v1::ActorMessage m;
    *m.mutable_hello() = hello;
    REQUIRE(Send(m));
    v1::LearnerMessage in;
    REQUIRE(stream_->Read(&in));
    REQUIRE(in.has_experiment());
    v1::Experiment experiment = in.experiment();
    bool snapshot = false;
    while (!snapshot && stream_->Read(&in)) {
      snapshot = in.kind_case() == v1::LearnerMessage::kPolicySnapshot;
      Note(in);
    }
    REQUIRE(snapshot);
    return experiment;
  }

  // Reads until an ack of `sequence` or more; false when the stream ended first.
  bool WaitAck(uint64_t sequence) {
    v1::LearnerMessage in;
    while (acked_ < sequence) {
      if (!stream_->Read(&in)) return false;
      Note(in);
    }
    return true;
  }

  // Reads what is left and returns the status the stream ended with (each call after the
  // first returns the same).
  grpc::Status Finish() {
    if (!finished_) {
      v1::LearnerMessage in;
      while (stream_->Read(&in)) Note(in);
      status_ = stream_->Finish();
      finished_ = true;
    }
    return status_;
  }

  // Ends the stream as an actor that stops does: half-close, then the learner's status.
  grpc::Status Close() {
    if (!finished_) stream_->WritesDone();
    return Finish();
  }

  // Ends the stream as a failing network would: cancelled, no half-close.
  void Drop() {
    context_.TryCancel();
    Finish();
  }

  uint64_t acked() const { return acked_; }

 private:
  void Note(const v1::LearnerMessage& in) {
    if (in.has_ack()) acked_ = std::max(acked_, in.ack().sequence());
  }

  grpc::ClientContext context_;
  std::unique_ptr<grpc::ClientReaderWriter<v1::ActorMessage, v1::LearnerMessage>> stream_;
  uint64_t acked_ = 0;
  bool finished_ = false;
  grpc::Status status_;
};

// A Hello of the test's own "actor": `build` must be the learner's (LearnerStatus.build_version)
// for the learner to accept it.
inline v1::Hello TestHello(const std::string& id, uint64_t epoch, const std::string& build,
                           uint64_t next_sequence = 1) {
  v1::Hello h;
  h.set_actor_id(id);
  h.set_host("test");
  h.set_envs(1);
  h.set_build_version(build);
  h.set_stream_epoch(epoch);
  h.set_next_sequence(next_sequence);
  return h;
}

// `count` transitions of zeros (valid in every column: actions, costs, triggers, done and
// tiers all 0) for `experiment`, as batch `sequence` of `epoch`.
inline v1::TransitionBatch ZeroBatch(const v1::Experiment& experiment, uint64_t epoch,
                                     uint64_t sequence, int count) {
  v1::TransitionBatch b;
  b.set_experiment_id(experiment.experiment_id());
  b.set_stream_epoch(epoch);
  b.set_sequence(sequence);
  b.set_width(experiment.transition_width());
  b.set_count(count);
  b.mutable_rows()->assign(static_cast<size_t>(count) * experiment.transition_width() * 4, '\0');
  return b;
}

// Writes float `value` at (row, column) of `batch`'s rows.
inline void SetValue(v1::TransitionBatch* batch, int row, int column, float value) {
  const size_t at = (static_cast<size_t>(row) * batch->width() + column) * sizeof(float);
  std::memcpy(batch->mutable_rows()->data() + at, &value, sizeof(float));
}

}  // namespace ubsrl::testing

#endif  // UBSRL_TESTS_SUPPORT_LEARNER_HARNESS_H_
