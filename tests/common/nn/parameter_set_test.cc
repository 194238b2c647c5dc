#include "common/nn/parameter_set.h"

#include <catch2/catch.hpp>
#include <cmath>

namespace ubsrl::nn {
namespace {

TEST_CASE("ParameterSet views the flat storage of its networks", "[nn][parameter_set]") {
  Mlp a({2, 3}, Activation::kRelu, Activation::kIdentity);
  Mlp b({1, 2}, Activation::kRelu, Activation::kIdentity);
  ParameterSet set{&a};
  set.Add(&b);
  CHECK(set.size() == 9 + 4);
  REQUIRE(set.blocks().size() == 2);
  CHECK(set.blocks()[0].values == a.parameters().data());
  CHECK(set.blocks()[1].grads == b.gradients().data());
  CHECK(set.blocks()[1].size == 4);

  a.gradients().setConstant(1.0f);
  b.gradients().setConstant(2.0f);
  CHECK(set.GradNorm() == Approx(std::sqrt(9.0 * 1.0 + 4.0 * 4.0)));
  set.ZeroGrad();
  CHECK(a.gradients().isZero());
  CHECK(b.gradients().isZero());
  CHECK(ParameterSet().size() == 0);
}

}  // namespace
}  // namespace ubsrl::nn
