#include "common/nn/init.h"

#include <catch2/catch.hpp>
#include <cmath>

namespace ubsrl::nn {
namespace {

TEST_CASE("InitUniformFanIn is deterministic and bounded by 1/sqrt(fan_in)", "[nn][init]") {
  const auto make = [](uint64_t seed) {
    Mlp net({66, 256, 1}, Activation::kRelu, Activation::kIdentity);
    net.gradients().setOnes();
    Rng rng(seed);
    InitUniformFanIn(&rng, &net);
    return net;
  };
  const Mlp a = make(7);
  const Mlp b = make(7);
  const Mlp c = make(8);
  CHECK(a.parameters() == b.parameters());
  CHECK(a.parameters() != c.parameters());
  CHECK(a.gradients().isZero());

  for (int l = 0; l < a.num_layers(); ++l) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(a.layer(l).in()));
    CHECK(a.weight(l).cwiseAbs().maxCoeff() <= bound);
    CHECK(a.bias(l).cwiseAbs().maxCoeff() <= bound);
    // Uniform on [-k, k]: the largest |value| of many draws is close to k, the mean near 0.
    CHECK(a.weight(l).cwiseAbs().maxCoeff() > 0.9 * bound);
    CHECK(std::abs(a.weight(l).mean()) < 0.05 * bound);
  }

  // Draw order: layer 0's W in column-major order first.
  Rng rng(7);
  const double bound0 = 1.0 / std::sqrt(66.0);
  CHECK(a.weight(0)(0, 0) == static_cast<float>(rng.Uniform(-bound0, bound0)));
  CHECK(a.weight(0)(1, 0) == static_cast<float>(rng.Uniform(-bound0, bound0)));
}

}  // namespace
}  // namespace ubsrl::nn
