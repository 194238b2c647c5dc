#include "common/algo/lagrangian.h"

#include <algorithm>

#include "common/nn/loss.h"

namespace ubsrl::algo {

float FitCostCritic(const Batch& batch, int robot, float gamma_c, const JointInput& in,
                    const JointInput& next_in, nn::Mlp* qc, nn::Mlp* qc_target,
                    std::span<float> target, std::span<float> grad, std::span<float> td) {
  const int n = batch.size();
  auto qct = qc_target->Forward(next_in.view());
  auto cost = batch.cost(robot);
  auto done = batch.done();
  for (int b = 0; b < n; ++b) target[b] = cost(b) + gamma_c * (1.0f - done(b)) * qct(0, b);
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

double LagrangeStep(double lambda, std::span<const double> robot_costs,
                    const proto::AlgorithmConfig& config) {
  if (robot_costs.empty()) return lambda;
  double mean = 0;
  for (double c : robot_costs) mean += c;
  mean /= static_cast<double>(robot_costs.size());
  return std::clamp(lambda + config.lagrange_lr() * (mean - config.cost_limit()), 0.0,
                    config.lambda_max());
}

}  // namespace ubsrl::algo
