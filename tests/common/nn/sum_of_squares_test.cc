#include "common/nn/sum_of_squares.h"

#include <catch2/catch.hpp>

#include "common/nn/init.h"
#include "common/nn/mlp.h"
#include "tests/common/nn/gradient_check.h"

namespace ubsrl::nn {
namespace {

using testing::RandomMatrix;

TEST_CASE("SumOfSquaresHead computes sum_j h_j^2 and 2 h dl", "[nn][sum_of_squares]") {
  SumOfSquaresHead head(2);
  Matrix h(2, 3);
  h << 1.0f, -2.0f, 0.0f, 3.0f, 0.5f, 0.0f;
  const Matrix l = head.Forward(h);  // grows from capacity 1
  CHECK(head.capacity() == 3);
  REQUIRE(l.rows() == 1);
  REQUIRE(l.cols() == 3);
  CHECK(l(0, 0) == 10.0f);
  CHECK(l(0, 1) == 4.25f);
  CHECK(l(0, 2) == 0.0f);
  Matrix dl(1, 3);
  dl << 1.0f, -1.0f, 2.0f;
  const Matrix dh = head.Backward(h, dl);
  Matrix expected(2, 3);
  expected << 2.0f, 4.0f, 0.0f, 6.0f, -1.0f, 0.0f;
  CHECK(dh == expected);
}

TEST_CASE(
    "Lyapunov critic (Mlp + sum of squares) is non-negative and its gradients match "
    "finite differences",
    "[nn][sum_of_squares][gradcheck]") {
  Rng rng(30);
  Mlp net({6, 10, 4}, Activation::kRelu, Activation::kIdentity, 5);
  InitUniformFanIn(&rng, &net);
  SumOfSquaresHead head(4, 5);
  const Matrix x = RandomMatrix(&rng, 6, 5);
  const Matrix probe = RandomMatrix(&rng, 1, 5);  // dLoss/dl

  const ConstMatrixMap h = net.Forward(x);
  const Matrix l = head.Forward(h);
  CHECK((l.array() >= 0.0f).all());
  net.ZeroGrad();
  const Matrix dx = net.Backward(head.Backward(h, probe));

  // Reference: loss = sum_b probe_b * sum_j h_jb^2, in double.
  const testing::ReferenceMlp ref(net);
  const Eigen::MatrixXd xd = x.cast<double>();
  const Eigen::ArrayXXd pd = probe.cast<double>().array();
  const auto loss = [&](const Eigen::VectorXd& p, const Eigen::MatrixXd& input) {
    return (ref.Forward(p, input).colwise().squaredNorm().array() * pd).sum();
  };
  CHECK(std::abs((l.cast<double>().array() * pd).sum() - loss(ref.params, xd)) < 1e-5);
  testing::CheckGradient(net.gradients().cast<double>(),
                         testing::NumericalGradient(
                             [&](const Eigen::VectorXd& p) { return loss(p, xd); }, ref.params));
  testing::CheckGradient(testing::Flat(dx), testing::NumericalGradient(
                                                [&](const Eigen::VectorXd& v) {
                                                  return loss(ref.params, testing::Unflat(v, 6, 5));
                                                },
                                                testing::Flat(x)));
}

}  // namespace
}  // namespace ubsrl::nn
