// Settings of one prioritized replay store (docs/design.md §4; Schaul et al. 2016, proportional
// variant). Plain values with the paper defaults; Validate() once at start-up.
#ifndef UBSRL_SERVER_REPLAY_REPLAY_CONFIG_H_
#define UBSRL_SERVER_REPLAY_REPLAY_CONFIG_H_

#include <cstddef>
#include <cstdint>

#include "absl/status/status.h"

namespace ubsrl::replay {

struct ReplayConfig {
  // Rows held; the oldest is overwritten when full. UBSRL Table 1: 1e6 per store.
  size_t capacity = 1'000'000;
  // Rows per learner sample. UBSRL Table 1: 512.
  size_t batch_size = 512;
  // Priority exponent: p_i = (|delta_i| + eps)^alpha; 0 is uniform replay. Schaul: 0.6.
  double alpha = 0.6;
  // Importance-sampling exponent at step 0, annealed linearly to 1. Schaul: 0.4.
  double beta0 = 0.4;
  // Learner steps over which beta reaches 1 (0: beta is 1 from the start).
  uint64_t beta_anneal_steps = 1'000'000;
  // Keeps zero-error items sampleable.
  double eps = 1e-6;

  // OK, or InvalidArgument naming the first bad field: capacity > 0, batch_size in
  // [1, capacity], alpha >= 0 and finite, beta0 in [0, 1], eps > 0 and finite.
  absl::Status Validate() const;
};

}  // namespace ubsrl::replay

#endif  // UBSRL_SERVER_REPLAY_REPLAY_CONFIG_H_
