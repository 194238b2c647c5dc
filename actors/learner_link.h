// One Connect stream to the learner (gRPC sync client API): the stepping thread opens it,
// writes (Hello, then batches) and closes it; one reader thread per stream reads
// LearnerMessages into an Inbox until the stream ends. Write() blocks while HTTP/2 flow
// control holds it, which is how a learner that stops reading slows this actor (docs/design.md §3).
//
// A watchdog thread bounds the two waits the stepping thread cannot bound itself: a handshake
// that gets no Experiment within `handshake_timeout`, and a stop request
// (common/stop_signal.h) not followed by Close() within `stop_grace` (say a Write blocked by
// flow control). Either cancels the stream, which ends every blocked call.
//
// Thread-safety: Open, Write, WritesDone, Close and inbox() from the owner (stepping) thread;
// Cancel from any thread.
#ifndef UBSRL_ACTORS_LEARNER_LINK_H_
#define UBSRL_ACTORS_LEARNER_LINK_H_

#include <grpcpp/channel.h>
#include <grpcpp/client_context.h>
#include <grpcpp/support/sync_stream.h>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/notification.h"
#include "actors/inbox.h"
#include "common/concurrency/mutex.h"
#include "ubsrl/v1/learner_service.grpc.pb.h"
#include "ubsrl/v1/learner_service.pb.h"

namespace ubsrl::actor {

struct LearnerLinkOptions {
  std::chrono::milliseconds handshake_timeout{10000};
  std::chrono::milliseconds stop_grace{2500};
  // The "authorization" metadata value sent with every Connect ("Bearer <token>",
  // common/net/token.h); empty: none.
  std::string authorization;
};

class LearnerLink {
 public:
  LearnerLink(std::shared_ptr<grpc::Channel> channel, const LearnerLinkOptions& options);
  ~LearnerLink();  // cancels and closes an open stream, stops the watchdog
  LearnerLink(const LearnerLink&) = delete;
  LearnerLink& operator=(const LearnerLink&) = delete;

  // Opens a stream (none open, CHECKed): writes `hello`, reads the learner's first message,
  // which must be the Experiment, then starts the reader. Errors: the status the learner or
  // gRPC ended the stream with (UNAVAILABLE: no learner there; the learner's refusal of the
  // Hello), DeadlineExceeded after handshake_timeout, Internal when the first message was
  // not an Experiment. On error no stream is open.
  absl::StatusOr<v1::Experiment> Open(const v1::Hello& hello);
  bool is_open() const { return stream_ != nullptr; }

  // The open stream's inbox (is_open(), CHECKed).
  Inbox& inbox();
  // false: the stream is broken; Close() tells why.
  bool Write(const v1::ActorMessage& message);
  // No more writes on this stream (the learner sees the half-close).
  void WritesDone();
  // Ends the stream: cancels it unless the reader already saw the end, joins the reader and
  // returns the stream's final status (OK when the learner closed it cleanly).
  absl::Status Close();
  // Cancels the open stream, if any (any thread): blocked Write/Read calls return.
  void Cancel() ABSL_LOCKS_EXCLUDED(mu_);

 private:
  void ReadLoop();
  void WatchLoop() ABSL_LOCKS_EXCLUDED(mu_);
  absl::Status Finish();

  std::unique_ptr<v1::Learner::Stub> stub_;
  LearnerLinkOptions options_;
  std::unique_ptr<Inbox> inbox_;
  std::unique_ptr<grpc::ClientContext> context_;
  std::unique_ptr<grpc::ClientReaderWriter<v1::ActorMessage, v1::LearnerMessage>> stream_;
  std::thread reader_;

  Mutex mu_;
  grpc::ClientContext* cancellable_ ABSL_GUARDED_BY(mu_) = nullptr;  // the open stream's
  // When set: the watchdog cancels the stream at this time (the handshake's deadline).
  std::optional<std::chrono::steady_clock::time_point> handshake_deadline_ ABSL_GUARDED_BY(mu_);
  bool handshake_timed_out_ ABSL_GUARDED_BY(mu_) = false;
  absl::Notification stopping_;
  std::thread watchdog_;
};

// Whether a stream that ended with `status` is worth reconnecting for: network faults and a
// learner going away (UNAVAILABLE, CANCELLED, DEADLINE_EXCEEDED, ABORTED, INTERNAL, UNKNOWN,
// RESOURCE_EXHAUSTED, OK). Not: a refusal (INVALID_ARGUMENT, FAILED_PRECONDITION), a wrong
// server (UNIMPLEMENTED), or any other code, which a retry would only repeat.
bool IsRetryable(const absl::Status& status);

}  // namespace ubsrl::actor

#endif  // UBSRL_ACTORS_LEARNER_LINK_H_
