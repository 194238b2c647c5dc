#include "common/nn/loss.h"

#include <catch2/catch.hpp>
#include <vector>

#include "common/nn/init.h"
#include "common/nn/mlp.h"
#include "tests/common/nn/gradient_check.h"

namespace ubsrl::nn {
namespace {

using testing::RandomMatrix;

TEST_CASE("WeightedMse loss and gradient and TD errors by hand", "[nn][loss]") {
  const std::vector<float> q = {1.0f, 2.0f, 3.0f};
  const std::vector<float> y = {0.0f, 2.0f, 5.0f};
  const std::vector<float> w = {1.0f, 0.5f, 2.0f};
  std::vector<float> grad(3), td(3);
  // (1 * 1 + 0.5 * 0 + 2 * 4) / 3 = 3; grad = 2 w (q - y) / 3.
  CHECK(WeightedMse(q, y, w, grad, td) == Approx(3.0));
  CHECK(td == std::vector<float>{-1.0f, 0.0f, 2.0f});
  CHECK(grad[0] == Approx(2.0 / 3.0));
  CHECK(grad[1] == 0.0f);
  CHECK(grad[2] == Approx(-8.0 / 3.0));
  // No weights = all 1: (1 + 0 + 4) / 3.
  CHECK(WeightedMse(q, y, {}, grad, td) == Approx(5.0 / 3.0));
  CHECK(grad[2] == Approx(-4.0 / 3.0));
  CHECK(td == std::vector<float>{-1.0f, 0.0f, 2.0f});
}

TEST_CASE("Critic loss gradient (WeightedMse through an Mlp) matches finite differences",
          "[nn][loss][gradcheck]") {
  Rng rng(40);
  constexpr int kBatch = 6;
  Mlp critic({5, 12, 1}, Activation::kRelu, Activation::kIdentity, kBatch);
  InitUniformFanIn(&rng, &critic);
  const Matrix x = RandomMatrix(&rng, 5, kBatch);
  const Matrix y = RandomMatrix(&rng, 1, kBatch);
  Matrix w = RandomMatrix(&rng, 1, kBatch, 0.5);
  w.array() += 0.5f;  // importance weights in (0, 1]

  const ConstMatrixMap q = critic.Forward(x);
  Matrix grad(1, kBatch), td(1, kBatch);
  const float loss = WeightedMse({q.data(), kBatch}, {y.data(), kBatch}, {w.data(), kBatch},
                                 {grad.data(), kBatch}, {td.data(), kBatch});
  CHECK(Matrix(td).isApprox(y - Matrix(q)));
  critic.ZeroGrad();
  const Matrix dx = critic.Backward(grad);

  const testing::ReferenceMlp ref(critic);
  const auto reference_loss = [&](const Eigen::VectorXd& p, const Eigen::MatrixXd& input) {
    const Eigen::ArrayXXd d = ref.Forward(p, input).array() - y.cast<double>().array();
    return (w.cast<double>().array() * d.square()).sum() / kBatch;
  };
  const Eigen::MatrixXd xd = x.cast<double>();
  CHECK(loss == Approx(reference_loss(ref.params, xd)).epsilon(1e-5));
  testing::CheckGradient(
      critic.gradients().cast<double>(),
      testing::NumericalGradient([&](const Eigen::VectorXd& p) { return reference_loss(p, xd); },
                                 ref.params));
  testing::CheckGradient(testing::Flat(dx), testing::NumericalGradient(
                                                [&](const Eigen::VectorXd& v) {
                                                  return reference_loss(
                                                      ref.params, testing::Unflat(v, 5, kBatch));
                                                },
                                                testing::Flat(x)));
}

}  // namespace
}  // namespace ubsrl::nn
