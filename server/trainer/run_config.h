// The config a training run records and resumes with.
#ifndef UBSRL_SERVER_TRAINER_RUN_CONFIG_H_
#define UBSRL_SERVER_TRAINER_RUN_CONFIG_H_

#include <string>

#include "absl/status/status.h"
#include "ubsrl/config.pb.h"

namespace ubsrl::trainer {

// `config` with robots = `scenario_robots` when it was 0 and every unset field that has a
// default written out explicitly (nested messages too), so config.pbtxt and the checkpoint
// state the values used even if a default changes later. Repeated fields are kept as they
// are (an empty hidden list keeps meaning the algorithm's default widths).
proto::TrainConfig ResolveConfig(const proto::TrainConfig& config, int scenario_robots);

// Whether `requested` may continue the run checkpointed with `checkpointed` (both resolved).
// Only the length and bookkeeping of the run may change: steps, eval_every, eval_episodes and
// checkpoint_every. FailedPrecondition listing the other fields that differ.
absl::Status CheckResumable(const proto::TrainConfig& checkpointed,
                            const proto::TrainConfig& requested);

// Protobuf text format, as LoadTrainConfig() reads it.
std::string ConfigText(const proto::TrainConfig& config);

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_RUN_CONFIG_H_
