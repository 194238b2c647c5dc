// The Lagrangian pieces shared by TD3-Lagrangian and SAC-Lagrangian (OmniSafe's forms): the
// cost critic's fit, its term in the actor's action gradient, and the multiplier (whose Adam
// step PPO-Lag shares).
// The networks stay with the tier that owns them; these functions, and the multiplier after
// its construction, allocate nothing.
#ifndef UBSRL_COMMON_ALGO_LAGRANGIAN_H_
#define UBSRL_COMMON_ALGO_LAGRANGIAN_H_

#include <span>
#include <string>
#include <vector>

#include "common/algo/networks.h"
#include "common/algo/transition.h"
#include "common/nn/mlp.h"
#include "ubsrl/config.pb.h"

namespace ubsrl::algo {

// One gradient computation of robot `robot`'s cost critic Q_c on `batch`: target
// y_c = c_i + gamma_c Q_c'(s', a'), or c_i / (1 - gamma_c) at a terminal s' (absorbing:
// transition.h), importance-weighted MSE of Q_c(s, a); adds the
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

// One scalar parameter's Adam step, with PyTorch's defaults (betas 0.9 and 0.999, eps 1e-8),
// as OmniSafe's Lagrange multipliers take theirs. The moments are doubles so that they are
// checkpointed as scalars.
struct ScalarAdam {
  double m = 0, v = 0, t = 0;
  // The change of the parameter for the gradient `grad` at the learning rate `lr`.
  double Step(double grad, double lr);
};

// The multiplier of TD3-Lag and SAC-Lag in OmniSafe's form (its TD3Lag / SACLag step
// omnisafe/common/lagrange.py at every update once learning has begun; the tiers call Step()
// after each of their gradient updates): at each Step() one
// ScalarAdam step on the loss -lambda (J_C - d), with d = cost_limit and J_C the mean over
// the last lagrange_window finished episodes of the robots' mean episode cost; then lambda is
// projected onto [0, lambda_max]. Adam makes the step about lagrange_lr whatever the size of
// J_C - d, so early episodes far over the limit do not throw lambda up at once. Until an
// episode has been recorded Step() leaves lambda at lagrange_init. Allocation-free after
// construction.
class LagrangeMultiplier {
 public:
  explicit LagrangeMultiplier(const proto::AlgorithmConfig& config);

  // A finished episode: the cost of each robot.
  void RecordEpisode(std::span<const double> robot_costs);
  void Step();

  double value() const { return lambda_; }
  // J_C: the mean cost over the window (0 before the first episode).
  double window_cost() const;

  // Adds lambda to `parts` as `name`, and with `with_schedule` also the Adam moments and the
  // window (as name_m, name_v, name_t, name_episodes, name_window.k).
  void AddTo(const std::string& name, bool with_schedule, CheckpointParts* parts);

 private:
  double lr_, limit_, max_;
  double lambda_;
  ScalarAdam adam_;
  std::vector<double> window_;  // episode costs, the k-th recorded at k mod size
  double episodes_ = 0;         // episodes recorded
};

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_LAGRANGIAN_H_
