#include "common/policy/policy.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/check.h"
#include "common/nn/serialization.h"
#include "common/policy/squashed_gaussian.h"
#include "common/status.h"

namespace ubsrl::policy {
namespace {

constexpr std::string_view kDeterministicName = "deterministic", kGaussianName = "gaussian";

absl::StatusOr<ActionRule> ParseRule(const std::string& name) {
  if (name == kDeterministicName) return ActionRule::kDeterministic;
  if (name == kGaussianName) return ActionRule::kGaussian;
  return absl::InvalidArgumentError(absl::StrFormat("action_rule: expected '%s' or '%s', got '%s'",
                                                    kDeterministicName, kGaussianName, name));
}

absl::Status CheckAtLeastOne(std::string_view field, int value) {
  if (value >= 1) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrFormat("%s: must be >= 1, got %d", field, value));
}

// The snapshot's fields other than the networks' parameters: the rule, the sizes, the
// trigger and noise, and how many actors of each tier it holds.
absl::Status CheckFields(const proto::PolicySnapshot& s) {
  UBSRL_RETURN_IF_ERROR(ParseRule(s.action_rule()).status());
  UBSRL_RETURN_IF_ERROR(CheckAtLeastOne("robots", s.robots()));
  UBSRL_RETURN_IF_ERROR(CheckAtLeastOne("obs_dim", s.obs_dim()));
  UBSRL_RETURN_IF_ERROR(CheckAtLeastOne("action_dim", s.action_dim()));
  if (!std::isfinite(s.trigger_threshold())) {
    return absl::InvalidArgumentError(
        absl::StrFormat("trigger_threshold: must be finite, got %g", s.trigger_threshold()));
  }
  if (!std::isfinite(s.exploration_noise()) || s.exploration_noise() < 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "exploration_noise: must be finite and >= 0, got %g", s.exploration_noise()));
  }
  if (s.evolution_actors_size() != s.robots()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("evolution_actors: expected %d (one per robot), got %d", s.robots(),
                        s.evolution_actors_size()));
  }
  if (s.recovery_actors_size() != 0 && s.recovery_actors_size() != s.robots()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("recovery_actors: expected none or %d (one per robot), got %d", s.robots(),
                        s.recovery_actors_size()));
  }
  return absl::OkStatus();
}

// Robot i's actor of a snapshot, built and checked against the rule: obs_dim inputs, and
// either action_dim tanh outputs (deterministic) or a linear [mean, log-std head] of 2 *
// action_dim (gaussian, squashed by the rule).
absl::StatusOr<std::unique_ptr<nn::Mlp>> BuildActor(const proto::PolicySnapshot& s, ActionRule rule,
                                                    const proto::NetworkParameters& params,
                                                    int max_envs) {
  UBSRL_ASSIGN_OR_RETURN(nn::Mlp net, nn::MlpFromProto(params, max_envs));
  const bool gaussian = rule == ActionRule::kGaussian;
  const int outputs = gaussian ? 2 * s.action_dim() : s.action_dim();
  const nn::Activation output = gaussian ? nn::Activation::kIdentity : nn::Activation::kTanh;
  if (net.input_size() != s.obs_dim()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("expected %d inputs (obs_dim), got %d", s.obs_dim(), net.input_size()));
  }
  if (net.output_size() != outputs) {
    return absl::InvalidArgumentError(absl::StrFormat("expected %d outputs (%s action_dim), got %d",
                                                      outputs, gaussian ? "2 *" : "",
                                                      net.output_size()));
  }
  if (net.output_activation() != output) {
    return absl::InvalidArgumentError(
        absl::StrFormat("output_activation: the %s rule needs '%s', got '%s'", s.action_rule(),
                        nn::ActivationName(output), nn::ActivationName(net.output_activation())));
  }
  return std::make_unique<nn::Mlp>(std::move(net));
}

absl::Status BuildActors(const proto::PolicySnapshot& s, ActionRule rule, bool recovery,
                         int max_envs, std::vector<std::unique_ptr<nn::Mlp>>* out) {
  const auto& actors = recovery ? s.recovery_actors() : s.evolution_actors();
  const char* field = recovery ? "recovery_actors" : "evolution_actors";
  for (int i = 0; i < actors.size(); ++i) {
    auto net = BuildActor(s, rule, actors[i], max_envs);
    if (!net.ok()) return WithContext(absl::StrCat(field, "[", i, "]"), net.status());
    out->push_back(std::move(*net));
  }
  return absl::OkStatus();
}

}  // namespace

std::string_view ActionRuleName(ActionRule rule) {
  return rule == ActionRule::kGaussian ? kGaussianName : kDeterministicName;
}

absl::StatusOr<std::unique_ptr<Policy>> Policy::Create(const proto::PolicySnapshot& snapshot,
                                                       int max_envs) {
  if (max_envs < 1) {
    return absl::InvalidArgumentError(absl::StrFormat("max_envs: must be >= 1, got %d", max_envs));
  }
  UBSRL_RETURN_IF_ERROR(CheckFields(snapshot));
  std::unique_ptr<Policy> p(new Policy());
  UBSRL_ASSIGN_OR_RETURN(p->rule_, ParseRule(snapshot.action_rule()));
  UBSRL_RETURN_IF_ERROR(BuildActors(snapshot, p->rule_, false, max_envs, &p->evolution_));
  UBSRL_RETURN_IF_ERROR(BuildActors(snapshot, p->rule_, true, max_envs, &p->recovery_));
  p->dims_ = {.robots = snapshot.robots(),
              .obs = snapshot.obs_dim(),
              .state = 0,
              .action = snapshot.action_dim()};
  p->threshold_ = snapshot.trigger_threshold();
  p->noise_ = snapshot.exploration_noise();
  p->max_envs_ = max_envs;
  p->version_ = snapshot.version();
  for (const auto* tier : {&p->evolution_, &p->recovery_}) {
    for (const auto& net : *tier) {
      p->staging_.emplace_back(net->sizes(), net->hidden_activation(), net->output_activation());
    }
  }
  const int outputs = p->evolution_.front()->output_size();
  p->in_.resize(p->dims_.obs, max_envs);
  p->out_.resize(outputs, static_cast<nn::Index>(max_envs) * p->dims_.robots);
  p->columns_.resize(max_envs);
  return p;
}

absl::Status Policy::Load(const proto::PolicySnapshot& snapshot) {
  UBSRL_RETURN_IF_ERROR(CheckFields(snapshot));
  if (snapshot.action_rule() != ActionRuleName(rule_) || snapshot.robots() != dims_.robots ||
      snapshot.obs_dim() != dims_.obs || snapshot.action_dim() != dims_.action ||
      (snapshot.recovery_actors_size() > 0) != has_recovery_tier()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "snapshot of another shape: %s, %d robot(s), obs_dim %d, action_dim %d, %s recovery "
        "tier; this policy is %s, %d, %d, %d, %s",
        snapshot.action_rule(), snapshot.robots(), snapshot.obs_dim(), snapshot.action_dim(),
        snapshot.recovery_actors_size() > 0 ? "a" : "no", ActionRuleName(rule_), dims_.robots,
        dims_.obs, dims_.action, has_recovery_tier() ? "a" : "no"));
  }
  // Every network into its staging copy first (LoadParameters checks the architecture and
  // finiteness), so a bad one leaves the live networks untouched.
  for (int n = 0; n < static_cast<int>(staging_.size()); ++n) {
    const bool recovery = n >= dims_.robots;
    const int i = recovery ? n - dims_.robots : n;
    const proto::NetworkParameters& params =
        recovery ? snapshot.recovery_actors(i) : snapshot.evolution_actors(i);
    if (absl::Status s = nn::LoadParameters(params, &staging_[n]); !s.ok()) {
      return WithContext(absl::StrCat(recovery ? "recovery_actors[" : "evolution_actors[", i, "]"),
                         s);
    }
  }
  for (int n = 0; n < static_cast<int>(staging_.size()); ++n) {
    nn::Mlp& live = n < dims_.robots ? *evolution_[n] : *recovery_[n - dims_.robots];
    live.parameters() = staging_[n].parameters();
  }
  threshold_ = snapshot.trigger_threshold();
  noise_ = snapshot.exploration_noise();
  version_ = snapshot.version();
  return absl::OkStatus();
}

void Policy::ForwardTier(int robot, algo::Tier tier, nn::Mlp& net, int k,
                         std::span<const float> obs, std::span<const algo::Tier> tiers) {
  const int robots = dims_.robots, o = dims_.obs;
  int n = 0;
  for (int e = 0; e < k; ++e) {
    const size_t slot = static_cast<size_t>(e) * robots + robot;
    if (tiers[slot] != tier) continue;
    in_.col(n) = nn::ConstVectorMap(obs.data() + slot * o, o);
    columns_[n++] = e;
  }
  if (n == 0) return;
  const nn::ConstMatrixMap y = net.Forward(in_.leftCols(n));
  for (int c = 0; c < n; ++c) {
    out_.col(static_cast<nn::Index>(columns_[c]) * robots + robot) = y.col(c);
  }
}

void Policy::Act(std::span<const float> obs, std::span<const float> triggers, bool explore,
                 Rng& rng, std::span<float> actions, std::span<algo::Tier> tiers) {
  const int robots = dims_.robots, a_dim = dims_.action;
  const size_t per_env = static_cast<size_t>(robots) * dims_.obs;
  const int k = static_cast<int>(obs.size() / per_env);
  UBSRL_CHECK(k >= 1 && k <= max_envs_ && obs.size() == k * per_env,
              "Policy::Act: obs is not K * robots * obs_dim floats with 1 <= K <= max_envs");
  const size_t slots = static_cast<size_t>(k) * robots;
  UBSRL_CHECK(triggers.size() == slots && tiers.size() == slots && actions.size() == slots * a_dim,
              "Policy::Act: triggers, tiers or actions do not match K * robots");
  // Paper Def. 1/2: in danger (e_i >= m) -> recovery actor, else evolution actor.
  for (size_t s = 0; s < slots; ++s) {
    tiers[s] = has_recovery_tier() && triggers[s] >= threshold_ ? algo::Tier::kRecovery
                                                                : algo::Tier::kEvolution;
  }
  for (int i = 0; i < robots; ++i) {
    ForwardTier(i, algo::Tier::kEvolution, *evolution_[i], k, obs, tiers);
    if (has_recovery_tier()) ForwardTier(i, algo::Tier::kRecovery, *recovery_[i], k, obs, tiers);
  }
  // The rule and its noise, env-major, then robot, then component (Algorithm::Act's draws).
  for (size_t s = 0; s < slots; ++s) {
    const auto out = out_.col(static_cast<nn::Index>(s));
    float* a = actions.data() + s * a_dim;
    for (int j = 0; j < a_dim; ++j) {
      if (rule_ == ActionRule::kDeterministic) {
        a[j] = explore ? std::clamp(out(j) + static_cast<float>(noise_ * rng.Normal()), -1.0f, 1.0f)
                       : out(j);
      } else {
        const float u =
            explore ? out(j) + std::exp(LogStd(out(a_dim + j))) * static_cast<float>(rng.Normal())
                    : out(j);
        a[j] = std::tanh(u);
      }
    }
  }
}

}  // namespace ubsrl::policy
