// Checks of what an actor sends, before anything of it is stored (docs/design.md: validate every
// field that crosses a process boundary). Pure functions of the message and the experiment's
// transition layout (common/algo/transition.h); thread-safe; O(count * width).
#ifndef UBSRL_SERVER_LEARNER_BATCH_VALIDATION_H_
#define UBSRL_SERVER_LEARNER_BATCH_VALIDATION_H_

#include <string>

#include "absl/status/status.h"
#include "common/algo/transition.h"
#include "ubsrl/v1/learner_service.pb.h"

namespace ubsrl::learner {

// The limits a batch is held to.
struct BatchLimits {
  int max_transitions = 4096;  // rows per batch
};

// OK, or InvalidArgument whose message names the field and the value, for: an actor id
// that is empty, longer than 64 or not [A-Za-z0-9._-]; envs outside [1, 4096]; a zero
// stream epoch. The build version is checked by the service (FailedPrecondition).
absl::Status ValidateHello(const v1::Hello& hello);

// OK, or a status naming the problem, for a batch of experiment `experiment_id` with rows of
// `layout`: wrong experiment id (FailedPrecondition); wrong stream epoch for this stream
// (FailedPrecondition); width other than layout.width, count outside [1, max], rows of
// another size, priorities neither empty nor count long (InvalidArgument); a NaN or
// infinite value anywhere, with the row and column (InvalidArgument); values outside their
// domain: actions outside [-1, 1], costs < 0, triggers outside [0, 1], done or tier not 0/1,
// priorities < 0 (InvalidArgument); an episode end whose robot costs are not one per robot,
// or with a non-finite return or cost, or an unknown outcome (InvalidArgument). Sequence
// numbers are the stream's business (sequence_window.h).
absl::Status ValidateBatch(const v1::TransitionBatch& batch, const std::string& experiment_id,
                           uint64_t stream_epoch, const algo::TransitionLayout& layout,
                           const BatchLimits& limits);

// The refusal reasons the status counters use: "experiment", "epoch", "shape", "non_finite",
// "domain", "episode", "sequence", "message_size", "handshake". The reason of a status
// ValidateBatch returned (its message starts with it), for the counters.
std::string RefusalReason(const absl::Status& status);

}  // namespace ubsrl::learner

#endif  // UBSRL_SERVER_LEARNER_BATCH_VALIDATION_H_
