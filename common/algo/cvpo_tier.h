// CVPO (Liu et al. 2022, "Constrained variational policy optimization for safe reinforcement
// learning"; FSRL's form) over decentralised squashed-Gaussian actors and centralised
// critics, as the SAC family's (sac_tier.h): robot i's actor pi_i(a_i | o_i), twin reward
// critics Q_i(s, a_1..a_I) and a cost critic Q^C_i, each with a target network.
//   critics  y = r_i + gamma (1 - d) min_j Q_i^j'(s', a'),  y_C = c_i + gamma_C (1 - d)
//            Q^C_i'(s', a'), a'_k ~ pi_k(.|o'_k); importance-weighted MSE (priorities from
//            |y - Q_i^1|)
//   E-step   K actions of robot i per state from pi_i (the others' as stored), the
//            non-parametric q = softmax((min_j Q_i^j - lambda_i Q^C_i) / eta_i) with
//            (eta_i, lambda_i) from the dual (cvpo_dual.h), bound on E_q[Q^C] =
//            cost_limit (1 - gamma_C^T) / ((1 - gamma_C) T)
//   M-step   cvpo_mstep_iters steps minimising
//              -mean_b sum_k w_kb [log N(u_kb; mean_theta, sigma_old) + log N(u_kb; mean_old,
//              sigma_theta)] + alpha_mean KL_mean + alpha_std KL_std
//            (MPO's decoupled trust regions; u in the pre-squash space), each followed by
//            alpha += scale (KL - kl_bound), clipped to [0, max]
// Not thread-safe; allocation-free after the first update at a batch size <= batch_size.
#ifndef UBSRL_COMMON_ALGO_CVPO_TIER_H_
#define UBSRL_COMMON_ALGO_CVPO_TIER_H_

#include <memory>
#include <span>
#include <vector>

#include "common/algo/algorithm.h"
#include "common/algo/networks.h"
#include "common/nn/adam.h"
#include "common/nn/mlp.h"

namespace ubsrl::algo {

class CvpoTier {
 public:
  CvpoTier(const EnvDims& dims, const proto::AlgorithmConfig& config, Rng& init_rng);

  // Samples a ~ pi(.|o) when `sample`, else the mean action tanh(mean).
  void Policy(int robot, std::span<const float> obs, bool sample, Rng& rng,
              std::span<float> action);
  void Update(const Batch& batch, std::span<float> priorities, Rng& rng);
  // CVPO's multiplier lives in its E-step (per batch), not on episode costs.
  void OnEpisodeEnd(std::span<const double> /*robot_costs*/) {}

  nn::Mlp& actor(int robot) { return nets_[robot]->actor; }
  const nn::Mlp& actor(int robot) const { return nets_[robot]->actor; }
  nn::Mlp& critic(int robot) { return nets_[robot]->q1; }
  nn::Mlp& cost_critic(int robot) { return nets_[robot]->qc; }
  double eta(int robot) const { return eta_[robot]; }
  double lambda(int robot) const { return lambda_[robot]; }
  double alpha_mean(int robot) const { return alpha_mean_[robot]; }
  double alpha_std(int robot) const { return alpha_std_[robot]; }
  // The E-step's bound on E_q[Q^C].
  double cost_bound() const { return cost_bound_; }

  // The M-step loss of `robot` on observations `obs` (O x B) with K samples per state
  // (`u`: A x K B, column b K + k), their E-step weights (K B), and the old heads (A x B
  // each). Returns the loss and writes KL_mean and KL_std; with `backward`, ADDS the
  // parameter gradients to the actor.
  float MStepLoss(int robot, const nn::ConstMatrixRef& obs, const nn::ConstMatrixRef& u,
                  std::span<const float> weights, const nn::ConstMatrixRef& mean_old,
                  const nn::ConstMatrixRef& raw_old, bool backward, double* kl_mean,
                  double* kl_std);

  // Gradient-check mode (tests): no optimizer, target or multiplier steps.
  void set_apply_updates(bool apply) { apply_ = apply; }

  void AppendMetrics(std::vector<Metric>* out) const;
  void Save(proto::AlgorithmState* state) const;
  absl::Status Load(const proto::AlgorithmState& state);

 private:
  using RobotNets = SoftActorCriticNets;
  void FitCritics(const Batch& batch, std::span<float> priorities);
  void PolicyImprovement(int robot, const Batch& batch, Rng& rng);
  void Step(nn::Adam& optimizer);

  EnvDims dims_;
  proto::AlgorithmConfig config_;
  bool apply_ = true;
  int samples_;
  double cost_bound_;
  std::vector<std::unique_ptr<RobotNets>> nets_;
  CheckpointParts parts_;
  JointInput in_, next_in_;
  nn::Matrix a_,  // a_: the E-step's joint inputs, (S + I A) x K B
      eps_, target_, target_c_, grad_, td_, mean_old_, raw_old_, u_, out_grad_;
  std::vector<float> q_, q_cost_, weights_;
  // Per robot, doubles for the checkpoint: the dual (eta, lambda) and the M-step multipliers.
  std::vector<double> eta_, lambda_, alpha_mean_, alpha_std_;
  double critic_loss_ = 0, cost_critic_loss_ = 0, mstep_loss_ = 0, kl_mean_ = 0, kl_std_ = 0,
         expected_cost_ = 0;
};

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_CVPO_TIER_H_
