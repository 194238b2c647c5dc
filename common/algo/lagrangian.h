// The Lagrangian pieces shared by TD3-Lagrangian and SAC-Lagrangian (OmniSafe's forms): the
// cost critic's fit, its term in the actor's action gradient, and the multiplier step.
// The networks stay with the tier that owns them; these functions allocate nothing.
#ifndef UBSRL_COMMON_ALGO_LAGRANGIAN_H_
#define UBSRL_COMMON_ALGO_LAGRANGIAN_H_

#include <span>

#include "common/algo/networks.h"
#include "common/algo/transition.h"
#include "common/nn/mlp.h"
#include "ubsrl/config.pb.h"

namespace ubsrl::algo {

// One gradient computation of robot `robot`'s cost critic Q_c on `batch`: target
// y_c = c_i + gamma_c (1 - d) Q_c'(s', a'), importance-weighted MSE of Q_c(s, a); adds the
// parameter gradients to `qc` and returns the loss. `in` holds (s, a), `next_in` (s', a');
// `target`, `grad` and `td` are scratch of batch.size() floats.
float FitCostCritic(const Batch& batch, int robot, float gamma_c, const JointInput& in,
                    const JointInput& next_in, nn::Mlp* qc, nn::Mlp* qc_target,
                    std::span<float> target, std::span<float> grad, std::span<float> td);

// Adds weight * dQ_c/da_robot (per sample) to `action_grad` (action_dim x n), for the
// actor loss (-Q + lambda Q_c) / (1 + lambda): weight = lambda / ((1 + lambda) n).
// `dy` is 1 x n scratch.
void AddCostActionGradient(nn::Mlp* qc, const JointInput& in, int robot, int action_dim, int n,
                           float weight, nn::Matrix* dy, nn::Matrix* action_grad);

// Projected gradient ascent on lambda: clip(lambda + lagrange_lr (mean cost - cost_limit),
// 0, lambda_max), with the mean over the robots' episode costs.
double LagrangeStep(double lambda, std::span<const double> robot_costs,
                    const proto::AlgorithmConfig& config);

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_LAGRANGIAN_H_
