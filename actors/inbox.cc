#include "actors/inbox.h"

#include <algorithm>

namespace ubsrl::actor {

void Inbox::Put(v1::LearnerMessage* m) {
  MutexLock lock(&mu_);
  switch (m->kind_case()) {
    case v1::LearnerMessage::kPolicySnapshot:
      snapshot_.swap(*m->mutable_policy_snapshot());
      has_snapshot_ = true;
      break;
    case v1::LearnerMessage::kAck:
      if (m->ack().stream_epoch() == stream_epoch_) {
        acked_ = std::max(acked_, m->ack().sequence());
      }
      break;
    case v1::LearnerMessage::kShutdown:
      shutdown_ = true;
      shutdown_reason_ = m->shutdown().reason();
      break;
    default:  // a repeated Experiment or an unknown kind: nothing to act on
      break;
  }
  ++generation_;
}

void Inbox::MarkEnded() {
  MutexLock lock(&mu_);
  ended_ = true;
  ++generation_;
}

bool Inbox::TakeSnapshot(std::string* bytes) {
  MutexLock lock(&mu_);
  if (!has_snapshot_) return false;
  bytes->swap(snapshot_);
  has_snapshot_ = false;
  return true;
}

uint64_t Inbox::acked() const {
  MutexLock lock(&mu_);
  return acked_;
}

bool Inbox::shutdown(std::string* reason) const {
  MutexLock lock(&mu_);
  if (shutdown_ && reason != nullptr) *reason = shutdown_reason_;
  return shutdown_;
}

bool Inbox::ended() const {
  MutexLock lock(&mu_);
  return ended_;
}

uint64_t Inbox::generation() const {
  MutexLock lock(&mu_);
  return generation_;
}

uint64_t Inbox::Wait(uint64_t seen, absl::Duration timeout) const {
  MutexLock lock(&mu_);
  auto changed = [this, seen]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return generation_ != seen; };
  mu_.AwaitWithTimeout(changed, absl::ToChronoNanoseconds(timeout));
  return generation_;
}

bool Inbox::WaitEnded(absl::Duration timeout) const {
  MutexLock lock(&mu_);
  mu_.AwaitWithTimeout([this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return ended_; },
                       absl::ToChronoNanoseconds(timeout));
  return ended_;
}

}  // namespace ubsrl::actor
