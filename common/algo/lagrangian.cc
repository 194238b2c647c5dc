#include "common/algo/lagrangian.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/nn/loss.h"

namespace ubsrl::algo {

float FitCostCritic(const Batch& batch, int robot, float gamma_c, const JointInput& in,
                    const JointInput& next_in, nn::Mlp* qc, nn::Mlp* qc_target,
                    std::span<float> target, std::span<float> grad, std::span<float> td) {
  const int n = batch.size();
  auto qct = qc_target->Forward(next_in.view());
  auto cost = batch.cost(robot);
  auto done = batch.done();
  for (int b = 0; b < n; ++b) {
    // A terminal s' is absorbing (transition.h): its cost repeats.
    target[b] = done(b) > 0.5f ? AbsorbingValue(cost(b), gamma_c) : cost(b) + gamma_c * qct(0, b);
  }
  auto q = qc->Forward(in.view());
  const float loss = nn::WeightedMse({q.data(), static_cast<size_t>(n)}, target,
                                     {batch.weights.data(), static_cast<size_t>(n)}, grad, td);
  qc->Backward(nn::ConstMatrixMap(grad.data(), 1, n), nn::Backprop::kParametersOnly);
  return loss;
}

void AddCostActionGradient(nn::Mlp* qc, const JointInput& in, int robot, int action_dim, int n,
                           float weight, nn::Matrix* dy, nn::Matrix* action_grad) {
  qc->Forward(in.view());
  dy->leftCols(n).setConstant(weight);
  auto dx = qc->Backward(nn::ConstMatrixMap(dy->data(), 1, n), nn::Backprop::kInputOnly);
  action_grad->leftCols(n) += dx.middleRows(in.action_row(robot), action_dim);
}

double ScalarAdam::Step(double grad, double lr) {
  constexpr double b1 = 0.9, b2 = 0.999, eps = 1e-8;
  t += 1;
  m = b1 * m + (1 - b1) * grad;
  v = b2 * v + (1 - b2) * grad * grad;
  const double m_hat = m / (1 - std::pow(b1, t));
  const double v_hat = v / (1 - std::pow(b2, t));
  return -lr * m_hat / (std::sqrt(v_hat) + eps);
}

LagrangeMultiplier::LagrangeMultiplier(const proto::AlgorithmConfig& config)
    : lr_(config.lagrange_lr()),
      limit_(config.cost_limit()),
      max_(config.lambda_max()),
      lambda_(config.lagrange_init()),
      window_(static_cast<size_t>(std::max(1, config.lagrange_window())), 0.0) {}

void LagrangeMultiplier::RecordEpisode(std::span<const double> robot_costs) {
  if (robot_costs.empty()) return;
  double mean = 0;
  for (double c : robot_costs) mean += c;
  mean /= static_cast<double>(robot_costs.size());
  window_[static_cast<size_t>(episodes_) % window_.size()] = mean;
  episodes_ += 1;
}

double LagrangeMultiplier::window_cost() const {
  const size_t n = std::min(window_.size(), static_cast<size_t>(episodes_));
  if (n == 0) return 0.0;
  double sum = 0;
  for (size_t k = 0; k < n; ++k) sum += window_[k];
  return sum / static_cast<double>(n);
}

void LagrangeMultiplier::Step() {
  if (episodes_ == 0) return;
  // d/dlambda of -lambda (J_C - d).
  lambda_ += adam_.Step(-(window_cost() - limit_), lr_);
  lambda_ = std::clamp(lambda_, 0.0, max_);
}

void LagrangeMultiplier::AddTo(const std::string& name, bool with_schedule,
                               CheckpointParts* parts) {
  parts->scalars.push_back({name, &lambda_});
  if (!with_schedule) return;
  parts->scalars.insert(parts->scalars.end(), {{name + "_m", &adam_.m},
                                               {name + "_v", &adam_.v},
                                               {name + "_t", &adam_.t},
                                               {name + "_episodes", &episodes_}});
  for (size_t k = 0; k < window_.size(); ++k) {
    parts->scalars.push_back({absl::StrCat(name, "_window.", k), &window_[k]});
  }
}

}  // namespace ubsrl::algo
