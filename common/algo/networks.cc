#include "common/algo/networks.h"

#include <cmath>

#include "absl/strings/str_format.h"
#include "common/check.h"
#include "common/nn/grad_clip.h"
#include "common/nn/init.h"
#include "common/nn/serialization.h"
#include "common/policy/squashed_gaussian.h"

namespace ubsrl::algo {

std::vector<int> HiddenWidths(const proto::NetworkConfig& config) {
  if (config.hidden_size() == 0) return {256, 256};
  return {config.hidden().begin(), config.hidden().end()};
}

nn::Mlp MakeNet(int in, const proto::NetworkConfig& config, int out, nn::Activation output,
                int max_batch, Rng& rng) {
  std::vector<int> sizes = {in};
  for (int h : HiddenWidths(config)) sizes.push_back(h);
  sizes.push_back(out);
  const std::optional<nn::Activation> hidden = nn::ParseActivation(config.activation());
  UBSRL_CHECK(hidden.has_value(), "network activation is not validated");
  nn::Mlp net(sizes, *hidden, output, max_batch);
  nn::InitUniformFanIn(&rng, &net);
  return net;
}

SoftActorCriticNets::SoftActorCriticNets(int obs, int joint, int action,
                                         const proto::AlgorithmConfig& c, int max_batch, Rng& rng)
    : actor(MakeNet(obs, c.actor(), 2 * action, nn::Activation::kIdentity, max_batch, rng)),
      q1(MakeNet(joint, c.critic(), 1, nn::Activation::kIdentity, max_batch, rng)),
      q2(MakeNet(joint, c.critic(), 1, nn::Activation::kIdentity, max_batch, rng)),
      q1_target(q1),
      q2_target(q2),
      qc(MakeNet(joint, c.critic(), 1, nn::Activation::kIdentity, max_batch, rng)),
      qc_target(qc),
      actor_opt(nn::ParameterSet{&actor}, {.learning_rate = static_cast<float>(c.actor_lr())}),
      critic_opt(nn::ParameterSet{&q1, &q2}, {.learning_rate = static_cast<float>(c.critic_lr())}),
      cost_opt(nn::ParameterSet{&qc}, {.learning_rate = static_cast<float>(c.critic_lr())}) {}

void ActSquashedGaussian(nn::Mlp& actor, std::span<const float> obs, bool sample, Rng& rng,
                         std::span<float> action) {
  const int a = static_cast<int>(action.size());
  auto out = actor.Forward(nn::ConstMatrixMap(obs.data(), static_cast<nn::Index>(obs.size()), 1));
  for (int j = 0; j < a; ++j) {
    const float u = sample ? out(j, 0) + std::exp(policy::LogStd(out(a + j, 0))) *
                                             static_cast<float>(rng.Normal())
                           : out(j, 0);
    action[j] = std::tanh(u);
  }
}

absl::Status CheckStateAlgorithm(const proto::AlgorithmState& state, const std::string& algo) {
  if (state.algo() == algo) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrFormat("checkpoint is of algorithm '%s', not '%s'", state.algo(), algo));
}

std::optional<nn::Precision> PrecisionNamed(std::string_view name) {
  if (name == "fp32") return nn::Precision::kFp32;
  if (name == "bf16") return nn::Precision::kBf16;
  return std::nullopt;
}

void SetPrecision(const proto::AlgorithmConfig& config, const CheckpointParts& parts) {
  const std::optional<nn::Precision> p = PrecisionNamed(config.precision());
  UBSRL_CHECK(p.has_value(), "algorithm.precision is not validated");
  for (const auto& [name, net] : parts.networks) net->set_precision(*p);
}

float ClippedStep(nn::Adam& optimizer, float max_norm) {
  const nn::ParameterSet& set = optimizer.parameters();
  float norm = set.GradNorm();
  if (max_norm > 0) norm = nn::ClipGradNorm(set, max_norm);
  if (std::isfinite(norm)) optimizer.Step();
  set.ZeroGrad();
  return norm;
}

JointInput::JointInput(int state_dim, int robots, int action_dim, int max_batch)
    : state_dim_(state_dim),
      action_dim_(action_dim),
      rows_(state_dim + robots * action_dim),
      data_(rows_, max_batch) {}

void JointInput::SetState(const nn::ConstMatrixRef& state) {
  batch_ = static_cast<int>(state.cols());
  data_.topLeftCorner(state_dim_, batch_) = state;
}

void JointInput::SetActions(const nn::ConstMatrixRef& actions) {
  data_.block(state_dim_, 0, rows_ - state_dim_, batch_) = actions;
}

void JointInput::SetAction(int robot, const nn::ConstMatrixRef& a) {
  data_.block(action_row(robot), 0, action_dim_, batch_) = a;
}

void SaveNetwork(const std::string& name, const nn::Mlp& net, proto::AlgorithmState* state) {
  proto::NamedNetwork* n = state->add_networks();
  n->set_name(name);
  nn::ParametersToProto(net, n->mutable_parameters());
}

void SaveOptimizer(const std::string& name, const nn::Adam& adam, proto::AlgorithmState* state) {
  proto::NamedOptimizer* o = state->add_optimizers();
  o->set_name(name);
  nn::AdamStateToProto(adam, o->mutable_state());
}

void SaveScalar(const std::string& name, double value, proto::AlgorithmState* state) {
  proto::NamedScalar* s = state->add_scalars();
  s->set_name(name);
  s->set_value(value);
}

absl::Status LoadNetwork(const proto::AlgorithmState& state, const std::string& name,
                         nn::Mlp* net) {
  for (const proto::NamedNetwork& n : state.networks()) {
    if (n.name() != name) continue;
    absl::Status s = nn::LoadParameters(n.parameters(), net);
    if (!s.ok()) {
      return absl::InvalidArgumentError(absl::StrFormat("network '%s': %s", name, s.message()));
    }
    return absl::OkStatus();
  }
  return absl::InvalidArgumentError(absl::StrFormat("checkpoint has no network '%s'", name));
}

absl::Status LoadOptimizer(const proto::AlgorithmState& state, const std::string& name,
                           nn::Adam* adam) {
  for (const proto::NamedOptimizer& o : state.optimizers()) {
    if (o.name() != name) continue;
    absl::Status s = nn::LoadAdamState(o.state(), adam);
    if (!s.ok()) {
      return absl::InvalidArgumentError(absl::StrFormat("optimizer '%s': %s", name, s.message()));
    }
    return absl::OkStatus();
  }
  return absl::InvalidArgumentError(absl::StrFormat("checkpoint has no optimizer '%s'", name));
}

absl::Status LoadScalar(const proto::AlgorithmState& state, const std::string& name,
                        double* value) {
  for (const proto::NamedScalar& s : state.scalars()) {
    if (s.name() == name) {
      *value = s.value();
      return absl::OkStatus();
    }
  }
  return absl::InvalidArgumentError(absl::StrFormat("checkpoint has no value '%s'", name));
}

void SaveParts(const CheckpointParts& parts, proto::AlgorithmState* state) {
  for (const auto& [name, net] : parts.networks) SaveNetwork(name, *net, state);
  for (const auto& [name, adam] : parts.optimizers) SaveOptimizer(name, *adam, state);
  for (const auto& [name, value] : parts.scalars) SaveScalar(name, *value, state);
}

absl::Status LoadParts(const proto::AlgorithmState& state, const CheckpointParts& parts) {
  for (const auto& [name, net] : parts.networks) {
    if (absl::Status s = LoadNetwork(state, name, net); !s.ok()) return s;
  }
  for (const auto& [name, adam] : parts.optimizers) {
    if (absl::Status s = LoadOptimizer(state, name, adam); !s.ok()) return s;
  }
  for (const auto& [name, value] : parts.scalars) {
    if (absl::Status s = LoadScalar(state, name, value); !s.ok()) return s;
  }
  return absl::OkStatus();
}

}  // namespace ubsrl::algo
