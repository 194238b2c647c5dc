#include "common/algo/on_policy_family.h"

#include "absl/strings/str_format.h"
#include "common/check.h"
#include "common/nn/serialization.h"
#include "common/status.h"

namespace ubsrl::algo {
namespace {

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
    out->Clear();
    out->set_action_rule(std::string(policy::ActionRuleName(policy::ActionRule::kGaussian)));
    out->set_robots(dims_.robots);
    out->set_obs_dim(dims_.obs);
    out->set_action_dim(dims_.action);
    out->set_trigger_threshold(config_.trigger_threshold());
    out->set_exploration_noise(config_.exploration_noise());
    for (int i = 0; i < dims_.robots; ++i) {
      nn::ParametersToProto(tier_.actor(i), out->add_evolution_actors());
    }
  }
  void SyncPolicy(policy::Policy* policy) const override {
    UBSRL_CHECK(policy->action_rule() == policy::ActionRule::kGaussian &&
                    policy->dims().robots == dims_.robots && !policy->has_recovery_tier(),
                "SyncPolicy: the policy was not made from this algorithm's ExportPolicy()");
    for (int i = 0; i < dims_.robots; ++i) {
      UBSRL_CHECK(tier_.actor(i).SameArchitecture(policy->evolution_actor(i)),
                  "SyncPolicy: an actor of another architecture");
      policy->evolution_actor(i).parameters() = tier_.actor(i).parameters();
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

std::unique_ptr<Algorithm> MakeOnPolicyAlgorithm(const proto::AlgorithmConfig& config,
                                                 const EnvDims& dims, uint64_t seed,
                                                 OnPolicyMethod method) {
  return std::make_unique<OnPolicyFamily>(config, dims, seed, method);
}

}  // namespace ubsrl::algo
