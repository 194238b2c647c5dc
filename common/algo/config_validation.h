// Start-up checks of experiment configs (STYLE.md: one Validate() at start-up, errors name
// the field) and loading of protobuf text-format config files (deploy/configs/*.pbtxt).
//
// Every error is InvalidArgument with a message of the form
//   "algorithm.actor_lr must be > 0, got -1"
// naming the field by its path from TrainConfig. The first bad field is reported.
#ifndef UBSRL_COMMON_ALGO_CONFIG_VALIDATION_H_
#define UBSRL_COMMON_ALGO_CONFIG_VALIDATION_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/algo/transition.h"
#include "common/algo/update_schedule.h"
#include "ubsrl/config.pb.h"

namespace ubsrl::algo {

// The algorithm names MakeAlgorithm() accepts, in docs/design.md §4 order:
// ubsrl, simplified_ubsrl, td3, sac, td3_lag, sac_lag, ppo_lag, cpo, cvpo.
const std::vector<std::string>& AlgorithmNames();

// AlgorithmIsOnPolicy(algo): common/algo/update_schedule.h.

// Whether algorithm `algo` keeps the unsafe store U_D (the two UBSRL variants), so that
// `algorithm.unsafe_replay` matters.
bool AlgorithmUsesUnsafeStore(std::string_view algo);

// The algorithm's own fields (name, learning rates, discounts, networks, noise, the
// recovery tier, the Lagrangian baselines, both replay stores, batch_size <= capacity) and
// the env sizes it is built for (robots, obs, state, action all >= 1).
absl::Status ValidateAlgorithmConfig(const proto::AlgorithmConfig& config, const EnvDims& dims);

// The run's fields (scenario named, robots >= 0, steps >= 1, schedule counts) and the
// algorithm's fields as above, without env sizes (those are known once the scenario is built).
absl::Status ValidateTrainConfig(const proto::TrainConfig& config);

// Parses the protobuf text-format file `path` (fields left out keep their defaults). NotFound
// when the file cannot be opened; InvalidArgument when it is a directory or a special file;
// InvalidArgument "path:line:column: message" (1-based) on the first parse error, such as an
// unknown field or a malformed value. Does not validate.
absl::StatusOr<proto::TrainConfig> LoadTrainConfig(const std::string& path);

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_CONFIG_VALIDATION_H_
