// What the learner sent on one Connect stream, as the stepping thread needs it: the newest
// policy snapshot not yet taken (older ones are skipped, docs/design.md §2), the highest
// cumulative ack, whether a Shutdown came, and whether the stream has ended. The reader
// thread puts, the stepping thread takes. Thread-safe (one mutex); Put swaps the snapshot
// bytes instead of copying them.
#ifndef UBSRL_ACTORS_INBOX_H_
#define UBSRL_ACTORS_INBOX_H_

#include <cstdint>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/time/time.h"
#include "common/concurrency/mutex.h"
#include "ubsrl/v1/learner_service.pb.h"

namespace ubsrl::actor {

class Inbox {
 public:
  // Acks of other stream epochs than `stream_epoch` are ignored.
  explicit Inbox(uint64_t stream_epoch) : stream_epoch_(stream_epoch) {}

  // Reader thread: one message (its snapshot bytes are moved out), then MarkEnded() once.
  void Put(v1::LearnerMessage* message) ABSL_LOCKS_EXCLUDED(mu_);
  void MarkEnded() ABSL_LOCKS_EXCLUDED(mu_);

  // The newest snapshot since the last call, swapped into `*bytes`; false: none new.
  bool TakeSnapshot(std::string* bytes) ABSL_LOCKS_EXCLUDED(mu_);
  uint64_t acked() const ABSL_LOCKS_EXCLUDED(mu_);
  // Whether a Shutdown came, with its reason.
  bool shutdown(std::string* reason) const ABSL_LOCKS_EXCLUDED(mu_);
  bool ended() const ABSL_LOCKS_EXCLUDED(mu_);

  // Counts every Put and the end; Wait blocks until it passes `seen` or `timeout` elapsed,
  // and returns it.
  uint64_t generation() const ABSL_LOCKS_EXCLUDED(mu_);
  uint64_t Wait(uint64_t seen, absl::Duration timeout) const ABSL_LOCKS_EXCLUDED(mu_);
  // Blocks until the stream ended or `timeout` elapsed; returns ended().
  bool WaitEnded(absl::Duration timeout) const ABSL_LOCKS_EXCLUDED(mu_);

 private:
  const uint64_t stream_epoch_;
  mutable Mutex mu_;
  std::string snapshot_ ABSL_GUARDED_BY(mu_);
  bool has_snapshot_ ABSL_GUARDED_BY(mu_) = false;
  uint64_t acked_ ABSL_GUARDED_BY(mu_) = 0;
  bool shutdown_ ABSL_GUARDED_BY(mu_) = false;
  std::string shutdown_reason_ ABSL_GUARDED_BY(mu_);
  bool ended_ ABSL_GUARDED_BY(mu_) = false;
  uint64_t generation_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace ubsrl::actor

#endif  // UBSRL_ACTORS_INBOX_H_
