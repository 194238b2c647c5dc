#include "common/algo/cvpo_tier.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/algo/cvpo_dual.h"
#include "common/check.h"
#include "common/nn/loss.h"
#include "common/nn/target_update.h"
#include "common/policy/squashed_gaussian.h"

namespace ubsrl::algo {
namespace {

using policy::LogStd;
using policy::LogStdSlope;

constexpr int kDualIterations = 20;

std::span<const float> Span(const nn::ConstMatrixMap& m) {
  return {m.data(), static_cast<size_t>(m.size())};
}

}  // namespace

CvpoTier::CvpoTier(const EnvDims& dims, const proto::AlgorithmConfig& config, Rng& init_rng)
    : dims_(dims),
      config_(config),
      samples_(config.cvpo_samples()),
      in_(dims.state, dims.robots, dims.action, config.batch_size()),
      next_in_(dims.state, dims.robots, dims.action, config.batch_size()),
      eta_(dims.robots, 1.0),
      lambda_(dims.robots, 0.0),
      alpha_mean_(dims.robots, 0.0),
      alpha_std_(dims.robots, 0.0) {
  const double g = config.gamma_cost_lag();
  const double T = std::max(1, config.episode_steps());
  cost_bound_ = config.cost_limit() * (1 - std::pow(g, T)) / ((1 - g) * T);
  const int joint = dims.state + dims.robots * dims.action;
  for (int i = 0; i < dims.robots; ++i) {
    nets_.push_back(std::make_unique<RobotNets>(dims.obs, joint, dims.action, config,
                                                config.batch_size(), init_rng));
    RobotNets& r = *nets_.back();
    const std::string p = absl::StrCat("cvpo.", i, ".");
    parts_.networks.insert(parts_.networks.end(), {{p + "actor", &r.actor},
                                                   {p + "q1", &r.q1},
                                                   {p + "q2", &r.q2},
                                                   {p + "q1_target", &r.q1_target},
                                                   {p + "q2_target", &r.q2_target},
                                                   {p + "qc", &r.qc},
                                                   {p + "qc_target", &r.qc_target}});
    parts_.optimizers.insert(parts_.optimizers.end(), {{p + "actor_opt", &r.actor_opt},
                                                       {p + "critic_opt", &r.critic_opt},
                                                       {p + "cost_opt", &r.cost_opt}});
    parts_.scalars.insert(parts_.scalars.end(), {{p + "eta", &eta_[i]},
                                                 {p + "lambda", &lambda_[i]},
                                                 {p + "alpha_mean", &alpha_mean_[i]},
                                                 {p + "alpha_std", &alpha_std_[i]}});
  }
  SetPrecision(config, parts_);
}

void CvpoTier::Step(nn::Adam& optimizer) {
  if (apply_) ClippedStep(optimizer, static_cast<float>(config_.max_grad_norm()));
}

void CvpoTier::Policy(int robot, std::span<const float> obs, bool sample, Rng& rng,
                      std::span<float> action) {
  ActSquashedGaussian(nets_[robot]->actor, obs, sample, rng, action);
}

void CvpoTier::Update(const Batch& batch, std::span<float> priorities, Rng& rng) {
  const int n = batch.size(), A = dims_.action;
  // a'_k ~ pi_k(.|o'_k) for every robot's targets.
  next_in_.SetState(batch.next_state());
  for (int k = 0; k < dims_.robots; ++k) {
    auto out = nets_[k]->actor.Forward(batch.next_obs(k));
    for (int b = 0; b < n; ++b) {
      for (int j = 0; j < A; ++j) {
        const float u =
            out(j, b) + std::exp(LogStd(out(A + j, b))) * static_cast<float>(rng.Normal());
        next_in_.action(k)(j, b) = std::tanh(u);
      }
    }
  }
  in_.SetState(batch.state());
  in_.SetActions(batch.actions());
  FitCritics(batch, priorities);
  for (int i = 0; i < dims_.robots; ++i) PolicyImprovement(i, batch, rng);
  if (apply_) {
    const float tau = static_cast<float>(config_.tau());
    for (auto& r : nets_) {
      nn::SoftUpdate(r->q1, tau, &r->q1_target);
      nn::SoftUpdate(r->q2, tau, &r->q2_target);
      nn::SoftUpdate(r->qc, tau, &r->qc_target);
    }
  }
}

void CvpoTier::FitCritics(const Batch& batch, std::span<float> priorities) {
  const int n = batch.size();
  const float gamma = static_cast<float>(config_.gamma());
  const float gamma_c = static_cast<float>(config_.gamma_cost_lag());
  const float reward_scale = static_cast<float>(config_.reward_scale());
  target_.resize(1, n);
  target_c_.resize(1, n);
  grad_.resize(1, n);
  td_.resize(1, n);
  std::span<const float> weights(batch.weights.data(), n);
  std::span<float> target(target_.data(), n), target_c(target_c_.data(), n), grad(grad_.data(), n),
      td(td_.data(), n);
  auto done = batch.done();
  double loss = 0, cost_loss = 0;
  for (int i = 0; i < dims_.robots; ++i) {
    RobotNets& r = *nets_[i];
    auto q1t = r.q1_target.Forward(next_in_.view());
    for (int b = 0; b < n; ++b) target[b] = q1t(0, b);
    auto q2t = r.q2_target.Forward(next_in_.view());
    auto qct = r.qc_target.Forward(next_in_.view());
    auto reward = batch.reward(i);
    auto cost = batch.cost(i);
    for (int b = 0; b < n; ++b) {
      const float live = 1.0f - done(b);
      target[b] = reward_scale * reward(b) + gamma * live * std::min(target[b], q2t(0, b));
      // A terminal s' is absorbing for the cost (transition.h): its cost repeats.
      target_c[b] =
          done(b) > 0.5f ? AbsorbingValue(cost(b), gamma_c) : cost(b) + gamma_c * qct(0, b);
    }
    auto q1 = r.q1.Forward(in_.view());
    loss += nn::WeightedMse(Span(q1), target, weights, grad, td);
    for (int b = 0; b < n; ++b) priorities[b] += std::abs(td[b]) / dims_.robots;
    r.q1.Backward(nn::ConstMatrixMap(grad_.data(), 1, n), nn::Backprop::kParametersOnly);
    auto q2 = r.q2.Forward(in_.view());
    loss += nn::WeightedMse(Span(q2), target, weights, grad, td);
    r.q2.Backward(nn::ConstMatrixMap(grad_.data(), 1, n), nn::Backprop::kParametersOnly);
    Step(r.critic_opt);
    auto qc = r.qc.Forward(in_.view());
    cost_loss += nn::WeightedMse(Span(qc), target_c, weights, grad, td);
    r.qc.Backward(nn::ConstMatrixMap(grad_.data(), 1, n), nn::Backprop::kParametersOnly);
    Step(r.cost_opt);
  }
  critic_loss_ = loss / (2 * dims_.robots);
  cost_critic_loss_ = cost_loss / dims_.robots;
}

void CvpoTier::PolicyImprovement(int robot, const Batch& batch, Rng& rng) {
  RobotNets& r = *nets_[robot];
  const int n = batch.size(), A = dims_.action, K = samples_, cols = n * K;
  // The policy before this update and K samples of robot's action per state.
  auto out = r.actor.Forward(batch.obs(robot));
  mean_old_ = out.topRows(A);
  raw_old_ = out.bottomRows(A);
  u_.resize(A, cols);
  // Column b K + k: state b with robot's action replaced by sample k.
  nn::Matrix& joint = a_;
  joint.resize(in_.rows(), cols);
  for (int b = 0; b < n; ++b) {
    for (int k = 0; k < K; ++k) {
      const int c = b * K + k;
      joint.col(c).head(dims_.state) = batch.state().col(b);
      joint.col(c).tail(in_.rows() - dims_.state) = batch.actions().col(b);
      for (int j = 0; j < A; ++j) {
        const float u =
            mean_old_(j, b) + std::exp(LogStd(raw_old_(j, b))) * static_cast<float>(rng.Normal());
        u_(j, c) = u;
        joint(in_.action_row(robot) + j, c) = std::tanh(u);
      }
    }
  }
  q_.resize(cols);
  q_cost_.resize(cols);
  weights_.resize(cols);
  auto q1 = r.q1.Forward(joint);
  for (int c = 0; c < cols; ++c) q_[c] = q1(0, c);
  auto q2 = r.q2.Forward(joint);
  for (int c = 0; c < cols; ++c) q_[c] = std::min(q_[c], q2(0, c));
  auto qc = r.qc.Forward(joint);
  for (int c = 0; c < cols; ++c) q_cost_[c] = qc(0, c);
  const CvpoDualInput dual_in{.q = q_,
                              .q_cost = q_cost_,
                              .samples = K,
                              .epsilon = config_.cvpo_dual_constraint(),
                              .epsilon_cost = cost_bound_};
  CvpoDual dual{.eta = eta_[robot], .lambda = lambda_[robot]};
  if (apply_) dual = SolveCvpoDual(dual_in, dual, kDualIterations);
  eta_[robot] = dual.eta;
  lambda_[robot] = dual.lambda;
  CvpoWeights(dual_in, dual, weights_);
  double expected_cost = 0;
  for (int c = 0; c < cols; ++c) expected_cost += weights_[c] * q_cost_[c] / n;
  expected_cost_ += (expected_cost - expected_cost_) / (robot + 1.0);

  // M-step.
  double loss = 0, kl_mean = 0, kl_std = 0;
  for (int it = 0; it < config_.cvpo_mstep_iters(); ++it) {
    loss = MStepLoss(robot, batch.obs(robot), u_, weights_, mean_old_, raw_old_,
                     /*backward=*/true, &kl_mean, &kl_std);
    Step(r.actor_opt);
    if (!apply_) continue;
    alpha_mean_[robot] = std::clamp(
        alpha_mean_[robot] + config_.cvpo_alpha_mean_scale() * (kl_mean - config_.cvpo_kl_mean()),
        0.0, config_.cvpo_alpha_mean_max());
    alpha_std_[robot] = std::clamp(
        alpha_std_[robot] + config_.cvpo_alpha_std_scale() * (kl_std - config_.cvpo_kl_std()), 0.0,
        config_.cvpo_alpha_std_max());
  }
  const double w = 1.0 / dims_.robots;
  if (robot == 0) mstep_loss_ = kl_mean_ = kl_std_ = 0;
  mstep_loss_ += w * loss;
  kl_mean_ += w * kl_mean;
  kl_std_ += w * kl_std;
}

float CvpoTier::MStepLoss(int robot, const nn::ConstMatrixRef& obs, const nn::ConstMatrixRef& u,
                          std::span<const float> weights, const nn::ConstMatrixRef& mean_old,
                          const nn::ConstMatrixRef& raw_old, bool backward, double* kl_mean,
                          double* kl_std) {
  nn::Mlp& actor = nets_[robot]->actor;
  const int n = static_cast<int>(obs.cols()), A = dims_.action, K = samples_;
  auto out = actor.Forward(obs);
  if (out_grad_.rows() != 2 * A || out_grad_.cols() < n) out_grad_.resize(2 * A, n);
  const float am = static_cast<float>(alpha_mean_[robot]);
  const float as = static_cast<float>(alpha_std_[robot]);
  double loss = 0, klm = 0, kls = 0;
  for (int b = 0; b < n; ++b) {
    for (int j = 0; j < A; ++j) {
      const float mu = out(j, b), raw = out(A + j, b), ls = LogStd(raw), sigma = std::exp(ls);
      const float mu0 = mean_old(j, b), ls0 = LogStd(raw_old(j, b)), sigma0 = std::exp(ls0);
      // Weighted log-likelihood of the decoupled Gaussians (constants dropped).
      float d_mu = 0, d_ls = 0;
      for (int k = 0; k < K; ++k) {
        const float w = weights[static_cast<size_t>(b) * K + k];
        const float x = u(j, b * K + k);
        const float zm = (x - mu) / sigma0, zs = (x - mu0) / sigma;
        loss -= w * (-0.5 * zm * zm - 0.5 * zs * zs - ls) / n;
        d_mu -= w * zm / sigma0 / n;
        d_ls -= w * (zs * zs - 1.0f) / n;
      }
      // KL(old || new) of each half, and its multiplier's term.
      const float dm = mu0 - mu;
      const float km = dm * dm / (2 * sigma0 * sigma0);
      const float ks = ls - ls0 + sigma0 * sigma0 / (2 * sigma * sigma) - 0.5f;
      klm += km / n;
      kls += ks / n;
      loss += (am * km + as * ks) / n;
      d_mu += am * (mu - mu0) / (sigma0 * sigma0) / n;
      d_ls += as * (1.0f - sigma0 * sigma0 / (sigma * sigma)) / n;
      out_grad_(j, b) = d_mu;
      out_grad_(A + j, b) = d_ls * LogStdSlope(raw);
    }
  }
  if (backward) {
    actor.Backward(nn::ConstMatrixMap(out_grad_.data(), 2 * A, n), nn::Backprop::kParametersOnly);
  }
  *kl_mean = klm;
  *kl_std = kls;
  return static_cast<float>(loss);
}

void CvpoTier::AppendMetrics(std::vector<Metric>* out) const {
  out->push_back({"critic_loss", critic_loss_});
  out->push_back({"cost_critic_loss", cost_critic_loss_});
  out->push_back({"mstep_loss", mstep_loss_});
  out->push_back({"kl_mean", kl_mean_});
  out->push_back({"kl_std", kl_std_});
  out->push_back({"eta", eta_[0]});
  out->push_back({"lagrange", lambda_[0]});
  out->push_back({"expected_cost_q", expected_cost_});
}

void CvpoTier::Save(proto::AlgorithmState* state) const { SaveParts(parts_, state); }

absl::Status CvpoTier::Load(const proto::AlgorithmState& state) { return LoadParts(state, parts_); }

}  // namespace ubsrl::algo
