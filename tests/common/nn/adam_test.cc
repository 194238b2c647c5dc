#include "common/nn/adam.h"

#include <catch2/catch.hpp>

#include "common/nn/init.h"
#include "common/nn/mlp.h"
#include "tests/common/nn/gradient_check.h"

namespace ubsrl::nn {
namespace {

// A 1 -> 1 linear layer: parameters (w, b).
Mlp Scalar(float w, float b) {
  Mlp net({1, 1}, Activation::kIdentity, Activation::kIdentity);
  net.parameters() << w, b;
  return net;
}

TEST_CASE("Adam matches a hand-computed two-step update", "[nn][adam]") {
  Mlp net = Scalar(1.0f, -0.5f);
  Adam adam(ParameterSet{&net}, {.learning_rate = 0.1f});
  CHECK(adam.options().beta1 == 0.9f);
  CHECK(adam.options().beta2 == 0.999f);
  CHECK(adam.options().epsilon == 1e-8f);

  // Step 1, g = (0.5, 2): m = 0.1 g, v = 0.001 g^2, m_hat = g, v_hat = g^2, so each
  // parameter moves by lr * g / (|g| + eps) = 0.1: w = 0.9, b = -0.6.
  net.gradients() << 0.5f, 2.0f;
  adam.Step();
  CHECK(adam.step_count() == 1);
  CHECK(net.parameters()[0] == Approx(0.9).epsilon(1e-6));
  CHECK(net.parameters()[1] == Approx(-0.6).epsilon(1e-6));

  // Step 2, g = (-1, 0.1):
  //  w: m = 0.045 - 0.1 = -0.055, v = 0.00024975 + 0.001 = 0.00124975,
  //     m_hat = -0.055 / 0.19 = -0.2894737, v_hat = 0.00124975 / 0.001999 = 0.6251876,
  //     w = 0.9 + 0.1 * 0.2894737 / 0.7906887 = 0.9366104.
  //  b: m = 0.18 + 0.01 = 0.19, v = 0.003996 + 0.00001 = 0.004006,
  //     m_hat = 1, v_hat = 2.0040020, b = -0.6 - 0.1 / 1.4156278 = -0.6706400.
  net.gradients() << -1.0f, 0.1f;
  adam.Step();
  CHECK(adam.step_count() == 2);
  CHECK(net.parameters()[0] == Approx(0.9366104).epsilon(1e-6));
  CHECK(net.parameters()[1] == Approx(-0.6706400).epsilon(1e-6));
  // The moments carry float's 1 - 0.999f = 1.00005e-3 (the bias correction cancels it in
  // the update above).
  CHECK(adam.first_moment()[0] == Approx(-0.055).epsilon(1e-5));
  CHECK(adam.second_moment()[1] == Approx(0.004006).epsilon(1e-4));
  // Step() leaves the gradients in place.
  CHECK(net.gradients()[0] == -1.0f);
}

TEST_CASE("Adam over two networks equals one Adam per network", "[nn][adam]") {
  Rng rng(50);
  Mlp a({3, 4, 1}, Activation::kRelu, Activation::kIdentity);
  Mlp b({2, 5, 2}, Activation::kTanh, Activation::kIdentity);
  InitUniformFanIn(&rng, &a);
  InitUniformFanIn(&rng, &b);
  Mlp a2 = a;
  Mlp b2 = b;
  Adam joint(ParameterSet{&a, &b}, {.learning_rate = 1e-2f});
  Adam only_a(ParameterSet{&a2}, {.learning_rate = 1e-2f});
  Adam only_b(ParameterSet{&b2}, {.learning_rate = 1e-2f});
  CHECK(joint.parameters().size() == a.parameter_count() + b.parameter_count());
  for (int step = 0; step < 3; ++step) {
    a.gradients() = testing::RandomMatrix(&rng, static_cast<int>(a.parameter_count()), 1);
    b.gradients() = testing::RandomMatrix(&rng, static_cast<int>(b.parameter_count()), 1);
    a2.gradients() = a.gradients();
    b2.gradients() = b.gradients();
    joint.Step();
    only_a.Step();
    only_b.Step();
  }
  CHECK(a.parameters() == a2.parameters());
  CHECK(b.parameters() == b2.parameters());
}

TEST_CASE("Adam learning rate and state can be replaced", "[nn][adam]") {
  Mlp net = Scalar(0.0f, 0.0f);
  Adam adam(ParameterSet{&net});
  CHECK(adam.options().learning_rate == 1e-4f);
  adam.set_learning_rate(0.5f);
  CHECK(adam.options().learning_rate == 0.5f);
  adam.SetState(7, Vector::Constant(2, 0.25f), Vector::Constant(2, 4.0f));
  CHECK(adam.step_count() == 7);
  CHECK(adam.first_moment() == Vector::Constant(2, 0.25f));
  CHECK(adam.second_moment() == Vector::Constant(2, 4.0f));
}

}  // namespace
}  // namespace ubsrl::nn
