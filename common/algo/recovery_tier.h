// The recovery tier of UBSRL (paper §"Safe recovery strategy" and "Network architecture
// optimization", Eqs. 14-19, 21-22; docs/design.md §4), trained on the unsafe store U_D:
//   Lyapunov safety-cost critic  L_i(s, a) = sum_j h_j(s, a)^2 >= 0 (LAC's construction)
//     target  l_i = c_i + gamma_c (1 - d) [e'_i >= m] L_i'(s', a')          (Eq. 22)
//     The indicator [e'_i >= m] (robot i still in danger at s') is our reading: L_i is the
//     discounted cost until the robot is back in the safe set, the horizon over which UUB
//     promises recovery; U_D holds no safe-set states to bootstrap L from.
//     A terminal s' (risk: collision, leaving the area; or success) is absorbing: its
//     signal repeats forever, l_i = c_i / (1 - gamma_c). Without this, ending the episode
//     by a collision (l = 1) looks cheaper than a slow recovery (measured on
//     formation_circle: the recovery actor learned to leave the safe disc, 100% risk).
//     With lyapunov_target_clip, L_i' there is min(L_i', 1 / (1 - gamma_c)) (ours): signals
//     are in [0, 1], so that bounds every true L_i, and an over-estimate of L_i' would
//     otherwise feed itself through the target.
//     loss    importance-weighted MSE of L_i(s, a) against l_i              (Eq. 21)
//     a'_k is what robot k would do at s': its target recovery actor rho_k' when its
//     trigger at s' is >= m, else its target evolution actor mu_k'.
//   recovery actor rho_i(o_i), minimising over the U_D samples where robot i is in danger
//   (e_i >= m, where rho_i acts) (Eq. 17; the two constraints of docs/design.md §4)
//     J = E[ -Q_i^1(s, rho_i(o_i), a_-i)
//            + lambda1_i (L_i(s, rho_i(o_i), a_-i) - k m)                   (cost bound)
//            + lambda2_i ([e'_i >= m] L_i(s', rho_i(o'_i), a'_-i) - L_i(s, a) + alpha c_i) ]
//                                                                         (UUB decrease)
//     (at a terminal s' that L term is the absorbing value c_i / (1 - gamma_c))
//     with Q_i^1 the evolution tier's critic (read, not trained here).
//   The tier reads Q_i^1 and mu_k' through its own copies of them, taken at construction
//   and by each SyncEvolutionViews(): Update() touches no network of the evolution tier,
//   so the two tiers can be updated at once on two threads (concurrent_tiers).
//     J is minimised divided by (1 + lambda1 + lambda2), as OmniSafe's Lagrangian actors
//     divide by (1 + lambda), so large multipliers do not inflate the step.
//   multipliers by projected gradient ascent on the constraint values (Eq. 19):
//     lambda <- clip(lambda + eta * mean_w(constraint), 0, lambda_max),
//     mean_w the importance-weighted mean over the in-danger samples (prioritized replay
//     oversamples the high-L ones; the weights make the estimate one of the store's mean).
//   targets rho', L' by soft update with tau (Eq. 23).
// The safety signal c_i above is the robot's trigger value at s' by default
// (lyapunov_on_trigger): with the binary cost, a robot parked inside the danger band but
// short of the cost region costs nothing, and the recovery actor learned exactly that
// (measured on circle: 56% of steps in the recovery tier, stuck at the wall).
// Not thread-safe; allocation-free after the first update at a batch size <= batch_size.
#ifndef UBSRL_COMMON_ALGO_RECOVERY_TIER_H_
#define UBSRL_COMMON_ALGO_RECOVERY_TIER_H_

#include <memory>
#include <span>
#include <vector>

#include "common/algo/algorithm.h"
#include "common/algo/evolution_tier.h"
#include "common/algo/networks.h"
#include "common/nn/adam.h"
#include "common/nn/mlp.h"
#include "common/nn/sum_of_squares.h"

namespace ubsrl::algo {

class RecoveryTier {
 public:
  // `evolution` provides Q_i^1 and mu_k'; it must outlive this tier.
  RecoveryTier(const EnvDims& dims, const proto::AlgorithmConfig& config, EvolutionTier* evolution,
               Rng& init_rng);

  // rho_i(o_i).
  void Policy(int robot, std::span<const float> obs, std::span<float> action);
  // Copies the parameters of the evolution tier's Q_i^1 and mu_k' into this tier's views
  // of them (no allocation); the evolution tier must not be updated meanwhile.
  void SyncEvolutionViews();
  // Lyapunov critic, recovery actor and multiplier step on a U_D batch, with Q_i^1 and mu_k'
  // as of the last SyncEvolutionViews(); adds mean_i |Lyapunov TD_i| per sample to
  // priorities.
  void Update(const Batch& batch, std::span<float> priorities);

  nn::Mlp& rho(int robot) { return robots_[robot]->rho; }
  const nn::Mlp& rho(int robot) const { return robots_[robot]->rho; }
  nn::Mlp& rho_target(int robot) { return robots_[robot]->rho_target; }
  nn::Mlp& lyapunov(int robot) { return robots_[robot]->lyap; }
  nn::Mlp& lyapunov_target(int robot) { return robots_[robot]->lyap_target; }
  // Loss values of the last update, means over robots: Lyapunov MSE and the recovery
  // objective J of Eq. 17 divided by (1 + lambda1 + lambda2) (multipliers as they were).
  double lyapunov_loss() const { return lyap_loss_; }
  double recovery_loss() const { return actor_loss_; }
  double lambda_cost(int robot) const { return robots_[robot]->lambda1; }
  double lambda_decrease(int robot) const { return robots_[robot]->lambda2; }
  // L_i(s, a) for one state/joint action (for evaluation of the decrease condition).
  float Lyapunov(int robot, std::span<const float> state, std::span<const float> actions);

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
    nn::Mlp rho, rho_target, lyap, lyap_target;
    nn::Adam rho_opt, lyap_opt;
    double lambda1, lambda2;
  };

  // Steps `optimizer` unless in gradient-check mode.
  void Step(nn::Adam& optimizer);

  EnvDims dims_;
  bool apply_ = true;
  proto::AlgorithmConfig config_;
  EvolutionTier* evolution_;
  std::vector<std::unique_ptr<RobotNets>> robots_;
  // This tier's copies of the evolution tier's Q_i^1 and mu_k' (SyncEvolutionViews).
  std::vector<nn::Mlp> q_views_, mu_target_views_;
  CheckpointParts parts_;
  nn::SumOfSquaresHead head_;
  JointInput in_, next_in_, x_in_;
  nn::Matrix target_, grad_, td_, dy_, dl_, l_sa_, action_grad_, own_action_, mask_;
  // recovery_smoothness: rho_i(o'_i) before the update, and rho_i(o_i) - rho_i(o'_i).
  nn::Matrix next_action_, action_step_;
  double lyap_loss_ = 0, actor_loss_ = 0, cost_constraint_ = 0, decrease_constraint_ = 0;
  // Of the last batch's targets that bootstrap from L_i' (in danger at s', not terminal),
  // the fraction whose L_i' was above 1 / (1 - gamma_c) (clipped or not).
  double lyap_clipped_ = 0;
};

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_RECOVERY_TIER_H_
