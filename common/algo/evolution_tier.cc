#include "common/algo/evolution_tier.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/algo/lagrangian.h"
#include "common/check.h"
#include "common/nn/loss.h"
#include "common/nn/target_update.h"
#include "common/status.h"

namespace ubsrl::algo {
namespace {

std::span<const float> Span(const nn::ConstMatrixMap& m) {
  return {m.data(), static_cast<size_t>(m.size())};
}

}  // namespace

EvolutionTier::RobotNets::RobotNets(int obs, int joint, const proto::AlgorithmConfig& c,
                                    int max_batch, Rng& rng)
    : actor(MakeNet(obs, c.actor(), 2, nn::Activation::kTanh, max_batch, rng)),
      actor_target(actor),
      q1(MakeNet(joint, c.critic(), 1, nn::Activation::kIdentity, max_batch, rng)),
      q2(MakeNet(joint, c.critic(), 1, nn::Activation::kIdentity, max_batch, rng)),
      q1_target(q1),
      q2_target(q2),
      qc(MakeNet(joint, c.critic(), 1, nn::Activation::kIdentity, max_batch, rng)),
      qc_target(qc),
      actor_opt(nn::ParameterSet{&actor}, {.learning_rate = static_cast<float>(c.actor_lr())}),
      critic_opt(nn::ParameterSet{&q1, &q2}, {.learning_rate = static_cast<float>(c.critic_lr())}),
      cost_opt(nn::ParameterSet{&qc}, {.learning_rate = static_cast<float>(c.critic_lr())}) {}

EvolutionTier::EvolutionTier(const EnvDims& dims, const proto::AlgorithmConfig& config, bool twin,
                             bool cost_critic, Rng& init_rng)
    : dims_(dims),
      config_(config),
      twin_(twin),
      cost_critic_(cost_critic),
      in_(dims.state, dims.robots, dims.action, config.batch_size()),
      next_in_(dims.state, dims.robots, dims.action, config.batch_size()),
      target_(1, config.batch_size()),
      grad_(1, config.batch_size()),
      td_(1, config.batch_size()),
      dy_(1, config.batch_size()),
      action_grad_(dims.action, config.batch_size()),
      mask_(dims.robots, config.batch_size()),
      multiplier_(config) {
  const int joint = dims.state + dims.robots * dims.action;
  for (int i = 0; i < dims.robots; ++i) {
    nets_.push_back(
        std::make_unique<RobotNets>(dims.obs, joint, config, config.batch_size(), init_rng));
    RobotNets& r = *nets_.back();
    const std::string p = absl::StrCat("evolution.", i, ".");
    parts_.networks.insert(parts_.networks.end(), {{p + "actor", &r.actor},
                                                   {p + "actor_target", &r.actor_target},
                                                   {p + "q1", &r.q1},
                                                   {p + "q1_target", &r.q1_target},
                                                   {p + "q2", &r.q2},
                                                   {p + "q2_target", &r.q2_target}});
    parts_.optimizers.insert(parts_.optimizers.end(),
                             {{p + "actor_opt", &r.actor_opt}, {p + "critic_opt", &r.critic_opt}});
    if (cost_critic_) {
      parts_.networks.insert(parts_.networks.end(),
                             {{p + "qc", &r.qc}, {p + "qc_target", &r.qc_target}});
      parts_.optimizers.push_back({p + "cost_opt", &r.cost_opt});
    }
  }
  multiplier_.AddTo("evolution.lagrange", cost_critic_, &parts_);
  SetPrecision(config, parts_);
}

void EvolutionTier::Step(nn::Adam& optimizer) {
  if (apply_) ClippedStep(optimizer, static_cast<float>(config_.max_grad_norm()));
}

void EvolutionTier::Policy(int robot, std::span<const float> obs, std::span<float> action) {
  auto a = nets_[robot]->actor.Forward(nn::ConstMatrixMap(obs.data(), dims_.obs, 1));
  for (int j = 0; j < dims_.action; ++j) action[j] = a(j, 0);
}

void EvolutionTier::UpdateCritics(const Batch& batch, std::span<float> priorities, Rng& rng) {
  const int n = batch.size();
  const float gamma = static_cast<float>(config_.gamma());
  const float reward_scale = static_cast<float>(config_.reward_scale());
  const float sigma = static_cast<float>(config_.policy_noise());
  const float clip = static_cast<float>(config_.noise_clip());
  // Target policy smoothing (Eq. 13) for the joint next action.
  next_in_.SetState(batch.next_state());
  for (int k = 0; k < dims_.robots; ++k) {
    auto target_action = nets_[k]->actor_target.Forward(batch.next_obs(k));
    auto block = next_in_.action(k);
    block = target_action;
    if (!rho_targets_.empty()) {
      // The tier that acts at s': rho_k' where robot k is in danger (e'_k >= m).
      auto next_trigger = batch.next_trigger(k);
      if ((next_trigger.array() >= threshold_).any()) {
        auto recovery = rho_targets_[k].Forward(batch.next_obs(k));
        for (int b = 0; b < n; ++b) {
          if (next_trigger(b) >= threshold_) block.col(b) = recovery.col(b);
        }
      }
    }
    for (int b = 0; b < n; ++b) {
      for (int j = 0; j < dims_.action; ++j) {
        const float noise = std::clamp(static_cast<float>(sigma * rng.Normal()), -clip, clip);
        block(j, b) = std::clamp(block(j, b) + noise, -1.0f, 1.0f);
      }
    }
  }
  in_.SetState(batch.state());
  in_.SetActions(batch.actions());
  std::span<const float> weights(batch.weights.data(), n);
  std::span<float> grad(grad_.data(), n), td(td_.data(), n), target(target_.data(), n);
  double critic_loss = 0, cost_loss = 0, q_sum = 0;
  for (int i = 0; i < dims_.robots; ++i) {
    RobotNets& r = *nets_[i];
    // y_i = r_i + gamma (1 - d) min_j Q_i^j'(s', a~')  (Eq. 12).
    auto q1t = r.q1_target.Forward(next_in_.view());
    for (int b = 0; b < n; ++b) target[b] = q1t(0, b);
    if (twin_) {
      auto q2t = r.q2_target.Forward(next_in_.view());
      for (int b = 0; b < n; ++b) target[b] = std::min(target[b], q2t(0, b));
    }
    auto reward = batch.reward(i);
    auto done = batch.done();
    for (int b = 0; b < n; ++b) {
      target[b] = reward_scale * reward(b) + gamma * (1.0f - done(b)) * target[b];
    }
    // Importance-weighted MSE (Eq. 20) for each critic.
    auto q1 = r.q1.Forward(in_.view());
    for (int b = 0; b < n; ++b) q_sum += q1(0, b);
    critic_loss += nn::WeightedMse(Span(q1), target, weights, grad, td);
    for (int b = 0; b < n; ++b) priorities[b] += std::abs(td[b]) / dims_.robots;
    r.q1.Backward(nn::ConstMatrixMap(grad_.data(), 1, n), nn::Backprop::kParametersOnly);
    if (twin_) {
      auto q2 = r.q2.Forward(in_.view());
      critic_loss += nn::WeightedMse(Span(q2), target, weights, grad, td);
      r.q2.Backward(nn::ConstMatrixMap(grad_.data(), 1, n), nn::Backprop::kParametersOnly);
    }
    Step(r.critic_opt);
    if (cost_critic_) {
      cost_loss += FitCostCritic(batch, i, static_cast<float>(config_.gamma_cost_lag()), in_,
                                 next_in_, &r.qc, &r.qc_target, target, grad, td);
      Step(r.cost_opt);
    }
  }
  critic_loss_ = critic_loss / dims_.robots;
  cost_loss_ = cost_loss / dims_.robots;
  q_mean_ = q_sum / (static_cast<double>(n) * dims_.robots);
}

void EvolutionTier::UpdateActorsWhereSafe(const Batch& batch, float threshold) {
  const int n = batch.size();
  for (int i = 0; i < dims_.robots; ++i) {
    auto trigger = batch.trigger(i);
    for (int b = 0; b < n; ++b) mask_(i, b) = trigger(b) < threshold ? 1.0f : 0.0f;
  }
  ActorSteps(batch, /*masked=*/true);
}

void EvolutionTier::UpdateActors(const Batch& batch) {
  ActorSteps(batch, /*masked=*/false);
  if (!apply_) return;
  const float tau = static_cast<float>(config_.tau());
  for (auto& r : nets_) {
    nn::SoftUpdate(r->actor, tau, &r->actor_target);
    nn::SoftUpdate(r->q1, tau, &r->q1_target);
    if (twin_) nn::SoftUpdate(r->q2, tau, &r->q2_target);
    if (cost_critic_) nn::SoftUpdate(r->qc, tau, &r->qc_target);
  }
}

void EvolutionTier::ActorSteps(const Batch& batch, bool masked) {
  const int n = batch.size();
  const double lambda = cost_critic_ ? multiplier_.value() : 0.0;
  const float scale = 1.0f / static_cast<float>(1.0 + lambda);
  double actor_loss = 0;
  in_.SetState(batch.state());
  for (int i = 0; i < dims_.robots; ++i) {
    RobotNets& r = *nets_[i];
    // The samples where mu_i acts: all, or those masked in.
    const float acting = masked ? mask_.row(i).leftCols(n).sum() : static_cast<float>(n);
    if (acting == 0.0f) continue;
    auto a = r.actor.Forward(batch.obs(i));
    in_.SetActions(batch.actions());
    in_.action(i) = a;
    // Ascend Q_i^1(s, a_1..mu_i(o_i)..a_I) (Eq. 10): dLoss/dQ = -1/B per sample.
    auto q = r.q1.Forward(in_.view());
    for (int b = 0; b < n; ++b) {
      const float w = masked ? mask_(i, b) : 1.0f;
      actor_loss -= w * q(0, b) / acting;
      dy_(0, b) = -scale * w / acting;
    }
    auto dx = r.q1.Backward(nn::ConstMatrixMap(dy_.data(), 1, n), nn::Backprop::kInputOnly);
    action_grad_.leftCols(n) = dx.middleRows(in_.action_row(i), dims_.action);
    if (cost_critic_) {
      // OmniSafe's Lagrangian actor: (-Q_r + lambda Q_c) / (1 + lambda). (Never masked:
      // the Lagrangian variants have no unsafe store.)
      AddCostActionGradient(&r.qc, in_, i, dims_.action, n,
                            static_cast<float>(lambda) * scale / static_cast<float>(n), &dy_,
                            &action_grad_);
    }
    r.actor.Backward(nn::ConstMatrixMap(action_grad_.data(), dims_.action, n),
                     nn::Backprop::kParametersOnly);
    Step(r.actor_opt);
  }
  if (!masked) actor_loss_ = actor_loss / dims_.robots;
}

void EvolutionTier::Update(const Batch& batch, std::span<float> priorities, Rng& rng) {
  UpdateCritics(batch, priorities, rng);
  // The delay counts Update() calls only: critic fits on U_D batches (UBSRL's
  // critic_unsafe_fraction) interleave with these and must not shift the phase (they did,
  // and with fraction 1 the actors were never updated).
  if (apply_) ++safe_updates_;
  if (safe_updates_ % config_.policy_delay() == 0) UpdateActors(batch);
  // TD3-Lag: OmniSafe steps the multiplier after each update (td3_lag.py _update).
  if (cost_critic_ && apply_) multiplier_.Step();
}

void EvolutionTier::SetRecoveryTargets(const std::vector<const nn::Mlp*>& rho_targets,
                                       float threshold) {
  UBSRL_CHECK(rho_targets.size() == nets_.size(), "one recovery target actor per robot");
  rho_sources_ = rho_targets;
  rho_targets_.clear();
  for (const nn::Mlp* source : rho_sources_) rho_targets_.push_back(*source);
  threshold_ = threshold;
}

void EvolutionTier::SyncRecoveryTargets() {
  for (size_t k = 0; k < rho_sources_.size(); ++k)
    nn::HardUpdate(*rho_sources_[k], &rho_targets_[k]);
}

void EvolutionTier::OnEpisodeEnd(std::span<const double> robot_costs) {
  if (cost_critic_) multiplier_.RecordEpisode(robot_costs);
}

void EvolutionTier::AppendMetrics(std::vector<Metric>* out) const {
  out->push_back({"critic_loss", critic_loss_});
  out->push_back({"actor_loss", actor_loss_});
  out->push_back({"q_mean", q_mean_});
  if (cost_critic_) {
    out->push_back({"cost_critic_loss", cost_loss_});
    out->push_back({"lagrange", multiplier_.value()});
  }
}

void EvolutionTier::Save(proto::AlgorithmState* state) const {
  SaveParts(parts_, state);
  SaveScalar("evolution.safe_updates", static_cast<double>(safe_updates_), state);
}

absl::Status EvolutionTier::Load(const proto::AlgorithmState& state) {
  UBSRL_RETURN_IF_ERROR(LoadParts(state, parts_));
  double updates = 0;
  UBSRL_RETURN_IF_ERROR(LoadScalar(state, "evolution.safe_updates", &updates));
  safe_updates_ = static_cast<int64_t>(updates);
  return absl::OkStatus();
}

}  // namespace ubsrl::algo
