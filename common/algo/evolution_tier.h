// The evolution tier of UBSRL: multi-agent TD3 (MATD3) with decentralised actors mu_i(o_i)
// and centralised critics Q_i(s, a_1..a_I) (paper §"Evolution strategy", Eqs. 9-13, 20).
//   target  y_i = r_i + gamma (1 - d) min_j Q_i^j'(s', a~')              (Eq. 12)
//           a~'_k = clip(mu_k'(o'_k) + clip(N(0, sigma), -b, b), -1, 1)  (Eq. 13)
//   critic  importance-weighted MSE of Q_i^j(s, a) against y_i           (Eq. 11, 20)
//   actor   every policy_delay updates, ascend Q_i^1(s, a_1..mu_i(o_i)..a_I)   (Eq. 10)
//   targets soft update with tau                                          (Eq. 23)
// With twin = false it is the single-critic ablation (Simplified-UBSRL, paper Table 2).
// With a cost critic it is TD3-Lagrangian in OmniSafe's form: a cost critic Q_c,i trained
// on c_i, and the actor loss (-Q_i^1 + lambda Q_c,i) / (1 + lambda), with lambda stepped after
// every update on the recent episode costs above cost_limit (LagrangeMultiplier).
// For one robot this is plain TD3 (Fujimoto et al. 2018) on the global state.
// In UBSRL the critic values the policy that actually acts: with recovery targets set, a'_k
// at s' is robot k's target recovery actor rho_k' wherever its trigger at s' is >= m (the
// tier that acts there, paper Def. 1/2), else mu_k'. On U_S batches (no robot in danger at s
// or s') this changes nothing; it matters when the critic is also fit on U_D.
// Not thread-safe; allocation-free after the first update at a batch size <= batch_size.
#ifndef UBSRL_COMMON_ALGO_EVOLUTION_TIER_H_
#define UBSRL_COMMON_ALGO_EVOLUTION_TIER_H_

#include <memory>
#include <span>
#include <vector>

#include "common/algo/algorithm.h"
#include "common/algo/lagrangian.h"
#include "common/algo/networks.h"
#include "common/algo/transition.h"
#include "common/nn/adam.h"
#include "common/nn/mlp.h"

namespace ubsrl::algo {

class EvolutionTier {
 public:
  EvolutionTier(const EnvDims& dims, const proto::AlgorithmConfig& config, bool twin,
                bool cost_critic, Rng& init_rng);

  // mu_i(o_i): obs holds dims.obs floats, action receives dims.action floats.
  void Policy(int robot, std::span<const float> obs, std::span<float> action);

  // Critic (and cost-critic) step on `batch`; adds mean_i |TD_i| per sample to priorities.
  void UpdateCritics(const Batch& batch, std::span<float> priorities, Rng& rng);
  // Actor step of every robot, then soft target updates.
  void UpdateActors(const Batch& batch);
  // Actor step of every robot over the samples where its trigger at s is below m (where
  // mu_i acts); no target update. For U_D batches (evolution_actor_on_unsafe).
  void UpdateActorsWhereSafe(const Batch& batch, float threshold);
  // UpdateCritics, and UpdateActors every policy_delay calls.
  void Update(const Batch& batch, std::span<float> priorities, Rng& rng);

  void OnEpisodeEnd(std::span<const double> robot_costs);

  // The recovery tier's target actors rho_k' (one per robot, owned by the caller and
  // outliving this tier) and the trigger threshold m that selects them at s'. The critic
  // targets read this tier's own copies of them, taken now and by each
  // SyncRecoveryTargets(), so an update here never touches the recovery tier's networks
  // (which may be updated meanwhile on another thread, concurrent_tiers).
  void SetRecoveryTargets(const std::vector<const nn::Mlp*>& rho_targets, float threshold);
  // Copies the parameters of the rho_k' given to SetRecoveryTargets (no allocation); they
  // must not be written meanwhile.
  void SyncRecoveryTargets();

  // For the recovery tier: robot i's first critic and target actor.
  nn::Mlp& critic(int robot) { return nets_[robot]->q1; }
  nn::Mlp& critic2(int robot) { return nets_[robot]->q2; }
  nn::Mlp& cost_critic(int robot) { return nets_[robot]->qc; }
  nn::Mlp& actor(int robot) { return nets_[robot]->actor; }
  const nn::Mlp& actor(int robot) const { return nets_[robot]->actor; }
  // Loss values of the last update (critic: summed over the twin critics, mean over robots;
  // actor: mean over robots of -mean Q_i^1).
  double critic_loss() const { return critic_loss_; }
  double actor_loss() const { return actor_loss_; }
  double cost_critic_loss() const { return cost_loss_; }
  nn::Mlp& actor_target(int robot) { return nets_[robot]->actor_target; }

  // Gradient-check mode (tests): with false, updates compute losses and leave the
  // gradients in the networks, but take no optimizer step, move no target and no
  // multiplier.
  void set_apply_updates(bool apply) { apply_ = apply; }

  void AppendMetrics(std::vector<Metric>* out) const;
  void Save(proto::AlgorithmState* state) const;
  absl::Status Load(const proto::AlgorithmState& state);

 private:
  struct RobotNets {
    RobotNets(int obs, int joint, const proto::AlgorithmConfig& c, int max_batch, Rng& rng);
    nn::Mlp actor, actor_target, q1, q2, q1_target, q2_target, qc, qc_target;
    nn::Adam actor_opt, critic_opt, cost_opt;
  };

  // Steps `optimizer` unless in gradient-check mode.
  void Step(nn::Adam& optimizer);
  // The actor steps of UpdateActors, over the samples with mask_(0, b) = 1 when `masked`.
  void ActorSteps(const Batch& batch, bool masked);

  EnvDims dims_;
  bool apply_ = true;
  proto::AlgorithmConfig config_;
  bool twin_, cost_critic_;
  std::vector<std::unique_ptr<RobotNets>> nets_;
  std::vector<const nn::Mlp*> rho_sources_;  // the recovery tier's rho_k'; empty: mu_k' only
  std::vector<nn::Mlp> rho_targets_;         // this tier's copies of them
  float threshold_ = 0.0f;
  CheckpointParts parts_;
  JointInput in_, next_in_;
  nn::Matrix target_, grad_, td_, dy_, action_grad_, mask_;
  LagrangeMultiplier multiplier_;  // TD3-Lag only (cost_critic); lambda 0 otherwise
  int64_t safe_updates_ = 0;       // Update() calls, the clock of the delayed actor updates
  double critic_loss_ = 0, actor_loss_ = 0, cost_loss_ = 0, q_mean_ = 0;
};

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_EVOLUTION_TIER_H_
