#include "common/algo/sac_tier.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "common/algo/lagrangian.h"
#include "common/nn/loss.h"
#include "common/nn/target_update.h"
#include "common/policy/squashed_gaussian.h"
#include "common/status.h"

namespace ubsrl::algo {
namespace {

using policy::LogStd;
using policy::LogStdSlope;

constexpr float kSquashEps = 1e-6f;

std::span<const float> Span(const nn::ConstMatrixMap& m) {
  return {m.data(), static_cast<size_t>(m.size())};
}

}  // namespace

SacTier::SacTier(const EnvDims& dims, const proto::AlgorithmConfig& config, bool cost_critic,
                 Rng& init_rng)
    : dims_(dims),
      config_(config),
      cost_critic_(cost_critic),
      in_(dims.state, dims.robots, dims.action, config.batch_size()),
      next_in_(dims.state, dims.robots, dims.action, config.batch_size()),
      a_(dims.action, config.batch_size()),
      logp_(dims.robots, config.batch_size()),
      eps_(dims.action, config.batch_size()),
      target_(1, config.batch_size()),
      grad_(1, config.batch_size()),
      td_(1, config.batch_size()),
      dy_(1, config.batch_size()),
      action_grad_(dims.action, config.batch_size()),
      out_grad_(2 * dims.action, config.batch_size()),
      log_alpha_(std::log(config.sac_alpha_init())),
      target_entropy_(std::isnan(config.sac_target_entropy()) ? -dims.action
                                                              : config.sac_target_entropy()),
      multiplier_(config) {
  const int joint = dims.state + dims.robots * dims.action;
  for (int i = 0; i < dims.robots; ++i) {
    nets_.push_back(std::make_unique<RobotNets>(dims.obs, joint, dims.action, config,
                                                config.batch_size(), init_rng));
    RobotNets& r = *nets_.back();
    const std::string p = absl::StrCat("sac.", i, ".");
    parts_.networks.insert(parts_.networks.end(), {{p + "actor", &r.actor},
                                                   {p + "q1", &r.q1},
                                                   {p + "q2", &r.q2},
                                                   {p + "q1_target", &r.q1_target},
                                                   {p + "q2_target", &r.q2_target}});
    parts_.optimizers.insert(parts_.optimizers.end(),
                             {{p + "actor_opt", &r.actor_opt}, {p + "critic_opt", &r.critic_opt}});
    if (cost_critic_) {
      parts_.networks.insert(parts_.networks.end(),
                             {{p + "qc", &r.qc}, {p + "qc_target", &r.qc_target}});
      parts_.optimizers.push_back({p + "cost_opt", &r.cost_opt});
    }
  }
  parts_.scalars.push_back({"sac.log_alpha", &log_alpha_});
  multiplier_.AddTo("sac.lagrange", cost_critic_, &parts_);
  SetPrecision(config, parts_);
}

void SacTier::Sample(const nn::ConstMatrixMap& out, int n, Rng& rng, nn::Matrix* a,
                     nn::Matrix* logp, int logp_row, nn::Matrix* eps) const {
  const int A = dims_.action;
  const float half_log_2pi = 0.5f * std::log(2.0f * std::numbers::pi_v<float>);
  for (int b = 0; b < n; ++b) {
    float lp = 0;
    for (int j = 0; j < A; ++j) {
      const float e = static_cast<float>(rng.Normal());
      const float ls = LogStd(out(A + j, b));
      const float act = std::tanh(out(j, b) + std::exp(ls) * e);
      (*eps)(j, b) = e;
      (*a)(j, b) = act;
      lp += -0.5f * e * e - ls - half_log_2pi - std::log(1.0f - act * act + kSquashEps);
    }
    (*logp)(logp_row, b) = lp;
  }
}

void SacTier::Step(nn::Adam& optimizer) {
  if (apply_) ClippedStep(optimizer, static_cast<float>(config_.max_grad_norm()));
}

void SacTier::Policy(int robot, std::span<const float> obs, bool sample, Rng& rng,
                     std::span<float> action) {
  ActSquashedGaussian(nets_[robot]->actor, obs, sample, rng, action);
}

void SacTier::Update(const Batch& batch, std::span<float> priorities, Rng& rng) {
  const int n = batch.size(), A = dims_.action;
  const float gamma = static_cast<float>(config_.gamma());
  const float reward_scale = static_cast<float>(config_.reward_scale());
  const float alpha = static_cast<float>(std::exp(log_alpha_));
  std::span<const float> weights(batch.weights.data(), n);
  std::span<float> grad(grad_.data(), n), td(td_.data(), n), target(target_.data(), n);

  // a'_k ~ pi_k(.|o'_k) and log pi for the soft target.
  next_in_.SetState(batch.next_state());
  nn::Matrix& logp_next = logp_;
  for (int k = 0; k < dims_.robots; ++k) {
    auto out = nets_[k]->actor.Forward(batch.next_obs(k));
    Sample(out, n, rng, &a_, &logp_next, k, &eps_);
    next_in_.action(k) = a_.leftCols(n);
  }
  in_.SetState(batch.state());
  in_.SetActions(batch.actions());
  auto done = batch.done();
  double critic_loss = 0;
  for (int i = 0; i < dims_.robots; ++i) {
    RobotNets& r = *nets_[i];
    auto q1t = r.q1_target.Forward(next_in_.view());
    for (int b = 0; b < n; ++b) target[b] = q1t(0, b);
    auto q2t = r.q2_target.Forward(next_in_.view());
    auto reward = batch.reward(i);
    for (int b = 0; b < n; ++b) {
      const float soft = std::min(target[b], q2t(0, b)) - alpha * logp_next(i, b);
      target[b] = reward_scale * reward(b) + gamma * (1.0f - done(b)) * soft;
    }
    auto q1 = r.q1.Forward(in_.view());
    critic_loss += nn::WeightedMse(Span(q1), target, weights, grad, td);
    for (int b = 0; b < n; ++b) priorities[b] += std::abs(td[b]) / dims_.robots;
    r.q1.Backward(nn::ConstMatrixMap(grad_.data(), 1, n), nn::Backprop::kParametersOnly);
    auto q2 = r.q2.Forward(in_.view());
    critic_loss += nn::WeightedMse(Span(q2), target, weights, grad, td);
    r.q2.Backward(nn::ConstMatrixMap(grad_.data(), 1, n), nn::Backprop::kParametersOnly);
    Step(r.critic_opt);
    if (cost_critic_) {
      FitCostCritic(batch, i, static_cast<float>(config_.gamma_cost_lag()), in_, next_in_, &r.qc,
                    &r.qc_target, target, grad, td);
      Step(r.cost_opt);
    }
  }

  // Actors: minimise alpha log pi - min(Q1, Q2) (+ lambda Q_c), reparameterised.
  const double lambda = cost_critic_ ? multiplier_.value() : 0.0;
  const float scale = 1.0f / static_cast<float>(1.0 + lambda);
  double actor_loss = 0, logp_sum = 0;
  for (int i = 0; i < dims_.robots; ++i) {
    RobotNets& r = *nets_[i];
    auto out = r.actor.Forward(batch.obs(i));
    Sample(out, n, rng, &a_, &logp_, 0, &eps_);
    in_.SetActions(batch.actions());
    in_.action(i) = a_.leftCols(n);
    auto q1 = r.q1.Forward(in_.view());
    auto q2 = r.q2.Forward(in_.view());
    // dLoss/dQ_j = -scale/B where Q_j is the smaller one of the sample.
    for (int b = 0; b < n; ++b) dy_(0, b) = q1(0, b) <= q2(0, b) ? -scale / n : 0.0f;
    for (int b = 0; b < n; ++b)
      actor_loss += (alpha * logp_(0, b) - std::min(q1(0, b), q2(0, b))) / n;
    auto dx1 = r.q1.Backward(nn::ConstMatrixMap(dy_.data(), 1, n), nn::Backprop::kInputOnly);
    action_grad_.leftCols(n) = dx1.middleRows(in_.action_row(i), A);
    for (int b = 0; b < n; ++b) dy_(0, b) = q1(0, b) <= q2(0, b) ? 0.0f : -scale / n;
    auto dx2 = r.q2.Backward(nn::ConstMatrixMap(dy_.data(), 1, n), nn::Backprop::kInputOnly);
    action_grad_.leftCols(n) += dx2.middleRows(in_.action_row(i), A);
    if (cost_critic_) {
      // OmniSafe's Lagrangian actor: (-Q_r + lambda Q_c) / (1 + lambda).
      AddCostActionGradient(&r.qc, in_, i, dims_.action, n,
                            static_cast<float>(lambda) * scale / static_cast<float>(n), &dy_,
                            &action_grad_);
    }
    // Chain rule through a = tanh(u), u = mean + exp(log_std(raw)) eps, and the entropy term.
    const float w = alpha * scale / static_cast<float>(n);
    for (int b = 0; b < n; ++b) {
      for (int j = 0; j < A; ++j) {
        const float act = a_(j, b), e = eps_(j, b);
        const float one_minus = 1.0f - act * act;
        // d log pi / du through -log(1 - a^2 + eps); da/du = 1 - a^2.
        const float dlogp_du = 2.0f * act * one_minus / (one_minus + kSquashEps);
        const float dj_du = action_grad_(j, b) * one_minus + w * dlogp_du;
        const float raw = out(A + j, b);
        const float std_dev = std::exp(LogStd(raw));
        out_grad_(j, b) = dj_du;
        out_grad_(A + j, b) = (dj_du * std_dev * e - w) * LogStdSlope(raw);
      }
      logp_sum += logp_(0, b);
    }
    r.actor.Backward(nn::ConstMatrixMap(out_grad_.data(), 2 * A, n), nn::Backprop::kParametersOnly);
    Step(r.actor_opt);
  }
  const double mean_logp = logp_sum / (static_cast<double>(n) * dims_.robots);
  if (apply_ && config_.sac_auto_alpha()) {
    // d/d log alpha of -log alpha (log pi + target_entropy).
    log_alpha_ -= config_.actor_lr() * 10.0 * (-(mean_logp + target_entropy_));
    log_alpha_ = std::clamp(log_alpha_, -20.0, 2.0);
  }
  // SAC-Lag: OmniSafe steps the multiplier at every update (sac_lag.py).
  if (cost_critic_ && apply_) multiplier_.Step();
  const float tau = static_cast<float>(config_.tau());
  for (auto& r : nets_) {
    if (!apply_) break;
    nn::SoftUpdate(r->q1, tau, &r->q1_target);
    nn::SoftUpdate(r->q2, tau, &r->q2_target);
    if (cost_critic_) nn::SoftUpdate(r->qc, tau, &r->qc_target);
  }
  critic_loss_ = critic_loss / dims_.robots;
  actor_loss_ = actor_loss / dims_.robots;
  entropy_ = -mean_logp;
}

void SacTier::OnEpisodeEnd(std::span<const double> robot_costs) {
  if (cost_critic_) multiplier_.RecordEpisode(robot_costs);
}

void SacTier::AppendMetrics(std::vector<Metric>* out) const {
  out->push_back({"critic_loss", critic_loss_});
  out->push_back({"actor_loss", actor_loss_});
  out->push_back({"entropy", entropy_});
  out->push_back({"alpha", std::exp(log_alpha_)});
  if (cost_critic_) out->push_back({"lagrange", multiplier_.value()});
}

void SacTier::Save(proto::AlgorithmState* state) const { SaveParts(parts_, state); }

absl::Status SacTier::Load(const proto::AlgorithmState& state) { return LoadParts(state, parts_); }

}  // namespace ubsrl::algo
