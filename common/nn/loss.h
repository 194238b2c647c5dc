// Loss helpers of the critic updates.
#ifndef UBSRL_COMMON_NN_LOSS_H_
#define UBSRL_COMMON_NN_LOSS_H_

#include <span>

namespace ubsrl::nn {

// Importance-weighted mean squared error over a batch of B predictions q against targets
// y, with the importance weights w of prioritized replay (Schaul et al. 2016):
//   loss = (1/B) sum_b w_b (q_b - y_b)^2.
// Writes grad_b = dloss/dq_b = 2 w_b (q_b - y_b) / B (feed it to Mlp::Backward as 1 x B)
// and td_error_b = y_b - q_b, unweighted (new replay priorities come from |td_error|).
// `weights` empty means all 1. Every non-empty span has B >= 1 entries (CHECKed); grad and
// td_error must not alias the inputs. Returns the loss. O(B), no allocation.
float WeightedMse(std::span<const float> prediction, std::span<const float> target,
                  std::span<const float> weights, std::span<float> grad, std::span<float> td_error);

}  // namespace ubsrl::nn

#endif  // UBSRL_COMMON_NN_LOSS_H_
