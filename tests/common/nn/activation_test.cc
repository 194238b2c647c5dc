#include "common/nn/activation.h"

#include <catch2/catch.hpp>
#include <cmath>

namespace ubsrl::nn {
namespace {

TEST_CASE("Activation names round-trip", "[nn][activation]") {
  for (Activation a : {Activation::kIdentity, Activation::kRelu, Activation::kTanh}) {
    const auto parsed = ParseActivation(ActivationName(a));
    REQUIRE(parsed.has_value());
    CHECK(*parsed == a);
  }
  CHECK(ActivationName(Activation::kRelu) == "relu");
  CHECK_FALSE(ParseActivation("ReLU").has_value());
  CHECK_FALSE(ParseActivation("").has_value());
}

TEST_CASE("Activations and their derivatives from the output", "[nn][activation]") {
  Matrix z(2, 3);
  z << -2.0f, -0.5f, 0.0f, 0.25f, 1.0f, 3.0f;
  const Matrix g0 = Matrix::Constant(2, 3, 2.0f);

  Matrix a = z;
  ApplyActivation(Activation::kIdentity, MatrixMap(a.data(), 2, 3));
  CHECK(a == z);
  Matrix g = g0;
  BackpropActivation(Activation::kIdentity, ConstMatrixMap(a.data(), 2, 3),
                     MatrixMap(g.data(), 2, 3));
  CHECK(g == g0);

  a = z;
  ApplyActivation(Activation::kRelu, MatrixMap(a.data(), 2, 3));
  g = g0;
  BackpropActivation(Activation::kRelu, ConstMatrixMap(a.data(), 2, 3), MatrixMap(g.data(), 2, 3));
  for (Index i = 0; i < z.size(); ++i) {
    CHECK(a.data()[i] == std::max(0.0f, z.data()[i]));
    CHECK(g.data()[i] == (z.data()[i] > 0.0f ? 2.0f : 0.0f));  // 0 at the kink
  }

  a = z;
  ApplyActivation(Activation::kTanh, MatrixMap(a.data(), 2, 3));
  g = g0;
  BackpropActivation(Activation::kTanh, ConstMatrixMap(a.data(), 2, 3), MatrixMap(g.data(), 2, 3));
  for (Index i = 0; i < z.size(); ++i) {
    const double t = std::tanh(static_cast<double>(z.data()[i]));
    CHECK(a.data()[i] == Approx(t).margin(1e-6));
    CHECK(g.data()[i] == Approx(2.0 * (1.0 - t * t)).margin(1e-5));
  }
}

}  // namespace
}  // namespace ubsrl::nn
