#include "common/algo/recovery_tier.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "absl/strings/str_cat.h"
#include "common/nn/loss.h"
#include "common/nn/target_update.h"
#include "common/status.h"

namespace ubsrl::algo {

RecoveryTier::RobotNets::RobotNets(int obs, int joint, const proto::AlgorithmConfig& c,
                                   int max_batch, Rng& rng)
    : rho(MakeNet(obs, c.actor(), 2, nn::Activation::kTanh, max_batch, rng)),
      rho_target(rho),
      lyap(MakeNet(joint, c.lyapunov(), c.lyapunov_features(), nn::Activation::kIdentity, max_batch,
                   rng)),
      lyap_target(lyap),
      rho_opt(nn::ParameterSet{&rho}, {.learning_rate = static_cast<float>(c.actor_lr())}),
      lyap_opt(nn::ParameterSet{&lyap}, {.learning_rate = static_cast<float>(c.lyapunov_lr())}),
      lambda1(c.lambda_init()),
      lambda2(c.lambda_init()) {}

RecoveryTier::RecoveryTier(const EnvDims& dims, const proto::AlgorithmConfig& config,
                           EvolutionTier* evolution, Rng& init_rng)
    : dims_(dims),
      config_(config),
      evolution_(evolution),
      head_(config.lyapunov_features(), config.batch_size()),
      in_(dims.state, dims.robots, dims.action, config.batch_size()),
      next_in_(dims.state, dims.robots, dims.action, config.batch_size()),
      x_in_(dims.state, dims.robots, dims.action, config.batch_size()),
      target_(1, config.batch_size()),
      grad_(1, config.batch_size()),
      td_(1, config.batch_size()),
      dy_(1, config.batch_size()),
      dl_(1, config.batch_size()),
      l_sa_(dims.robots, config.batch_size()),
      action_grad_(dims.action, config.batch_size()),
      own_action_(dims.action, config.batch_size()),
      mask_(1, config.batch_size()),
      next_action_(dims.action, config.batch_size()),
      action_step_(dims.action, config.batch_size()) {
  const int joint = dims.state + dims.robots * dims.action;
  for (int i = 0; i < dims.robots; ++i) {
    robots_.push_back(
        std::make_unique<RobotNets>(dims.obs, joint, config, config.batch_size(), init_rng));
    RobotNets& r = *robots_.back();
    const std::string p = absl::StrCat("recovery.", i, ".");
    parts_.networks.insert(parts_.networks.end(), {{p + "rho", &r.rho},
                                                   {p + "rho_target", &r.rho_target},
                                                   {p + "lyapunov", &r.lyap},
                                                   {p + "lyapunov_target", &r.lyap_target}});
    parts_.optimizers.insert(parts_.optimizers.end(),
                             {{p + "rho_opt", &r.rho_opt}, {p + "lyapunov_opt", &r.lyap_opt}});
    parts_.scalars.insert(parts_.scalars.end(),
                          {{p + "lambda1", &r.lambda1}, {p + "lambda2", &r.lambda2}});
  }
  SetPrecision(config, parts_);
  for (int i = 0; i < dims.robots; ++i) {
    q_views_.push_back(evolution->critic(i));
    mu_target_views_.push_back(evolution->actor_target(i));
  }
}

void RecoveryTier::SyncEvolutionViews() {
  for (int i = 0; i < dims_.robots; ++i) {
    nn::HardUpdate(evolution_->critic(i), &q_views_[i]);
    nn::HardUpdate(evolution_->actor_target(i), &mu_target_views_[i]);
  }
}

void RecoveryTier::Step(nn::Adam& optimizer) {
  if (apply_) ClippedStep(optimizer, static_cast<float>(config_.max_grad_norm()));
}

void RecoveryTier::Policy(int robot, std::span<const float> obs, std::span<float> action) {
  auto a = robots_[robot]->rho.Forward(nn::ConstMatrixMap(obs.data(), dims_.obs, 1));
  for (int j = 0; j < dims_.action; ++j) action[j] = a(j, 0);
}

float RecoveryTier::Lyapunov(int robot, std::span<const float> state,
                             std::span<const float> actions) {
  JointInput& in = x_in_;
  in.SetState(nn::ConstMatrixMap(state.data(), dims_.state, 1));
  in.SetActions(nn::ConstMatrixMap(actions.data(), dims_.robots * dims_.action, 1));
  auto h = robots_[robot]->lyap.Forward(in.view());
  return head_.Forward(h)(0, 0);
}

void RecoveryTier::Update(const Batch& batch, std::span<float> priorities) {
  const int n = batch.size();
  const float m = static_cast<float>(config_.trigger_threshold());
  const float gamma_c = static_cast<float>(config_.gamma_cost());
  const float bound = static_cast<float>(config_.safety_factor() * config_.trigger_threshold());
  const float alpha = static_cast<float>(config_.lyapunov_alpha());
  const float smooth_w = static_cast<float>(config_.recovery_smoothness());
  const float absorbing = AbsorbingValue(1.0f, gamma_c);  // sum of gamma_c^t, t >= 0
  const bool clip = config_.lyapunov_target_clip();
  std::span<const float> weights(batch.weights.data(), n);
  std::span<float> grad(grad_.data(), n), td(td_.data(), n), target(target_.data(), n);

  // a'_k: the tier robot k is in at s' decides which target actor acts.
  next_in_.SetState(batch.next_state());
  for (int k = 0; k < dims_.robots; ++k) {
    auto block = next_in_.action(k);
    block = mu_target_views_[k].Forward(batch.next_obs(k));
    auto rec = robots_[k]->rho_target.Forward(batch.next_obs(k));
    auto next_trigger = batch.next_trigger(k);
    for (int b = 0; b < n; ++b) {
      if (next_trigger(b) >= m) block.col(b) = rec.col(b);
    }
  }
  in_.SetState(batch.state());
  in_.SetActions(batch.actions());
  auto done = batch.done();
  // Robot i still in danger at a non-terminal s': the Lyapunov bootstrap continues there,
  // and rho_i acts there.
  auto still_in_danger = [&](const auto& next_trigger, int b) {
    return done(b) <= 0.5f && next_trigger(b) >= m;
  };

  double lyap_loss = 0;
  int64_t clipped = 0, bootstraps = 0;
  for (int i = 0; i < dims_.robots; ++i) {
    RobotNets& r = *robots_[i];
    // l_i = c_i + gamma_c (1 - d) L_i'(s', a')  (Eq. 22).
    auto lt = head_.Forward(r.lyap_target.Forward(next_in_.view()));
    auto cost = config_.lyapunov_on_trigger() ? batch.next_trigger(i) : batch.cost(i);
    auto next_trigger = batch.next_trigger(i);
    for (int b = 0; b < n; ++b) {
      // Bootstrap only while robot i is still in danger at s': L_i is the discounted cost
      // until the robot is back in the safe set, the horizon of the UUB recovery.
      // A terminal s' is absorbing: its signal repeats forever.
      // Signals are in [0, 1], so every true L_i is in [0, 1 / (1 - gamma_c)]: with
      // lyapunov_target_clip L_i' is clipped to that bound, or an over-estimate feeds
      // itself through the target (measured on formation_circle seed 2: loss 0.2 -> 2,850
      // -> 94,000 from 518k steps).
      if (done(b) > 0.5f) {
        target[b] = cost(b) * absorbing;
      } else if (still_in_danger(next_trigger, b)) {
        ++bootstraps;
        if (lt(0, b) > absorbing) ++clipped;
        target[b] = cost(b) + gamma_c * (clip ? std::min(lt(0, b), absorbing) : lt(0, b));
      } else {
        target[b] = cost(b);
      }
    }
    auto h = r.lyap.Forward(in_.view());
    auto l = head_.Forward(h);
    for (int b = 0; b < n; ++b) l_sa_(i, b) = l(0, b);
    lyap_loss += nn::WeightedMse({l.data(), static_cast<size_t>(n)}, target, weights, grad, td);
    for (int b = 0; b < n; ++b) priorities[b] += std::abs(td[b]) / dims_.robots;
    auto dh = head_.Backward(h, nn::ConstMatrixMap(grad_.data(), 1, n));
    r.lyap.Backward(dh, nn::Backprop::kParametersOnly);
    Step(r.lyap_opt);
  }

  double actor_loss = 0, c1_sum = 0, c2_sum = 0;
  for (int i = 0; i < dims_.robots; ++i) {
    RobotNets& r = *robots_[i];
    // J(rho_i) is an expectation over the states where rho_i acts: robot i in danger.
    auto trigger = batch.trigger(i);
    auto next_trigger = batch.next_trigger(i);
    int acting = 0;
    for (int b = 0; b < n; ++b) {
      const bool in_danger = trigger(b) >= m;
      mask_(0, b) = in_danger ? 1.0f : 0.0f;
      acting += in_danger ? 1 : 0;
    }
    if (acting == 0) continue;
    // The objective is divided by (1 + lambda1 + lambda2), as OmniSafe's Lagrangian actors
    // divide by (1 + lambda): the multipliers trade the terms off without scaling the step.
    const float norm = 1.0f / static_cast<float>(1.0 + r.lambda1 + r.lambda2);
    const float inv = norm / static_cast<float>(acting);
    const float l1 = static_cast<float>(r.lambda1), l2 = static_cast<float>(r.lambda2);
    // rho_i(o'_i) for the smoothness term, taken first: the forward pass at s below must be
    // rho's last one before its backward pass.
    if (smooth_w > 0) next_action_.leftCols(n) = r.rho.Forward(batch.next_obs(i));
    // Terms at s: -Q_i^1(s, rho_i(o_i), a_-i) + lambda1 L_i(s, rho_i(o_i), a_-i).
    own_action_.leftCols(n) = r.rho.Forward(batch.obs(i));
    x_in_.SetState(batch.state());
    x_in_.SetActions(batch.actions());
    x_in_.action(i) = own_action_.leftCols(n);
    nn::Mlp& critic = q_views_[i];
    auto q = critic.Forward(x_in_.view());
    double q_term = 0;
    for (int b = 0; b < n; ++b) {
      q_term -= mask_(0, b) * q(0, b) * inv / norm;
      dy_(0, b) = -mask_(0, b) * inv;
    }
    auto dxq = critic.Backward(nn::ConstMatrixMap(dy_.data(), 1, n), nn::Backprop::kInputOnly);
    action_grad_.leftCols(n) = dxq.middleRows(x_in_.action_row(i), dims_.action);
    auto h1 = r.lyap.Forward(x_in_.view());
    auto lx = head_.Forward(h1);
    double c1 = 0, c1_w = 0, w_sum = 0;
    for (int b = 0; b < n; ++b) {
      c1 += mask_(0, b) * (lx(0, b) - bound) * inv / norm;
      c1_w += mask_(0, b) * weights[b] * (lx(0, b) - bound);
      w_sum += mask_(0, b) * weights[b];
      dl_(0, b) = l1 * mask_(0, b) * inv;
    }
    auto dh1 = head_.Backward(h1, nn::ConstMatrixMap(dl_.data(), 1, n));
    auto dxl = r.lyap.Backward(dh1, nn::Backprop::kInputOnly);
    action_grad_.leftCols(n) += dxl.middleRows(x_in_.action_row(i), dims_.action);
    // Smoothness (CAPS): w ||rho_i(o_i) - rho_i(o'_i)||^2 where rho_i acts at s and s';
    // its gradient is +2 w delta at o_i and -2 w delta at o'_i.
    double smooth = 0;
    if (smooth_w > 0) {
      for (int b = 0; b < n; ++b) {
        if (mask_(0, b) == 0 || !still_in_danger(next_trigger, b)) {
          action_step_.col(b).setZero();
          continue;
        }
        action_step_.col(b) = own_action_.col(b) - next_action_.col(b);
        smooth += action_step_.col(b).squaredNorm() * smooth_w * inv / norm;
      }
      action_grad_.leftCols(n) += (2.0f * smooth_w * inv) * action_step_.leftCols(n);
    }
    r.rho.Backward(nn::ConstMatrixMap(action_grad_.data(), dims_.action, n),
                   nn::Backprop::kParametersOnly);

    // Term at s': lambda2 (L_i(s', rho_i(o'_i), a'_-i) - L_i(s, a) + alpha c_i), the
    // sampled UUB decrease condition; L at s' counts only while robot i is still in danger
    // (as in the critic's target).
    own_action_.leftCols(n) = r.rho.Forward(batch.next_obs(i));
    x_in_.SetState(batch.next_state());
    x_in_.SetActions(next_in_.actions());
    x_in_.action(i) = own_action_.leftCols(n);
    auto h2 = r.lyap.Forward(x_in_.view());
    auto ly = head_.Forward(h2);
    auto cost = config_.lyapunov_on_trigger() ? batch.next_trigger(i) : batch.cost(i);
    double c2 = 0, c2_w = 0;
    for (int b = 0; b < n; ++b) {
      // L at a terminal s' is the absorbing value, which no action changes.
      const bool terminal = done(b) > 0.5f;
      const float still = still_in_danger(next_trigger, b) ? 1.0f : 0.0f;
      const float next_l = terminal ? cost(b) * absorbing : still * ly(0, b);
      c2 += mask_(0, b) * (next_l - l_sa_(i, b) + alpha * cost(b)) * inv / norm;
      c2_w += mask_(0, b) * weights[b] * (next_l - l_sa_(i, b) + alpha * cost(b));
      dl_(0, b) = l2 * mask_(0, b) * still * inv;
    }
    auto dh2 = head_.Backward(h2, nn::ConstMatrixMap(dl_.data(), 1, n));
    auto dxl2 = r.lyap.Backward(dh2, nn::Backprop::kInputOnly);
    action_grad_.leftCols(n) = dxl2.middleRows(x_in_.action_row(i), dims_.action);
    if (smooth_w > 0) {
      action_grad_.leftCols(n) -= (2.0f * smooth_w * inv) * action_step_.leftCols(n);
    }
    r.rho.Backward(nn::ConstMatrixMap(action_grad_.data(), dims_.action, n),
                   nn::Backprop::kParametersOnly);
    Step(r.rho_opt);
    actor_loss += norm * (q_term + l1 * c1 + l2 * c2 + smooth);

    // Projected gradient ascent on the multipliers (Eq. 19), on the constraint values
    // estimated with the importance weights: prioritized sampling draws the in-danger
    // samples with large Lyapunov TD errors more often, so unweighted means estimate the
    // constraint under that sampling distribution, not the store's.
    c1_w /= w_sum;
    c2_w /= w_sum;
    if (apply_) {
      const double eta = config_.lambda_lr(), cap = config_.lambda_max();
      r.lambda1 = std::clamp(r.lambda1 + eta * c1_w, 0.0, cap);
      r.lambda2 = std::clamp(r.lambda2 + eta * c2_w, 0.0, cap);
    }
    c1_sum += c1_w;
    c2_sum += c2_w;
  }
  const float tau = static_cast<float>(config_.tau());
  for (auto& r : robots_) {
    if (!apply_) break;
    nn::SoftUpdate(r->rho, tau, &r->rho_target);
    nn::SoftUpdate(r->lyap, tau, &r->lyap_target);
  }
  lyap_loss_ = lyap_loss / dims_.robots;
  lyap_clipped_ = bootstraps > 0 ? static_cast<double>(clipped) / bootstraps : 0.0;
  actor_loss_ = actor_loss / dims_.robots;
  cost_constraint_ = c1_sum / dims_.robots;
  decrease_constraint_ = c2_sum / dims_.robots;
}

void RecoveryTier::AppendMetrics(std::vector<Metric>* out) const {
  double l1 = 0, l2 = 0;
  for (const auto& r : robots_) {
    l1 += r->lambda1;
    l2 += r->lambda2;
  }
  out->push_back({"lyapunov_loss", lyap_loss_});
  out->push_back({"recovery_loss", actor_loss_});
  out->push_back({"cost_constraint", cost_constraint_});
  out->push_back({"decrease_constraint", decrease_constraint_});
  out->push_back({"lyapunov_clipped", lyap_clipped_});
  out->push_back({"lambda1", l1 / dims_.robots});
  out->push_back({"lambda2", l2 / dims_.robots});
}

void RecoveryTier::Save(proto::AlgorithmState* state) const { SaveParts(parts_, state); }

absl::Status RecoveryTier::Load(const proto::AlgorithmState& state) {
  return LoadParts(state, parts_);
}

}  // namespace ubsrl::algo
