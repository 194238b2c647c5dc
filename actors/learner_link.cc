#include "actors/learner_link.h"

#include <utility>

#include "absl/strings/str_format.h"
#include "common/check.h"
#include "common/net/token.h"
#include "common/stop_signal.h"

namespace ubsrl::actor {
namespace {

absl::Status FromGrpc(const grpc::Status& s) {
  return absl::Status(static_cast<absl::StatusCode>(s.error_code()), s.error_message());
}

}  // namespace

LearnerLink::LearnerLink(std::shared_ptr<grpc::Channel> channel, const LearnerLinkOptions& options)
    : stub_(v1::Learner::NewStub(std::move(channel))), options_(options) {
  watchdog_ = std::thread(&LearnerLink::WatchLoop, this);
}

LearnerLink::~LearnerLink() {
  if (is_open()) Close().IgnoreError();
  stopping_.Notify();
  watchdog_.join();
}

absl::StatusOr<v1::Experiment> LearnerLink::Open(const v1::Hello& hello) {
  UBSRL_CHECK(!is_open(), "a stream is already open");
  context_ = std::make_unique<grpc::ClientContext>();
  if (!options_.authorization.empty()) {
    context_->AddMetadata(net::kAuthorizationKey, options_.authorization);
  }
  inbox_ = std::make_unique<Inbox>(hello.stream_epoch());
  stream_ = stub_->Connect(context_.get());
  {
    MutexLock lock(&mu_);
    cancellable_ = context_.get();
    handshake_deadline_ = std::chrono::steady_clock::now() + options_.handshake_timeout;
    handshake_timed_out_ = false;
  }
  v1::ActorMessage out;
  *out.mutable_hello() = hello;
  v1::LearnerMessage first;
  const bool answered = stream_->Write(out) && stream_->Read(&first);
  bool timed_out;
  {
    MutexLock lock(&mu_);
    handshake_deadline_.reset();
    timed_out = handshake_timed_out_;
  }
  absl::Status error;
  if (!answered) {
    error = Finish();
    if (timed_out) {
      error = absl::DeadlineExceededError(
          absl::StrFormat("no Experiment from the learner within %d ms of the Hello",
                          options_.handshake_timeout.count()));
    } else if (error.ok()) {
      error = absl::UnavailableError("the learner closed the stream before its Experiment");
    }
  } else if (!first.has_experiment()) {
    Cancel();
    Finish().IgnoreError();
    error = absl::InternalError(absl::StrFormat(
        "the learner's first message was not an Experiment (kind %d)", first.kind_case()));
  }
  if (!error.ok()) {
    {
      MutexLock lock(&mu_);
      cancellable_ = nullptr;
    }
    stream_.reset();
    context_.reset();
    return error;
  }
  reader_ = std::thread(&LearnerLink::ReadLoop, this);
  return std::move(*first.mutable_experiment());
}

Inbox& LearnerLink::inbox() {
  UBSRL_CHECK(inbox_ != nullptr, "no stream was opened");
  return *inbox_;
}

bool LearnerLink::Write(const v1::ActorMessage& message) {
  UBSRL_CHECK(is_open(), "no open stream");
  return stream_->Write(message);
}

void LearnerLink::WritesDone() {
  UBSRL_CHECK(is_open(), "no open stream");
  stream_->WritesDone();
}

absl::Status LearnerLink::Close() {
  UBSRL_CHECK(is_open(), "no open stream");
  if (!inbox_->ended()) Cancel();
  reader_.join();
  const absl::Status status = Finish();
  {
    MutexLock lock(&mu_);
    cancellable_ = nullptr;
  }
  stream_.reset();
  context_.reset();
  return status;
}

void LearnerLink::Cancel() {
  MutexLock lock(&mu_);
  if (cancellable_ != nullptr) cancellable_->TryCancel();
}

void LearnerLink::ReadLoop() {
  v1::LearnerMessage message;
  while (stream_->Read(&message)) inbox_->Put(&message);
  inbox_->MarkEnded();
}

absl::Status LearnerLink::Finish() {
  // Finish() wants every incoming message read; after a failure Read returns false at once.
  v1::LearnerMessage unread;
  if (!inbox_->ended()) {
    while (stream_->Read(&unread)) {
    }
  }
  return FromGrpc(stream_->Finish());
}

void LearnerLink::WatchLoop() {
  std::optional<std::chrono::steady_clock::time_point> stop_seen;
  while (!stopping_.WaitForNotificationWithTimeout(absl::Milliseconds(50))) {
    const auto now = std::chrono::steady_clock::now();
    if (!stop_seen && StopRequested()) stop_seen = now;
    MutexLock lock(&mu_);
    bool cancel = stop_seen && now - *stop_seen >= options_.stop_grace;
    if (handshake_deadline_ && now >= *handshake_deadline_) {
      handshake_deadline_.reset();
      handshake_timed_out_ = true;
      cancel = true;
    }
    if (cancel && cancellable_ != nullptr) cancellable_->TryCancel();
  }
}

bool IsRetryable(const absl::Status& status) {
  switch (status.code()) {
    case absl::StatusCode::kOk:
    case absl::StatusCode::kUnavailable:
    case absl::StatusCode::kCancelled:
    case absl::StatusCode::kDeadlineExceeded:
    case absl::StatusCode::kAborted:
    case absl::StatusCode::kInternal:
    case absl::StatusCode::kUnknown:
    case absl::StatusCode::kResourceExhausted:
      return true;
    default:
      return false;
  }
}

}  // namespace ubsrl::actor
