#include "common/nn/target_update.h"

#include <catch2/catch.hpp>

#include "common/nn/init.h"

namespace ubsrl::nn {
namespace {

TEST_CASE("SoftUpdate is Polyak averaging and HardUpdate copies", "[nn][target_update]") {
  Rng rng(60);
  Mlp source({3, 4, 2}, Activation::kRelu, Activation::kIdentity);
  Mlp target({3, 4, 2}, Activation::kRelu, Activation::kIdentity);
  InitUniformFanIn(&rng, &source);
  InitUniformFanIn(&rng, &target);
  target.gradients().setConstant(5.0f);
  const Vector before = target.parameters();

  SoftUpdate(source, 0.01f, &target);
  const Vector expected = 0.01f * source.parameters() + 0.99f * before;
  CHECK((target.parameters() - expected).cwiseAbs().maxCoeff() < 1e-7f);
  CHECK(target.gradients() == Vector::Constant(target.parameter_count(), 5.0f));

  const Vector averaged = target.parameters();
  SoftUpdate(source, 0.0f, &target);
  CHECK(target.parameters() == averaged);
  SoftUpdate(source, 1.0f, &target);
  CHECK(target.parameters() == source.parameters());

  InitUniformFanIn(&rng, &target);
  HardUpdate(source, &target);
  CHECK(target.parameters() == source.parameters());
}

}  // namespace
}  // namespace ubsrl::nn
