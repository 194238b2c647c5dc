// A synthetic actor for the ingest benchmark: the real actor's stream (actors/learner_link.h:
// Hello, the Experiment, then batches written as fast as HTTP/2 flow control lets Write()
// return, acks read by its reader thread) without environments: every batch holds the same
// `batch` rows, built once with valid values in the experiment's layout
// (common/algo/transition.h, as batch_validation.h checks them), numbered 1, 2, 3, ... At
// most `max_unacked` batches are sent and not acked, as the actor's --max-unacked-batches.
// An episode end rides along every `episode_steps` rows (formation_circle's timeout),
// so the learner's episode bookkeeping is paid at a training run's rate.
#ifndef UBSRL_SERVER_LEARNER_BENCH_SYNTHETIC_ACTOR_H_
#define UBSRL_SERVER_LEARNER_BENCH_SYNTHETIC_ACTOR_H_

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "ubsrl/v1/learner_service.pb.h"

namespace ubsrl::learner::bench {

struct SyntheticActorOptions {
  std::string address;
  std::string id;
  int batch = 256;  // rows per batch
  int max_unacked = 64;
  int episode_steps = 500;
};

struct SyntheticActorResult {
  int64_t batches_sent = 0, batches_acked = 0, transitions_sent = 0;
  absl::Status status;  // the stream's end (OK: the learner closed it cleanly)
};

// `rows` valid rows for `experiment`: states, observations and rewards drawn from N(0, 1),
// actions in [-1, 1], costs 0, triggers in [0, 0.3) (no robot in danger: every row goes to
// U_S), done 0, tier 0 (evolution).
std::string SyntheticRows(const v1::Experiment& experiment, int rows, uint64_t seed);

// Streams until StopRequested() (common/stop_signal.h), then waits up to 5 s for the acks of
// everything sent, half-closes and waits for the learner to end the stream. The status is
// not OK when the handshake or the stream failed, or acks are missing.
SyntheticActorResult RunSyntheticActor(const SyntheticActorOptions& options);

}  // namespace ubsrl::learner::bench

#endif  // UBSRL_SERVER_LEARNER_BENCH_SYNTHETIC_ACTOR_H_
