// Soft actor-critic (Haarnoja et al. 2018) over decentralised actors and centralised twin
// critics (multi-agent SAC; plain SAC for one robot), optionally with OmniSafe's
// SAC-Lagrangian cost critic (actor loss (alpha log pi - Q + lambda Q_c) / (1 + lambda)
// on the reward part, lambda stepped after every update on the recent episode costs above the
// limit: LagrangeMultiplier).
//   policy   a = tanh(u), u = mean + exp(log_std) * eps, eps ~ N(0, I); the actor outputs
//            mean and a raw log-std squashed smoothly into [-5, 2]
//   log pi   sum_j [ -eps_j^2 / 2 - log_std_j - log(2 pi) / 2 - log(1 - a_j^2 + 1e-6) ]
//   target   y_i = r_i + gamma (1 - d) (min_j Q_i^j'(s', a') - alpha log pi(a'_i | o'_i))
//   actor    minimise alpha log pi(a_i | o_i) - min_j Q_i^j(s, a_1..a_i..a_I)
//   alpha    log alpha descends -(log pi + target_entropy), when auto-tuned
// Not thread-safe; allocation-free after the first update at a batch size <= batch_size.
#ifndef UBSRL_COMMON_ALGO_SAC_TIER_H_
#define UBSRL_COMMON_ALGO_SAC_TIER_H_

#include <memory>
#include <span>
#include <vector>

#include "common/algo/algorithm.h"
#include "common/algo/lagrangian.h"
#include "common/algo/networks.h"
#include "common/nn/adam.h"
#include "common/nn/mlp.h"

namespace ubsrl::algo {

class SacTier {
 public:
  SacTier(const EnvDims& dims, const proto::AlgorithmConfig& config, bool cost_critic,
          Rng& init_rng);

  // Samples a ~ pi(.|o) when `sample`, else the mean action tanh(mean).
  void Policy(int robot, std::span<const float> obs, bool sample, Rng& rng,
              std::span<float> action);
  void Update(const Batch& batch, std::span<float> priorities, Rng& rng);
  void OnEpisodeEnd(std::span<const double> robot_costs);

  nn::Mlp& actor(int robot) { return nets_[robot]->actor; }
  const nn::Mlp& actor(int robot) const { return nets_[robot]->actor; }
  nn::Mlp& critic(int robot) { return nets_[robot]->q1; }
  double critic_loss() const { return critic_loss_; }
  double actor_loss() const { return actor_loss_; }

  // Gradient-check mode (tests): with false, updates compute losses and leave the
  // gradients in the networks, but take no optimizer step, move no target and no
  // multiplier.
  void set_apply_updates(bool apply) { apply_ = apply; }

  void AppendMetrics(std::vector<Metric>* out) const;
  void Save(proto::AlgorithmState* state) const;
  absl::Status Load(const proto::AlgorithmState& state);

 private:
  using RobotNets = SoftActorCriticNets;
  // Samples actions and log-probabilities for a batch from robot's actor output `out`
  // (2A x B): writes a (A x B), log pi into row `logp_row` of `logp` and the noise eps.
  void Sample(const nn::ConstMatrixMap& out, int n, Rng& rng, nn::Matrix* a, nn::Matrix* logp,
              int logp_row, nn::Matrix* eps) const;

  // Steps `optimizer` unless in gradient-check mode.
  void Step(nn::Adam& optimizer);

  EnvDims dims_;
  bool apply_ = true;
  proto::AlgorithmConfig config_;
  bool cost_critic_;
  std::vector<std::unique_ptr<RobotNets>> nets_;
  CheckpointParts parts_;
  JointInput in_, next_in_;
  nn::Matrix a_, logp_, eps_, target_, grad_, td_, dy_, action_grad_, out_grad_;
  double log_alpha_, target_entropy_;
  LagrangeMultiplier multiplier_;  // SAC-Lag only (cost_critic); lambda 0 otherwise
  double critic_loss_ = 0, actor_loss_ = 0, entropy_ = 0;
};

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_SAC_TIER_H_
