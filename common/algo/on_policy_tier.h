// The on-policy safe baselines, in OmniSafe's forms over decentralised actors and
// centralised value heads (MAPPO style: robot i's policy sees its own observation o_i, its
// reward and cost value heads V_i, V^C_i see the global state s):
//   policy   the SAC family's squashed Gaussian (action_rule "gaussian"): a = tanh(u),
//            u ~ N(mean(o), exp(log_std(o))^2); log-probabilities and KL are taken in u, where
//            tanh's Jacobian cancels from every ratio. The log-std head starts at log_std = 0.
//   GAE      reward and cost advantages and value targets (gae.h); reward advantages
//            standardised, cost advantages centred, over the rollout.
//   PPO-Lag  (kPpoLag) the multiplier first: Adam on -lambda (J_C - d) with J_C the mean
//            episode cost of the rollout's episodes, lambda >= 0; then update_iters epochs of
//            minibatches minimising -min(rho A, clip(rho, 1 - eps, 1 + eps) A) - beta H with
//            A = (A_R - lambda A_C) / (1 + lambda), stopping a robot's epochs once its KL from
//            the rollout's policy exceeds target_kl.
//   CPO      (kCpo) g, b the reward and cost surrogate gradients, x = F^-1 g, y = F^-1 b by
//            conjugate gradient on the Fisher-vector product (every 4th sample, + cg_damping),
//            the step of cpo_step.h with c = (J_C - d) / T (T = episode_steps, the horizon,
//            as J_C counts a risk ending to it; the mean episode length when 0), then a
//            backtracking line search (factor 0.8) that keeps KL <= target_kl, the cost
//            surrogate's rise <= max(-c, 0) and, in the feasible cases, a reward improvement;
//            no step when no candidate passes.
//   values   V_i and V^C_i fitted to their GAE targets by MSE, update_iters epochs of
//            minibatches (with the PPO epochs for kPpoLag).
// Not thread-safe. Allocation: the rollout-sized buffers grow at the first update; the
// per-step Policy() allocates nothing.
#ifndef UBSRL_COMMON_ALGO_ON_POLICY_TIER_H_
#define UBSRL_COMMON_ALGO_ON_POLICY_TIER_H_

#include <memory>
#include <span>
#include <vector>

#include "common/algo/algorithm.h"
#include "common/algo/conjugate_gradient.h"
#include "common/algo/lagrangian.h"
#include "common/algo/networks.h"
#include "common/algo/rollout.h"
#include "common/nn/adam.h"
#include "common/nn/jvp.h"
#include "common/nn/mlp.h"

namespace ubsrl::algo {

enum class OnPolicyMethod { kPpoLag, kCpo };

// The squashed Gaussian's pieces at one sample and action dimension (shared by the update,
// the tests and the finite-difference checks).
struct GaussianTerm {
  float log_prob;  // -(u - mean)^2 / (2 sigma^2) - log sigma - log(2 pi) / 2
  float d_mean;    // d log_prob / d mean
  float d_raw;     // d log_prob / d raw log-std head
};
GaussianTerm GaussianAt(float u, float mean, float raw);
// KL(N(mean0, sigma0) || N(mean1, sigma1)) in one dimension, sigmas from raw heads.
float GaussianKl(float mean0, float raw0, float mean1, float raw1);

class OnPolicyTier {
 public:
  OnPolicyTier(const EnvDims& dims, const proto::AlgorithmConfig& config, OnPolicyMethod method,
               Rng& init_rng);

  // Samples a ~ pi(.|o) when `sample`, else the mean action tanh(mean) (as SacTier).
  void Policy(int robot, std::span<const float> obs, bool sample, Rng& rng,
              std::span<float> action);
  // The whole update of one rollout (see the header comment).
  void Update(const Rollout& rollout, Rng& rng);
  // Episode costs for J_C (the multiplier, CPO's c): accumulated until the next Update(),
  // whose rollout rows over the episodes ended give CPO's mean episode length.
  void OnEpisodeEnd(std::span<const double> robot_costs);

  // Gradient-check mode (tests): with false, Update() computes everything but takes no
  // optimizer step, no line-search step and no multiplier step.
  void set_apply_updates(bool apply) { apply_ = apply; }

  nn::Mlp& actor(int robot) { return nets_[robot]->actor; }
  const nn::Mlp& actor(int robot) const { return nets_[robot]->actor; }
  nn::Mlp& value(int robot) { return nets_[robot]->value; }
  nn::Mlp& cost_value(int robot) { return nets_[robot]->cost_value; }
  double lambda() const { return lambda_; }
  int last_cpo_case() const { return cpo_case_; }

  // Minibatch PPO surrogate of `robot` (tests and the update): actor forward on `obs`
  // (O x M); u, advantages and log-probabilities under the rollout's policy per column.
  // Returns the loss; with `backward`, ADDS its parameter gradients to the actor.
  float SurrogateLoss(int robot, const nn::ConstMatrixRef& obs, const nn::ConstMatrixRef& u,
                      std::span<const float> advantages, std::span<const float> old_log_prob,
                      bool backward);
  // MSE of a value head on (state S x M, targets); with `backward`, ADDS its gradients.
  static float ValueLoss(nn::Mlp& head, const nn::ConstMatrixRef& state,
                         std::span<const float> targets, bool backward, nn::Matrix* scratch);

  void AppendMetrics(std::vector<Metric>* out) const;
  void Save(proto::AlgorithmState* state) const;
  absl::Status Load(const proto::AlgorithmState& state);

 private:
  struct RobotNets {
    RobotNets(int obs, int state, int action, const proto::AlgorithmConfig& c, Rng& rng);
    nn::Mlp actor, value, cost_value;
    nn::Adam actor_opt, value_opt;
  };
  // What the rollout's policy and values give each row, per robot.
  struct RobotRollout {
    nn::Matrix u, mean, raw;  // A x N: the action's pre-squash value, the old heads
    std::vector<float> log_prob, adv_r, adv_c, ret_r, ret_c, adv;  // N each
  };

  // The rollout's policy terms, GAE advantages and value targets of every robot.
  void Prepare(const Rollout& rollout);
  void UpdateMultiplier(double mean_cost);
  // CPO's step of robot's actor from its own episode cost.
  void CpoUpdate(int robot, const Batch& batch, double robot_cost);
  // update_iters epochs of minibatches: the value heads, and with `with_actor` PPO's actor.
  void FitValues(int robot, const Batch& batch, Rng& rng, bool with_actor);
  // Over the whole rollout, for the actor as it is now: mean rho A_R, mean rho A_C and mean
  // KL(rollout's policy || now).
  void Evaluate(int robot, const Batch& batch, double* reward, double* cost, double* kl);
  // d/dtheta of mean(rho A_R) (or A_C with `cost`) at the rollout's parameters.
  void SurrogateGradient(int robot, const Batch& batch, bool cost, nn::Vector* out);
  // out = (F + cg_damping I) v over fisher_obs_.
  void FisherProduct(int robot, const nn::Vector& v, nn::Vector* out);
  void Shuffle(Rng& rng);
  void Step(nn::Adam& optimizer);

  EnvDims dims_;
  proto::AlgorithmConfig config_;
  OnPolicyMethod method_;
  bool apply_ = true;
  std::vector<std::unique_ptr<RobotNets>> nets_;
  CheckpointParts parts_;
  std::vector<RobotRollout> rollout_;
  int n_ = 0;                   // rows of the rollout being learned from
  std::vector<int32_t> order_;  // minibatch order
  std::vector<float> signal_, done_, no_done_, value_, next_value_;  // GAE inputs
  // Minibatch scratch.
  nn::Matrix mb_obs_, mb_state_, mb_u_, out_grad_, value_grad_;
  std::vector<float> mb_adv_, mb_logp_, mb_ret_r_, mb_ret_c_;
  // CPO scratch.
  nn::ParameterJvp jvp_;
  ConjugateGradient cg_;
  nn::Vector g_, b_, x_, y_, old_params_, step_;
  nn::Matrix fisher_obs_, fisher_weight_, fisher_grad_;
  // Episode costs since the last update and the last J_C per robot; episodes ended since the
  // last update and the last mean episode length. Doubles: checkpointed as scalars.
  std::vector<double> robot_cost_sum_, last_robot_cost_;
  double episodes_ = 0, last_length_ = 0;
  // Multiplier (PPO-Lag) with its Adam moments.
  double lambda_;
  ScalarAdam lambda_adam_;
  // Figures of the last update.
  double actor_loss_ = 0, value_loss_ = 0, cost_value_loss_ = 0, kl_ = 0, epochs_ = 0,
         mean_episode_cost_ = 0, accepted_fraction_ = 0;
  int cpo_case_ = -1;
};

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_ON_POLICY_TIER_H_
