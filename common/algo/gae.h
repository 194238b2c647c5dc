// Generalized advantage estimation (Schulman et al. 2016, "High-dimensional continuous control
// using generalized advantage estimation") over the rows of an on-policy rollout, for one
// robot's reward or cost signal. Rows need not be in trajectory order: `successor[t]` is the
// row that continues from row t's next state (an index > t), or -1 when row t ends a
// trajectory inside the rollout (a terminal state, a timeout, or the rollout's end).
//
//   delta_t = x_t + gamma (1 - d_t) V(s'_t) - V(s_t)
//   A_t     = delta_t + gamma lambda (1 - d_t) A_successor(t)     (A_-1 = 0)
//   R_t     = A_t + V(s_t)                                       (the value target)
//
// d_t = 1 only at a terminal state; a timeout or a cut trajectory bootstraps from V(s'_t).
// Thread-safety: pure function. Complexity: O(n), no allocation.
#ifndef UBSRL_COMMON_ALGO_GAE_H_
#define UBSRL_COMMON_ALGO_GAE_H_

#include <cstdint>
#include <span>

namespace ubsrl::algo {

struct GaeInputs {
  std::span<const float> signal;       // x_t: reward or cost of the step
  std::span<const float> done;         // d_t in {0, 1}
  std::span<const float> value;        // V(s_t)
  std::span<const float> next_value;   // V(s'_t)
  std::span<const int32_t> successor;  // as above
};

// Writes A_t into `advantages` and R_t into `returns` (each n = inputs.signal.size()).
// Sizes must match and successors must point forward (CHECKed).
void ComputeGae(const GaeInputs& inputs, float gamma, float lambda, std::span<float> advantages,
                std::span<float> returns);

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_GAE_H_
