#include "common/algo/on_policy_tier.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "common/algo/cpo_step.h"
#include "common/algo/gae.h"
#include "common/check.h"
#include "common/policy/squashed_gaussian.h"

namespace ubsrl::algo {
namespace {

using policy::LogStd;
using policy::LogStdSlope;

constexpr float kHalfLog2Pi = 0.9189385332046727f;  // log(2 pi) / 2
constexpr float kSquashBound = 1.0f - 1e-6f;        // |a| below this before atanh
constexpr double kLineSearchFactor = 0.8;           // OmniSafe's CPO step_frac
constexpr int kFisherStride = 4;                    // every 4th sample for F v (OmniSafe)

// The raw log-std head value whose log_std is 0 (sigma = 1, OmniSafe's initial std).
float RawForZeroLogStd() {
  const float t = (0.0f - policy::kLogStdMin) / (0.5f * (policy::kLogStdMax - policy::kLogStdMin));
  return std::atanh(t - 1.0f);
}

// Mean and population standard deviation of v.
void MeanStd(std::span<const float> v, double* mean, double* std_dev) {
  double sum = 0, sq = 0;
  for (float x : v) sum += x;
  *mean = sum / static_cast<double>(v.size());
  for (float x : v) sq += (x - *mean) * (x - *mean);
  *std_dev = std::sqrt(sq / static_cast<double>(v.size()));
}

}  // namespace

GaussianTerm GaussianAt(float u, float mean, float raw) {
  const float ls = LogStd(raw);
  const float sigma = std::exp(ls);
  const float z = (u - mean) / sigma;
  return {.log_prob = -0.5f * z * z - ls - kHalfLog2Pi,
          .d_mean = z / sigma,
          .d_raw = (z * z - 1.0f) * LogStdSlope(raw)};
}

float GaussianKl(float mean0, float raw0, float mean1, float raw1) {
  const float ls0 = LogStd(raw0), ls1 = LogStd(raw1);
  const float d = mean0 - mean1;
  return ls1 - ls0 + (std::exp(2 * ls0) + d * d) / (2 * std::exp(2 * ls1)) - 0.5f;
}

OnPolicyTier::RobotNets::RobotNets(int obs, int state, int action, const proto::AlgorithmConfig& c,
                                   Rng& rng)
    : actor(
          MakeNet(obs, c.actor(), 2 * action, nn::Activation::kIdentity, c.minibatch_size(), rng)),
      value(MakeNet(state, c.critic(), 1, nn::Activation::kIdentity, c.minibatch_size(), rng)),
      cost_value(MakeNet(state, c.critic(), 1, nn::Activation::kIdentity, c.minibatch_size(), rng)),
      actor_opt(nn::ParameterSet{&actor}, {.learning_rate = static_cast<float>(c.actor_lr())}),
      value_opt(nn::ParameterSet{&value, &cost_value},
                {.learning_rate = static_cast<float>(c.critic_lr())}) {
  // A state-independent start: the log-std head's weights 0 and its bias at log_std = 0.
  const int last = actor.num_layers() - 1;
  actor.weight(last).bottomRows(action).setZero();
  actor.bias(last).tail(action).setConstant(RawForZeroLogStd());
}

OnPolicyTier::OnPolicyTier(const EnvDims& dims, const proto::AlgorithmConfig& config,
                           OnPolicyMethod method, Rng& init_rng)
    : dims_(dims),
      config_(config),
      method_(method),
      rollout_(dims.robots),
      robot_cost_sum_(dims.robots, 0.0),
      last_robot_cost_(dims.robots, 0.0),
      lambda_(config.lagrange_init()) {
  for (int i = 0; i < dims.robots; ++i) {
    nets_.push_back(
        std::make_unique<RobotNets>(dims.obs, dims.state, dims.action, config, init_rng));
    RobotNets& r = *nets_.back();
    const std::string p = absl::StrCat("onpolicy.", i, ".");
    parts_.networks.insert(
        parts_.networks.end(),
        {{p + "actor", &r.actor}, {p + "value", &r.value}, {p + "cost_value", &r.cost_value}});
    parts_.optimizers.insert(parts_.optimizers.end(),
                             {{p + "actor_opt", &r.actor_opt}, {p + "value_opt", &r.value_opt}});
    parts_.scalars.insert(parts_.scalars.end(), {{p + "cost_sum", &robot_cost_sum_[i]},
                                                 {p + "last_cost", &last_robot_cost_[i]}});
  }
  parts_.scalars.insert(parts_.scalars.end(), {{"onpolicy.lambda", &lambda_},
                                               {"onpolicy.lambda_m", &lambda_adam_.m},
                                               {"onpolicy.lambda_v", &lambda_adam_.v},
                                               {"onpolicy.lambda_t", &lambda_adam_.t},
                                               {"onpolicy.episodes", &episodes_},
                                               {"onpolicy.last_length", &last_length_}});
  SetPrecision(config, parts_);
}

void OnPolicyTier::Policy(int robot, std::span<const float> obs, bool sample, Rng& rng,
                          std::span<float> action) {
  ActSquashedGaussian(nets_[robot]->actor, obs, sample, rng, action);
}

void OnPolicyTier::OnEpisodeEnd(std::span<const double> robot_costs) {
  for (int i = 0; i < dims_.robots; ++i) robot_cost_sum_[i] += robot_costs[i];
  episodes_ += 1;
}

void OnPolicyTier::Step(nn::Adam& optimizer) {
  if (apply_) ClippedStep(optimizer, static_cast<float>(config_.max_grad_norm()));
}

void OnPolicyTier::Prepare(const Rollout& rollout) {
  const Batch& batch = rollout.batch;
  n_ = batch.size();
  const int A = dims_.action;
  const float gamma = static_cast<float>(config_.gamma());
  const float gamma_c = static_cast<float>(config_.gamma_cost_lag());
  const float lambda = static_cast<float>(config_.gae_lambda());
  const float reward_scale = static_cast<float>(config_.reward_scale());
  signal_.resize(n_);
  done_.resize(n_);
  value_.resize(n_);
  next_value_.resize(n_);
  for (int b = 0; b < n_; ++b) done_[b] = batch.done()(b);
  no_done_.assign(n_, 0.0f);
  for (int i = 0; i < dims_.robots; ++i) {
    RobotNets& r = *nets_[i];
    RobotRollout& rr = rollout_[i];
    rr.u.resize(A, n_);
    rr.mean.resize(A, n_);
    rr.raw.resize(A, n_);
    for (std::vector<float>* v :
         {&rr.log_prob, &rr.adv_r, &rr.adv_c, &rr.ret_r, &rr.ret_c, &rr.adv}) {
      v->resize(n_);
    }
    auto out = r.actor.Forward(batch.obs(i));
    auto action = batch.action(i);
    for (int b = 0; b < n_; ++b) {
      float lp = 0;
      for (int j = 0; j < A; ++j) {
        const float u = std::atanh(std::clamp(action(j, b), -kSquashBound, kSquashBound));
        rr.u(j, b) = u;
        rr.mean(j, b) = out(j, b);
        rr.raw(j, b) = out(A + j, b);
        lp += GaussianAt(u, out(j, b), out(A + j, b)).log_prob;
      }
      rr.log_prob[b] = lp;
    }
    // Reward, then cost: values at s and s', GAE, targets.
    for (const bool cost : {false, true}) {
      nn::Mlp& head = cost ? r.cost_value : r.value;
      auto v = head.Forward(batch.state());
      for (int b = 0; b < n_; ++b) value_[b] = v(0, b);
      auto nv = head.Forward(batch.next_state());
      for (int b = 0; b < n_; ++b) next_value_[b] = nv(0, b);
      auto x = cost ? batch.cost(i) : batch.reward(i);
      for (int b = 0; b < n_; ++b) signal_[b] = cost ? x(b) : reward_scale * x(b);
      // A terminal s' is absorbing for the cost (transition.h): V_c(s') is its cost repeated,
      // so the cost stream bootstraps there (a terminal row has no successor: nothing leaks
      // into the next episode).
      if (cost) {
        for (int b = 0; b < n_; ++b) {
          UBSRL_CHECK(done_[b] <= 0.5f || rollout.successor[b] < 0,
                      "OnPolicyTier: a terminal row has a successor");
          if (done_[b] > 0.5f) next_value_[b] = AbsorbingValue(signal_[b], gamma_c);
        }
      }
      ComputeGae({.signal = signal_,
                  .done = cost ? no_done_ : done_,
                  .value = value_,
                  .next_value = next_value_,
                  .successor = rollout.successor},
                 cost ? gamma_c : gamma, lambda, cost ? rr.adv_c : rr.adv_r,
                 cost ? rr.ret_c : rr.ret_r);
    }
    // OmniSafe's buffer: reward advantages standardised, cost advantages centred.
    double mean, std_dev;
    MeanStd(rr.adv_r, &mean, &std_dev);
    for (float& a : rr.adv_r) a = static_cast<float>((a - mean) / (std_dev + 1e-8));
    MeanStd(rr.adv_c, &mean, &std_dev);
    for (float& a : rr.adv_c) a = static_cast<float>(a - mean);
  }
}

void OnPolicyTier::Update(const Rollout& rollout, Rng& rng) {
  UBSRL_CHECK(rollout.batch.size() >= 1, "OnPolicyTier::Update: an empty rollout");
  Prepare(rollout);
  // J_C per robot: the mean episode cost of the episodes that ended since the last update
  // (the last figure when none did), and the mean episode length for CPO's rescaling.
  if (episodes_ > 0) {
    for (int i = 0; i < dims_.robots; ++i) last_robot_cost_[i] = robot_cost_sum_[i] / episodes_;
    last_length_ = n_ / episodes_;
  }
  mean_episode_cost_ = 0;
  for (double c : last_robot_cost_) mean_episode_cost_ += c / dims_.robots;
  if (method_ == OnPolicyMethod::kPpoLag) {
    if (episodes_ > 0) UpdateMultiplier(mean_episode_cost_);
    const float lambda = static_cast<float>(lambda_);
    for (RobotRollout& rr : rollout_) {
      for (int b = 0; b < n_; ++b) rr.adv[b] = (rr.adv_r[b] - lambda * rr.adv_c[b]) / (1 + lambda);
    }
  }
  actor_loss_ = value_loss_ = cost_value_loss_ = kl_ = epochs_ = accepted_fraction_ = 0;
  for (int i = 0; i < dims_.robots; ++i) {
    if (method_ == OnPolicyMethod::kCpo) CpoUpdate(i, rollout.batch, last_robot_cost_[i]);
    FitValues(i, rollout.batch, rng, /*with_actor=*/method_ == OnPolicyMethod::kPpoLag);
  }
  std::fill(robot_cost_sum_.begin(), robot_cost_sum_.end(), 0.0);
  episodes_ = 0;
}

void OnPolicyTier::UpdateMultiplier(double mean_cost) {
  if (!apply_) return;
  // Adam (PyTorch's defaults) on the loss -lambda (J_C - d), then lambda projected on [0, max].
  lambda_ += lambda_adam_.Step(-(mean_cost - config_.cost_limit()), config_.lagrange_lr());
  lambda_ = std::clamp(lambda_, 0.0, config_.lambda_max());
}

float OnPolicyTier::SurrogateLoss(int robot, const nn::ConstMatrixRef& obs,
                                  const nn::ConstMatrixRef& u, std::span<const float> advantages,
                                  std::span<const float> old_log_prob, bool backward) {
  nn::Mlp& actor = nets_[robot]->actor;
  const int A = dims_.action, m = static_cast<int>(obs.cols());
  const float eps = static_cast<float>(config_.clip_ratio());
  const float beta = static_cast<float>(config_.entropy_coef());
  auto out = actor.Forward(obs);
  if (out_grad_.rows() != 2 * A || out_grad_.cols() < m) out_grad_.resize(2 * A, m);
  double loss = 0;
  for (int b = 0; b < m; ++b) {
    float lp = 0;
    for (int j = 0; j < A; ++j) lp += GaussianAt(u(j, b), out(j, b), out(A + j, b)).log_prob;
    const float ratio = std::exp(lp - old_log_prob[b]);
    const float adv = advantages[b];
    const float clipped = std::clamp(ratio, 1.0f - eps, 1.0f + eps);
    loss -= std::min(ratio * adv, clipped * adv) / m;
    // The unclipped term is the smaller one (its gradient flows) on this side of the clip.
    const bool active = adv >= 0 ? ratio <= 1.0f + eps : ratio >= 1.0f - eps;
    const float d_logp = active ? -ratio * adv / m : 0.0f;
    for (int j = 0; j < A; ++j) {
      const float raw = out(A + j, b);
      const GaussianTerm t = GaussianAt(u(j, b), out(j, b), raw);
      // Entropy of the Gaussian in u: sum_j log_std_j + log(2 pi e) / 2.
      loss -= beta * (LogStd(raw) + kHalfLog2Pi + 0.5f) / m;
      out_grad_(j, b) = d_logp * t.d_mean;
      out_grad_(A + j, b) = d_logp * t.d_raw - beta * LogStdSlope(raw) / m;
    }
  }
  if (backward) {
    actor.Backward(nn::ConstMatrixMap(out_grad_.data(), 2 * A, m), nn::Backprop::kParametersOnly);
  }
  return static_cast<float>(loss);
}

float OnPolicyTier::ValueLoss(nn::Mlp& head, const nn::ConstMatrixRef& state,
                              std::span<const float> targets, bool backward, nn::Matrix* scratch) {
  const int m = static_cast<int>(state.cols());
  auto v = head.Forward(state);
  if (scratch->rows() != 1 || scratch->cols() < m) scratch->resize(1, m);
  double loss = 0;
  for (int b = 0; b < m; ++b) {
    const float d = v(0, b) - targets[b];
    loss += d * d / m;
    (*scratch)(0, b) = 2.0f * d / m;
  }
  if (backward)
    head.Backward(nn::ConstMatrixMap(scratch->data(), 1, m), nn::Backprop::kParametersOnly);
  return static_cast<float>(loss);
}

void OnPolicyTier::Shuffle(Rng& rng) {
  order_.resize(n_);
  for (int k = 0; k < n_; ++k) order_[k] = k;
  for (int k = n_ - 1; k > 0; --k) std::swap(order_[k], order_[rng.Below(k + 1)]);
}

void OnPolicyTier::FitValues(int robot, const Batch& batch, Rng& rng, bool with_actor) {
  RobotNets& r = *nets_[robot];
  const RobotRollout& rr = rollout_[robot];
  const int M = config_.minibatch_size(), A = dims_.action;
  mb_state_.resize(dims_.state, M);
  mb_obs_.resize(dims_.obs, M);
  mb_u_.resize(A, M);
  for (std::vector<float>* v : {&mb_adv_, &mb_logp_, &mb_ret_r_, &mb_ret_c_}) v->resize(M);
  auto state = batch.state();
  auto obs = batch.obs(robot);
  double value_loss = 0, cost_loss = 0, actor_loss = 0;
  int minibatches = 0, epochs = 0;
  double last_kl = 0;
  for (int epoch = 0; epoch < config_.update_iters(); ++epoch) {
    Shuffle(rng);
    for (int start = 0; start < n_; start += M) {
      const int m = std::min(M, n_ - start);
      for (int k = 0; k < m; ++k) {
        const int col = order_[start + k];
        mb_state_.col(k) = state.col(col);
        mb_ret_r_[k] = rr.ret_r[col];
        mb_ret_c_[k] = rr.ret_c[col];
        if (with_actor) {
          mb_obs_.col(k) = obs.col(col);
          mb_u_.col(k) = rr.u.col(col);
          mb_adv_[k] = rr.adv[col];
          mb_logp_[k] = rr.log_prob[col];
        }
      }
      const auto s = mb_state_.leftCols(m);
      value_loss += ValueLoss(r.value, s, std::span(mb_ret_r_).first(m), true, &value_grad_);
      cost_loss += ValueLoss(r.cost_value, s, std::span(mb_ret_c_).first(m), true, &value_grad_);
      Step(r.value_opt);
      if (with_actor) {
        actor_loss += SurrogateLoss(robot, mb_obs_.leftCols(m), mb_u_.leftCols(m),
                                    std::span(mb_adv_).first(m), std::span(mb_logp_).first(m),
                                    /*backward=*/true);
        Step(r.actor_opt);
      }
      ++minibatches;
    }
    ++epochs;
    if (with_actor) {
      // After every epoch, so the last one's KL is that of the actor the update leaves.
      double reward, cost;
      Evaluate(robot, batch, &reward, &cost, &last_kl);
      if (last_kl > config_.target_kl()) break;  // OmniSafe's kl_early_stop
    }
  }
  const double per = 1.0 / std::max(1, minibatches) / dims_.robots;
  value_loss_ += value_loss * per;
  cost_value_loss_ += cost_loss * per;
  if (with_actor) {
    actor_loss_ += actor_loss * per;
    epochs_ += static_cast<double>(epochs) / dims_.robots;
    kl_ += last_kl / dims_.robots;
  }
}

void OnPolicyTier::Evaluate(int robot, const Batch& batch, double* reward, double* cost,
                            double* kl) {
  const RobotRollout& rr = rollout_[robot];
  const int A = dims_.action;
  auto out = nets_[robot]->actor.Forward(batch.obs(robot));
  double sr = 0, sc = 0, k = 0;
  for (int b = 0; b < n_; ++b) {
    float lp = 0;
    for (int j = 0; j < A; ++j) {
      lp += GaussianAt(rr.u(j, b), out(j, b), out(A + j, b)).log_prob;
      k += GaussianKl(rr.mean(j, b), rr.raw(j, b), out(j, b), out(A + j, b));
    }
    const double ratio = std::exp(static_cast<double>(lp) - rr.log_prob[b]);
    sr += ratio * rr.adv_r[b];
    sc += ratio * rr.adv_c[b];
  }
  *reward = sr / n_;
  *cost = sc / n_;
  *kl = k / n_;
}

void OnPolicyTier::SurrogateGradient(int robot, const Batch& batch, bool cost, nn::Vector* out) {
  nn::Mlp& actor = nets_[robot]->actor;
  const RobotRollout& rr = rollout_[robot];
  const int A = dims_.action;
  auto heads = actor.Forward(batch.obs(robot));
  if (out_grad_.rows() != 2 * A || out_grad_.cols() < n_) out_grad_.resize(2 * A, n_);
  // At the rollout's own parameters rho = 1 and d rho = d log pi.
  for (int b = 0; b < n_; ++b) {
    const float w = (cost ? rr.adv_c[b] : rr.adv_r[b]) / n_;
    for (int j = 0; j < A; ++j) {
      const GaussianTerm t = GaussianAt(rr.u(j, b), heads(j, b), heads(A + j, b));
      out_grad_(j, b) = w * t.d_mean;
      out_grad_(A + j, b) = w * t.d_raw;
    }
  }
  actor.ZeroGrad();
  actor.Backward(nn::ConstMatrixMap(out_grad_.data(), 2 * A, n_), nn::Backprop::kParametersOnly);
  *out = actor.gradients();
  actor.ZeroGrad();
}

void OnPolicyTier::FisherProduct(int robot, const nn::Vector& v, nn::Vector* out) {
  nn::Mlp& actor = nets_[robot]->actor;
  const int cols = static_cast<int>(fisher_obs_.cols());
  auto t = jvp_.Compute(actor, fisher_obs_, v);
  fisher_grad_ = fisher_weight_.cwiseProduct(t) / static_cast<float>(cols);
  actor.ZeroGrad();
  actor.Backward(fisher_grad_, nn::Backprop::kParametersOnly);
  *out = actor.gradients() + static_cast<float>(config_.cg_damping()) * v;
  actor.ZeroGrad();
}

void OnPolicyTier::CpoUpdate(int robot, const Batch& batch, double robot_cost) {
  nn::Mlp& actor = nets_[robot]->actor;
  const RobotRollout& rr = rollout_[robot];
  const int A = dims_.action;
  SurrogateGradient(robot, batch, /*cost=*/false, &g_);
  SurrogateGradient(robot, batch, /*cost=*/true, &b_);
  // The Fisher matrix of the Gaussian heads: 1 / sigma^2 on a mean, 2 (d log_std / d raw)^2
  // on a raw log-std head, at every kFisherStride-th sample.
  const int cols = (n_ + kFisherStride - 1) / kFisherStride;
  auto obs = batch.obs(robot);
  fisher_obs_.resize(dims_.obs, cols);
  fisher_weight_.resize(2 * A, cols);
  for (int k = 0; k < cols; ++k) {
    const int b = k * kFisherStride;
    fisher_obs_.col(k) = obs.col(b);
    for (int j = 0; j < A; ++j) {
      const float raw = rr.raw(j, b), slope = LogStdSlope(raw);
      fisher_weight_(j, k) = std::exp(-2.0f * LogStd(raw));
      fisher_weight_(A + j, k) = 2.0f * slope * slope;
    }
  }
  const MatrixVectorProduct fvp = [this, robot](const nn::Vector& v, nn::Vector* out) {
    FisherProduct(robot, v, out);
  };
  cg_.Solve(fvp, g_, config_.cg_iters(), &x_);
  cg_.Solve(fvp, b_, config_.cg_iters(), &y_);
  const double delta = config_.target_kl();
  // J_C counts a risk ending's cost to the horizon (transition.h), so the per-step rescale
  // divides by the horizon; the mean episode length where none is known (episode_steps 0).
  const double length =
      config_.episode_steps() > 0 ? config_.episode_steps() : std::max(1.0, last_length_);
  const double c = (robot_cost - config_.cost_limit()) / length;  // OmniSafe's rescaled cost
  const CpoStep step = SolveCpoStep({.q = g_.dot(x_),
                                     .r = g_.dot(y_),
                                     .s = b_.dot(y_),
                                     .c = c,
                                     .delta = delta,
                                     .cost_gradient_vanishes = b_.squaredNorm() <= 1e-8});
  cpo_case_ = step.optim_case;
  step_ = static_cast<float>(step.x_coef) * x_ + static_cast<float>(step.y_coef) * y_;
  old_params_ = actor.parameters();
  double reward0, cost0, kl0;
  Evaluate(robot, batch, &reward0, &cost0, &kl0);
  double accepted = 0, frac = 1.0, kl = 0, reward = reward0;
  if (apply_ && step_.allFinite()) {
    for (int k = 0; k < config_.line_search_steps(); ++k, frac *= kLineSearchFactor) {
      actor.parameters() = old_params_ + static_cast<float>(frac) * step_;
      double cost_now;
      Evaluate(robot, batch, &reward, &cost_now, &kl);
      const bool finite = std::isfinite(reward) && std::isfinite(cost_now) && std::isfinite(kl);
      if (!finite) continue;
      if (step.optim_case > 1 && reward - reward0 < 0) continue;  // feasible: must improve
      if (cost_now - cost0 > std::max(-c, 0.0)) continue;         // cost may not rise past c
      if (kl > delta) continue;
      accepted = frac;
      break;
    }
    if (accepted == 0) actor.parameters() = old_params_;
  }
  if (accepted == 0) {
    kl = 0;
    reward = reward0;
  }
  accepted_fraction_ += accepted / dims_.robots;
  actor_loss_ += -(reward - reward0) / dims_.robots;
  kl_ += kl / dims_.robots;
}

void OnPolicyTier::AppendMetrics(std::vector<Metric>* out) const {
  out->push_back({"actor_loss", actor_loss_});
  out->push_back({"value_loss", value_loss_});
  out->push_back({"cost_value_loss", cost_value_loss_});
  out->push_back({"kl", kl_});
  out->push_back({"episode_cost", mean_episode_cost_});
  if (method_ == OnPolicyMethod::kPpoLag) {
    out->push_back({"ppo_epochs", epochs_});
    out->push_back({"lagrange", lambda_});
  } else {
    out->push_back({"cpo_case", static_cast<double>(cpo_case_)});
    out->push_back({"step_fraction", accepted_fraction_});
  }
}

void OnPolicyTier::Save(proto::AlgorithmState* state) const { SaveParts(parts_, state); }

absl::Status OnPolicyTier::Load(const proto::AlgorithmState& state) {
  return LoadParts(state, parts_);
}

}  // namespace ubsrl::algo
