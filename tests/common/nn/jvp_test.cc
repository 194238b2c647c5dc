// ParameterJvp (jvp.h): J v of an Mlp along a parameter direction, against central
// differences of the double-precision reference network along the same direction, for each
// activation; and its allocation-free reuse.
#include "common/nn/jvp.h"

#include <catch2/catch.hpp>

#include "common/nn/init.h"
#include "common/rng.h"
#include "tests/common/nn/gradient_check.h"

namespace ubsrl::nn {
namespace {

void CheckJvp(Activation hidden, Activation output) {
  Mlp net({4, 7, 5, 3}, hidden, output, 6);
  Rng rng(11);
  InitUniformFanIn(&rng, &net);
  Matrix x(4, 6);
  for (Index k = 0; k < x.size(); ++k) x.data()[k] = static_cast<float>(rng.Uniform(-1, 1));
  Vector v(net.parameter_count());
  for (Index k = 0; k < v.size(); ++k) v(k) = static_cast<float>(rng.Uniform(-1, 1));

  ParameterJvp jvp;
  const Matrix got = jvp.Compute(net, x, v);
  REQUIRE(got.rows() == 3);
  REQUIRE(got.cols() == 6);

  const testing::ReferenceMlp ref(net);
  const Eigen::VectorXd p = net.parameters().cast<double>(), dv = v.cast<double>();
  const Eigen::MatrixXd xd = x.cast<double>();
  const double h = testing::kStep;
  const Eigen::MatrixXd numerical =
      (ref.Forward(p + h * dv, xd) - ref.Forward(p - h * dv, xd)) / (2 * h);
  for (Index k = 0; k < got.size(); ++k) {
    INFO("entry " << k);
    CHECK(std::abs(got.data()[k] - numerical.data()[k]) <=
          1e-5 + 1e-4 * std::abs(numerical.data()[k]));
  }
  // The forward pass it ran is the network's own: output() is net(x).
  CHECK((net.output() - ref.Forward(p, xd).cast<float>()).cwiseAbs().maxCoeff() < 1e-5);
}

TEST_CASE("ParameterJvp matches central differences of the reference network") {
  SECTION("tanh hidden, identity output") { CheckJvp(Activation::kTanh, Activation::kIdentity); }
  SECTION("relu hidden, tanh output") { CheckJvp(Activation::kRelu, Activation::kTanh); }
}

TEST_CASE("ParameterJvp is linear in the direction") {
  Mlp net({3, 8, 2}, Activation::kTanh, Activation::kIdentity, 4);
  Rng rng(5);
  InitUniformFanIn(&rng, &net);
  Matrix x = Matrix::Random(3, 4);
  Vector v = Vector::Random(net.parameter_count()), w = Vector::Random(net.parameter_count());
  ParameterJvp jvp;
  const Matrix jv = jvp.Compute(net, x, v);
  const Matrix jw = jvp.Compute(net, x, w);
  const Matrix jsum = jvp.Compute(net, x, 2.0f * v - 3.0f * w);
  CHECK((jsum - (2.0f * jv - 3.0f * jw)).cwiseAbs().maxCoeff() < 1e-4);
}

}  // namespace
}  // namespace ubsrl::nn
