// The actors a learner has heard from, one record per actor id, kept across the actor's
// reconnects and restarts, and the sequence rule of the delivery contract (docs/design.md):
//   - a (actor id, stream epoch) pair names one sequence space: batches 1, 2, 3, ...;
//   - the learner accepts batch last + 1, drops (and counts) batches <= last as resends, and
//     refuses a gap (batch > last + 1);
//   - on one stream, sequence numbers strictly rise: a repeat is refused as a duplicate.
// Attach/Detach and Status take the registry's mutex (once per connection, or per status
// call); the per-batch path (SequenceCheck, counters) touches only the record's atomics.
#ifndef UBSRL_SERVER_LEARNER_ACTOR_REGISTRY_H_
#define UBSRL_SERVER_LEARNER_ACTOR_REGISTRY_H_

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "common/concurrency/mutex.h"
#include "ubsrl/v1/learner_service.pb.h"

namespace ubsrl::learner {

// One actor. The atomics are written by the stream serving it (and the learner thread for
// `stored`), read by status; relaxed ordering: they are counters.
struct ActorRecord {
  ActorRecord(std::string actor_id, int actor_index)
      : id(std::move(actor_id)), index(actor_index) {}

  const std::string id;
  const int index;
  std::atomic<uint64_t> epoch{0};
  std::atomic<uint64_t> last_sequence{0};   // highest accepted in `epoch`
  std::atomic<int64_t> env_steps{0};        // transitions accepted from this actor
  std::atomic<int64_t> resent{0};           // transitions dropped as resends
  std::atomic<uint64_t> policy_version{0};  // newest version its batches reported
  std::atomic<uint64_t> stream_serial{0};   // the live stream's serial; 0: none
  std::atomic<int64_t> dropped_batches{0};  // skipped by the actor (its buffer overflowed)
};

enum class SequenceVerdict { kAccept, kDuplicate, kRefuse };

// The rule above for batch `sequence` on a stream whose previous batch was `previous_on_stream`
// (0: none yet), given the actor's `last_accepted`. On kRefuse, `*why` says why.
SequenceVerdict CheckSequence(uint64_t sequence, uint64_t previous_on_stream,
                              uint64_t last_accepted, std::string* why);

class ActorRegistry {
 public:
  struct Attached {
    std::shared_ptr<ActorRecord> record;
    uint64_t acked_sequence = 0;  // what the learner already holds of this epoch
    uint64_t stream_serial = 0;   // identifies this stream to Detach and to superseding
  };

  // A stream of `hello` (validated) begins. An epoch the record does not hold starts the
  // sequence space at hello.next_sequence (a new actor process, or this learner restarted);
  // the same epoch continues it (a reconnect) and acked_sequence says what is held. The newest
  // stream of an actor wins: an older one still open is superseded (Superseded() turns true for
  // it). With max_actors > 0, a new actor id beyond that many is not attached (record null).
  Attached Attach(const v1::Hello& hello, int max_actors = 0);
  // The stream ended.
  void Detach(const ActorRecord& record, uint64_t stream_serial);
  // Whether a newer stream of the same actor has attached since.
  static bool Superseded(const ActorRecord& record, uint64_t stream_serial) {
    return record.stream_serial.load(std::memory_order_acquire) != stream_serial;
  }

  // Every actor seen, with `learner_version` to compute version lag and rates from the
  // previous call's counts.
  std::vector<v1::ActorStatus> Status(uint64_t learner_version, double now_seconds);
  int size() const;

 private:
  struct Entry {
    std::shared_ptr<ActorRecord> record;
    std::string host;
    int envs = 0;
    bool connected = false;
    double connected_since = 0;
    int64_t rate_steps = 0;  // env_steps at the last Status()
    double rate_time = 0;
    double steps_per_second = 0;
  };

  mutable Mutex mu_;
  std::map<std::string, Entry> actors_ ABSL_GUARDED_BY(mu_);
  uint64_t next_serial_ ABSL_GUARDED_BY(mu_) = 1;
};

// Seconds since the Unix epoch, as a double.
double UnixSeconds();

}  // namespace ubsrl::learner

#endif  // UBSRL_SERVER_LEARNER_ACTOR_REGISTRY_H_
