#include "common/nn/grad_clip.h"

#include <catch2/catch.hpp>
#include <limits>

namespace ubsrl::nn {
namespace {

TEST_CASE("ClipGradNorm scales to the global norm and returns the norm before clipping",
          "[nn][grad_clip]") {
  Mlp a({1, 1}, Activation::kIdentity, Activation::kIdentity);
  Mlp b({1, 1}, Activation::kIdentity, Activation::kIdentity);
  const ParameterSet set{&a, &b};
  a.gradients() << 3.0f, 0.0f;
  b.gradients() << 0.0f, 4.0f;  // global norm 5

  SECTION("above max_norm") {
    CHECK(ClipGradNorm(set, 1.0f) == Approx(5.0));
    CHECK(set.GradNorm() == Approx(1.0).epsilon(1e-5));
    CHECK(a.gradients()[0] == Approx(0.6).epsilon(1e-5));
    CHECK(b.gradients()[1] == Approx(0.8).epsilon(1e-5));
  }
  SECTION("at or below max_norm nothing changes") {
    CHECK(ClipGradNorm(set, 5.0f) == Approx(5.0));
    CHECK(ClipGradNorm(set, 10.0f) == Approx(5.0));
    CHECK(a.gradients()[0] == 3.0f);
    CHECK(b.gradients()[1] == 4.0f);
  }
  SECTION("a non-finite norm is returned and the gradients are left alone") {
    a.gradients()[1] = std::numeric_limits<float>::quiet_NaN();
    CHECK(std::isnan(ClipGradNorm(set, 1.0f)));
    CHECK(a.gradients()[0] == 3.0f);
    CHECK(b.gradients()[1] == 4.0f);
  }
}

}  // namespace
}  // namespace ubsrl::nn
