// The six algorithms behind the Algorithm interface, built from the tiers:
//   ubsrl             twin-critic MATD3 evolution tier + recovery tier, event-triggered
//   simplified_ubsrl  the same with one critic (the paper's ablation, Table 2)
//   td3               the evolution tier alone, no safety
//   td3_lag           td3 + cost critic and Lagrange multiplier (OmniSafe TD3Lag)
//   sac               soft actor-critic, no safety
//   sac_lag           sac + cost critic and Lagrange multiplier (OmniSafe SACLag)
//   ppo_lag, cpo      the on-policy baselines (on_policy_tier.h)
//   cvpo              constrained variational policy optimization (cvpo_tier.h)
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/cleanup/cleanup.h"
#include "absl/strings/str_format.h"
#include "common/algo/algorithm.h"
#include "common/algo/cvpo_tier.h"
#include "common/algo/evolution_tier.h"
#include "common/algo/on_policy_tier.h"
#include "common/algo/recovery_tier.h"
#include "common/algo/sac_tier.h"
#include "common/check.h"
#include "common/nn/serialization.h"
#include "common/status.h"
#include "common/worker_thread.h"

namespace ubsrl::algo {
namespace {

bool AnyInDanger(std::span<const float> triggers, double m) {
  for (float e : triggers) {
    if (e >= m) return true;
  }
  return false;
}

// The snapshot fields every family fills alike (the actors follow).
void ExportFields(const proto::AlgorithmConfig& config, const EnvDims& dims,
                  policy::ActionRule rule, proto::PolicySnapshot* out) {
  out->Clear();
  out->set_action_rule(std::string(policy::ActionRuleName(rule)));
  out->set_robots(dims.robots);
  out->set_obs_dim(dims.obs);
  out->set_action_dim(dims.action);
  out->set_trigger_threshold(config.trigger_threshold());
  out->set_exploration_noise(config.exploration_noise());
}

// SyncPolicy's contract: `policy` came from this algorithm's ExportPolicy().
void CheckPolicyOf(const policy::Policy& policy, const EnvDims& dims, policy::ActionRule rule,
                   bool recovery) {
  UBSRL_CHECK(policy.action_rule() == rule && policy.dims().robots == dims.robots &&
                  policy.dims().obs == dims.obs && policy.dims().action == dims.action &&
                  policy.has_recovery_tier() == recovery,
              "SyncPolicy: the policy was not made from this algorithm's ExportPolicy()");
}

// In place, no allocation.
void CopyParameters(const nn::Mlp& from, nn::Mlp& to) {
  UBSRL_CHECK(from.SameArchitecture(to), "SyncPolicy: an actor of another architecture");
  to.parameters() = from.parameters();
}

// Q(s, a_1..a_I) of one critic at a single state and joint action, through `input` (a
// one-column JointInput of the critic's dimensions).
float SingleValue(nn::Mlp& critic, std::span<const float> state, std::span<const float> actions,
                  JointInput* input) {
  UBSRL_CHECK(static_cast<int>(state.size() + actions.size()) == input->rows(),
              "critic input size");
  input->SetState(nn::ConstMatrixMap(state.data(), static_cast<nn::Index>(state.size()), 1));
  input->SetActions(nn::ConstMatrixMap(actions.data(), static_cast<nn::Index>(actions.size()), 1));
  return critic.Forward(input->view())(0, 0);
}

// UBSRL, Simplified-UBSRL, TD3 and TD3-Lagrangian.
class Td3Family final : public Algorithm {
 public:
  Td3Family(const proto::AlgorithmConfig& config, const EnvDims& dims, bool twin, bool recovery,
            bool lagrangian, uint64_t seed, bool tier_thread)
      : config_(config),
        dims_(dims),
        init_rng_(seed),
        evolution_(dims, config, twin, lagrangian, init_rng_),
        value_input_(dims.state, dims.robots, dims.action, 1) {
    if (recovery) {
      recovery_.emplace(dims, config, &evolution_, init_rng_);
      std::vector<const nn::Mlp*> rho_targets;
      for (int i = 0; i < dims.robots; ++i) rho_targets.push_back(&recovery_->rho_target(i));
      evolution_.SetRecoveryTargets(rho_targets, static_cast<float>(config.trigger_threshold()));
      if (config.concurrent_tiers()) {
        worker_.emplace([this] { recovery_->Update(*pending_batch_, pending_priorities_); },
                        tier_thread);
      }
    }
  }

  const EnvDims& dims() const override { return dims_; }
  const proto::AlgorithmConfig& config() const override { return config_; }

  void Act(std::span<const float> obs, std::span<const float> triggers, bool explore, Rng& rng,
           std::span<float> actions, std::span<Tier> tiers) override {
    const double m = config_.trigger_threshold();
    for (int i = 0; i < dims_.robots; ++i) {
      auto o = obs.subspan(static_cast<size_t>(i) * dims_.obs, dims_.obs);
      auto a = actions.subspan(static_cast<size_t>(i) * dims_.action, dims_.action);
      // Paper Def. 1/2: in danger (e_i >= m) -> recovery actor, else evolution actor.
      if (recovery_ && triggers[i] >= m) {
        tiers[i] = Tier::kRecovery;
        recovery_->Policy(i, o, a);
      } else {
        tiers[i] = Tier::kEvolution;
        evolution_.Policy(i, o, a);
      }
      if (explore) {
        for (float& x : a) {
          x = std::clamp(x + static_cast<float>(config_.exploration_noise() * rng.Normal()), -1.0f,
                         1.0f);
        }
      }
    }
  }

  void ExportPolicy(proto::PolicySnapshot* out) const override {
    ExportFields(config_, dims_, policy::ActionRule::kDeterministic, out);
    for (int i = 0; i < dims_.robots; ++i) {
      nn::ParametersToProto(evolution_.actor(i), out->add_evolution_actors());
      if (recovery_) nn::ParametersToProto(recovery_->rho(i), out->add_recovery_actors());
    }
  }
  void SyncPolicy(policy::Policy* policy) const override {
    CheckPolicyOf(*policy, dims_, policy::ActionRule::kDeterministic, recovery_.has_value());
    for (int i = 0; i < dims_.robots; ++i) {
      CopyParameters(evolution_.actor(i), policy->evolution_actor(i));
      if (recovery_) CopyParameters(recovery_->rho(i), policy->recovery_actor(i));
    }
  }

  bool RouteToUnsafe(std::span<const float> triggers,
                     std::span<const float> next_triggers) const override {
    if (!recovery_) return false;
    const double m = config_.trigger_threshold();
    return AnyInDanger(triggers, m) || AnyInDanger(next_triggers, m);
  }
  bool uses_unsafe_store() const override { return recovery_.has_value(); }

  // The sequential schedule: each step reads the other tier's networks as they are now.
  void UpdateSafe(const Batch& batch, std::span<float> priorities, Rng& rng) override {
    std::fill(priorities.begin(), priorities.end(), 0.0f);
    evolution_.SyncRecoveryTargets();
    evolution_.Update(batch, priorities, rng);
  }

  void UpdateUnsafe(const Batch& batch, std::span<float> priorities, Rng& rng) override {
    if (!recovery_) return;
    std::fill(priorities.begin(), priorities.end(), 0.0f);
    recovery_->SyncEvolutionViews();
    recovery_->Update(batch, priorities);
    evolution_.SyncRecoveryTargets();
    EvolutionOnUnsafe(batch, priorities.size(), rng);
  }

  // concurrent_tiers: the recovery step runs on the worker while this thread takes the
  // evolution tier's U_S step and its U_D critic fit; each tier reads the other's networks
  // as they were at the start of the round (copied here, before either step begins).
  void UpdateRound(const Batch* safe, std::span<float> safe_priorities, const Batch* unsafe,
                   std::span<float> unsafe_priorities, Rng& rng) override {
    if (!worker_ || safe == nullptr || unsafe == nullptr) {
      Algorithm::UpdateRound(safe, safe_priorities, unsafe, unsafe_priorities, rng);
      return;
    }
    // The worker writes unsafe_priorities while this thread writes safe_priorities.
    UBSRL_CHECK(safe_priorities.data() + safe_priorities.size() <= unsafe_priorities.data() ||
                    unsafe_priorities.data() + unsafe_priorities.size() <= safe_priorities.data(),
                "UpdateRound: the two priority spans overlap");
    std::fill(safe_priorities.begin(), safe_priorities.end(), 0.0f);
    std::fill(unsafe_priorities.begin(), unsafe_priorities.end(), 0.0f);
    evolution_.SyncRecoveryTargets();
    recovery_->SyncEvolutionViews();
    pending_batch_ = unsafe;
    pending_priorities_ = unsafe_priorities;
    worker_->Start();
    // Whatever leaves this scope (a bad_alloc while warming up), the worker is done first.
    const absl::Cleanup wait = [this] { worker_->Wait(); };
    evolution_.Update(*safe, safe_priorities, rng);
    EvolutionOnUnsafe(*unsafe, unsafe_priorities.size(), rng);
  }

  void OnEpisodeEnd(std::span<const double> robot_costs) override {
    evolution_.OnEpisodeEnd(robot_costs);
  }

  float CriticValue(int robot, std::span<const float> state,
                    std::span<const float> actions) override {
    return SingleValue(evolution_.critic(robot), state, actions, &value_input_);
  }
  std::optional<float> LyapunovValue(int robot, std::span<const float> state,
                                     std::span<const float> actions) override {
    if (!recovery_) return std::nullopt;
    return recovery_->Lyapunov(robot, state, actions);
  }

  void AppendMetrics(std::vector<Metric>* out) const override {
    evolution_.AppendMetrics(out);
    if (recovery_) recovery_->AppendMetrics(out);
  }

  absl::Status Save(proto::AlgorithmState* state) const override {
    state->set_algo(config_.algo());
    evolution_.Save(state);
    if (recovery_) recovery_->Save(state);
    return absl::OkStatus();
  }
  absl::Status Load(const proto::AlgorithmState& state) override {
    UBSRL_RETURN_IF_ERROR(CheckStateAlgorithm(state, config_.algo()));
    UBSRL_RETURN_IF_ERROR(evolution_.Load(state));
    if (recovery_) UBSRL_RETURN_IF_ERROR(recovery_->Load(state));
    return absl::OkStatus();
  }

 private:
  // The evolution tier's share of a U_D step (its TD errors do not set U_D priorities):
  // optionally fit its critics to the unsafe transitions (docs/design.md §4: a configuration
  // value), and optionally train each evolution actor where it acts in U_D (robot not in danger).
  void EvolutionOnUnsafe(const Batch& batch, size_t n, Rng& rng) {
    if (config_.critic_unsafe_fraction() > 0 && rng.Uniform() < config_.critic_unsafe_fraction()) {
      scratch_.assign(n, 0.0f);
      evolution_.UpdateCritics(batch, scratch_, rng);
    }
    if (config_.evolution_actor_on_unsafe() && ++unsafe_updates_ % config_.policy_delay() == 0) {
      evolution_.UpdateActorsWhereSafe(batch, static_cast<float>(config_.trigger_threshold()));
    }
  }

  proto::AlgorithmConfig config_;
  EnvDims dims_;
  Rng init_rng_;
  EvolutionTier evolution_;
  std::optional<RecoveryTier> recovery_;
  std::vector<float> scratch_;
  JointInput value_input_;      // CriticValue's single-column input
  int64_t unsafe_updates_ = 0;  // the policy-delay clock of evolution_actor_on_unsafe
  // concurrent_tiers: the recovery step of a round and its inputs while the worker runs it.
  const Batch* pending_batch_ = nullptr;
  std::span<float> pending_priorities_;
  std::optional<WorkerThread> worker_;  // last member: stopped before the tiers go
};

// SAC and SAC-Lagrangian (TierT = SacTier), CVPO (CvpoTier): squashed-Gaussian actors acting
// alike, each tier with its own update from the safe store. `tier_args` go to TierT's
// constructor between the config and the initialising stream.
template <typename TierT>
class GaussianFamily final : public Algorithm {
 public:
  template <typename... TierArgs>
  GaussianFamily(const proto::AlgorithmConfig& config, const EnvDims& dims, uint64_t seed,
                 TierArgs... tier_args)
      : config_(config),
        dims_(dims),
        init_rng_(seed),
        tier_(dims, config, tier_args..., init_rng_),
        value_input_(dims.state, dims.robots, dims.action, 1) {}

  const EnvDims& dims() const override { return dims_; }
  const proto::AlgorithmConfig& config() const override { return config_; }

  void Act(std::span<const float> obs, std::span<const float> /*triggers*/, bool explore, Rng& rng,
           std::span<float> actions, std::span<Tier> tiers) override {
    for (int i = 0; i < dims_.robots; ++i) {
      tiers[i] = Tier::kEvolution;
      tier_.Policy(i, obs.subspan(static_cast<size_t>(i) * dims_.obs, dims_.obs), explore, rng,
                   actions.subspan(static_cast<size_t>(i) * dims_.action, dims_.action));
    }
  }
  void ExportPolicy(proto::PolicySnapshot* out) const override {
    ExportFields(config_, dims_, policy::ActionRule::kGaussian, out);
    for (int i = 0; i < dims_.robots; ++i) {
      nn::ParametersToProto(tier_.actor(i), out->add_evolution_actors());
    }
  }
  void SyncPolicy(policy::Policy* policy) const override {
    CheckPolicyOf(*policy, dims_, policy::ActionRule::kGaussian, /*recovery=*/false);
    for (int i = 0; i < dims_.robots; ++i) {
      CopyParameters(tier_.actor(i), policy->evolution_actor(i));
    }
  }
  bool RouteToUnsafe(std::span<const float>, std::span<const float>) const override {
    return false;
  }
  bool uses_unsafe_store() const override { return false; }
  void UpdateSafe(const Batch& batch, std::span<float> priorities, Rng& rng) override {
    std::fill(priorities.begin(), priorities.end(), 0.0f);
    tier_.Update(batch, priorities, rng);
  }
  void UpdateUnsafe(const Batch&, std::span<float>, Rng&) override {}
  void OnEpisodeEnd(std::span<const double> robot_costs) override {
    tier_.OnEpisodeEnd(robot_costs);
  }
  float CriticValue(int robot, std::span<const float> state,
                    std::span<const float> actions) override {
    return SingleValue(tier_.critic(robot), state, actions, &value_input_);
  }
  void AppendMetrics(std::vector<Metric>* out) const override { tier_.AppendMetrics(out); }
  absl::Status Save(proto::AlgorithmState* state) const override {
    state->set_algo(config_.algo());
    tier_.Save(state);
    return absl::OkStatus();
  }
  absl::Status Load(const proto::AlgorithmState& state) override {
    UBSRL_RETURN_IF_ERROR(CheckStateAlgorithm(state, config_.algo()));
    return tier_.Load(state);
  }

 private:
  proto::AlgorithmConfig config_;
  EnvDims dims_;
  Rng init_rng_;
  TierT tier_;
  JointInput value_input_;  // CriticValue's single-column input
};

// PPO-Lagrangian and CPO (on_policy_tier.h): the SAC family's acting, learning from whole
// rollouts (Algorithm::UpdateOnPolicy).
class OnPolicyFamily final : public Algorithm {
 public:
  OnPolicyFamily(const proto::AlgorithmConfig& config, const EnvDims& dims, uint64_t seed,
                 OnPolicyMethod method)
      : config_(config), dims_(dims), init_rng_(seed), tier_(dims, config, method, init_rng_) {}

  const EnvDims& dims() const override { return dims_; }
  const proto::AlgorithmConfig& config() const override { return config_; }

  void Act(std::span<const float> obs, std::span<const float> /*triggers*/, bool explore, Rng& rng,
           std::span<float> actions, std::span<Tier> tiers) override {
    for (int i = 0; i < dims_.robots; ++i) {
      tiers[i] = Tier::kEvolution;
      tier_.Policy(i, obs.subspan(static_cast<size_t>(i) * dims_.obs, dims_.obs), explore, rng,
                   actions.subspan(static_cast<size_t>(i) * dims_.action, dims_.action));
    }
  }
  void ExportPolicy(proto::PolicySnapshot* out) const override {
    ExportFields(config_, dims_, policy::ActionRule::kGaussian, out);
    for (int i = 0; i < dims_.robots; ++i) {
      nn::ParametersToProto(tier_.actor(i), out->add_evolution_actors());
    }
  }
  void SyncPolicy(policy::Policy* policy) const override {
    CheckPolicyOf(*policy, dims_, policy::ActionRule::kGaussian, /*recovery=*/false);
    for (int i = 0; i < dims_.robots; ++i) {
      CopyParameters(tier_.actor(i), policy->evolution_actor(i));
    }
  }
  bool RouteToUnsafe(std::span<const float>, std::span<const float>) const override {
    return false;
  }
  bool uses_unsafe_store() const override { return false; }
  bool on_policy() const override { return true; }
  void UpdateSafe(const Batch&, std::span<float>, Rng&) override {
    UBSRL_CHECK(false, "an on-policy algorithm was handed a replay batch");
  }
  void UpdateUnsafe(const Batch&, std::span<float>, Rng&) override {
    UBSRL_CHECK(false, "an on-policy algorithm was handed a replay batch");
  }
  void UpdateOnPolicy(const Rollout& rollout, Rng& rng) override { tier_.Update(rollout, rng); }
  void OnEpisodeEnd(std::span<const double> robot_costs) override {
    tier_.OnEpisodeEnd(robot_costs);
  }
  // No action-value critic: the state value V_i(s) of the joint state (the action is not an
  // input of an on-policy value head).
  float CriticValue(int robot, std::span<const float> state,
                    std::span<const float> /*actions*/) override {
    return tier_.value(robot).Forward(
        nn::ConstMatrixMap(state.data(), static_cast<nn::Index>(state.size()), 1))(0, 0);
  }
  void AppendMetrics(std::vector<Metric>* out) const override { tier_.AppendMetrics(out); }
  absl::Status Save(proto::AlgorithmState* state) const override {
    state->set_algo(config_.algo());
    tier_.Save(state);
    return absl::OkStatus();
  }
  absl::Status Load(const proto::AlgorithmState& state) override {
    UBSRL_RETURN_IF_ERROR(CheckStateAlgorithm(state, config_.algo()));
    return tier_.Load(state);
  }

 private:
  proto::AlgorithmConfig config_;
  EnvDims dims_;
  Rng init_rng_;
  OnPolicyTier tier_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<Algorithm>> MakeAlgorithm(const proto::AlgorithmConfig& config,
                                                         const EnvDims& dims, uint64_t seed,
                                                         bool tier_thread) {
  if (dims.robots < 1 || dims.obs < 1 || dims.state < 1 || dims.action != 2) {
    return absl::InvalidArgumentError(
        absl::StrFormat("env dimensions robots=%d obs=%d state=%d action=%d are not usable",
                        dims.robots, dims.obs, dims.state, dims.action));
  }
  const std::string& a = config.algo();
  const bool t = tier_thread;
  if (a == "ubsrl") return std::make_unique<Td3Family>(config, dims, true, true, false, seed, t);
  if (a == "simplified_ubsrl") {
    return std::make_unique<Td3Family>(config, dims, false, true, false, seed, t);
  }
  if (a == "td3") return std::make_unique<Td3Family>(config, dims, true, false, false, seed, t);
  if (a == "td3_lag") return std::make_unique<Td3Family>(config, dims, true, false, true, seed, t);
  if (a == "sac") return std::make_unique<GaussianFamily<SacTier>>(config, dims, seed, false);
  if (a == "sac_lag") return std::make_unique<GaussianFamily<SacTier>>(config, dims, seed, true);
  if (a == "ppo_lag")
    return std::make_unique<OnPolicyFamily>(config, dims, seed, OnPolicyMethod::kPpoLag);
  if (a == "cpo") return std::make_unique<OnPolicyFamily>(config, dims, seed, OnPolicyMethod::kCpo);
  if (a == "cvpo") return std::make_unique<GaussianFamily<CvpoTier>>(config, dims, seed);
  return absl::InvalidArgumentError(absl::StrFormat(
      "algorithm.algo: unknown algorithm '%s'; known: ubsrl, simplified_ubsrl, td3, td3_lag, "
      "sac, sac_lag, ppo_lag, cpo, cvpo",
      a));
}

}  // namespace ubsrl::algo
