#include "common/nn/mlp.h"

#include <catch2/catch.hpp>

#include "common/nn/init.h"
#include "tests/common/nn/gradient_check.h"

namespace ubsrl::nn {
namespace {

using testing::RandomMatrix;

TEST_CASE("Mlp layout and parameter count and views", "[nn][mlp]") {
  Mlp net({66, 256, 256, 1}, Activation::kRelu, Activation::kIdentity);
  CHECK(net.num_layers() == 3);
  CHECK(net.input_size() == 66);
  CHECK(net.output_size() == 1);
  CHECK(net.parameter_count() == 256 * 67 + 256 * 257 + 257);
  CHECK(net.parameters().isZero());
  CHECK(net.layer(0).activation() == Activation::kRelu);
  CHECK(net.layer(2).activation() == Activation::kIdentity);
  // Layer 1's W starts right after layer 0's b, in the flat vector.
  net.bias(0)[255] = 1.0f;
  net.weight(1)(0, 0) = 2.0f;
  CHECK(net.parameters()[256 * 66 + 255] == 1.0f);
  CHECK(net.parameters()[256 * 67] == 2.0f);
  net.weight_grad(2)(0, 3) = 3.0f;
  CHECK(net.gradients()[256 * 67 + 256 * 257 + 3] == 3.0f);
}

TEST_CASE("Mlp gradients (parameters and input) match finite differences", "[nn][mlp][gradcheck]") {
  for (Activation hidden : {Activation::kRelu, Activation::kTanh}) {
    for (Activation output : {Activation::kIdentity, Activation::kTanh}) {
      INFO("hidden " << ActivationName(hidden) << " output " << ActivationName(output));
      Rng rng(20);
      Mlp net({5, 8, 7, 3}, hidden, output, 6);
      InitUniformFanIn(&rng, &net);
      testing::CheckMlpGradients(&net, RandomMatrix(&rng, 5, 6), RandomMatrix(&rng, 3, 6));
    }
  }
}

TEST_CASE("Backprop modes compute their part and agree with kAll", "[nn][mlp]") {
  Rng rng(21);
  Mlp net({4, 9, 2}, Activation::kRelu, Activation::kIdentity, 5);
  InitUniformFanIn(&rng, &net);
  const Matrix x = RandomMatrix(&rng, 4, 5);
  const Matrix dy = RandomMatrix(&rng, 2, 5);
  net.Forward(x);
  net.ZeroGrad();
  const Matrix dx_all = net.Backward(dy, Backprop::kAll);
  const Vector grads_all = net.gradients();

  net.ZeroGrad();
  const Matrix dx_input = net.Backward(dy, Backprop::kInputOnly);
  CHECK(net.gradients().isZero());
  CHECK(dx_input == dx_all);

  net.ZeroGrad();
  CHECK(net.Backward(dy, Backprop::kParametersOnly).cols() == 0);
  CHECK(net.gradients() == grads_all);

  // Gradients accumulate: a second backward (no new forward) doubles them.
  net.Backward(dy, Backprop::kParametersOnly);
  CHECK(net.gradients().isApprox(2.0f * grads_all));
}

TEST_CASE("Mlp batch columns are independent and larger batches grow the buffers", "[nn][mlp]") {
  Rng rng(22);
  Mlp net({3, 16, 2}, Activation::kTanh, Activation::kIdentity, 4);
  InitUniformFanIn(&rng, &net);
  CHECK(net.capacity() == 4);
  const Matrix x = RandomMatrix(&rng, 3, 10);
  const Matrix y = net.Forward(x);  // 10 > capacity 4
  CHECK(net.capacity() == 10);
  REQUIRE(y.rows() == 2);
  REQUIRE(y.cols() == 10);
  for (int b = 0; b < 10; ++b) {
    const Matrix yb = net.Forward(x.col(b));
    CHECK((yb - y.col(b)).cwiseAbs().maxCoeff() < 1e-6f);
  }
  // Blocks of a larger matrix (outer stride != rows) are valid inputs.
  const Matrix wide = RandomMatrix(&rng, 7, 10);
  const Matrix from_block = net.Forward(wide.middleRows(2, 3));
  const Matrix from_copy = net.Forward(Matrix(wide.middleRows(2, 3)));
  CHECK(from_block == from_copy);
}

TEST_CASE("A copied Mlp is independent of its source", "[nn][mlp]") {
  Rng rng(23);
  Mlp net({3, 4, 1}, Activation::kTanh, Activation::kIdentity);
  InitUniformFanIn(&rng, &net);
  const Matrix x = RandomMatrix(&rng, 3, 2);
  const Matrix y = net.Forward(x);
  const Vector params = net.parameters();

  Mlp copy = net;
  CHECK(copy.SameArchitecture(net));
  CHECK(copy.parameters() == params);
  CHECK(Matrix(copy.output()) == y);  // buffers are copied too
  copy.weight(0)(0, 0) += 1.0f;
  copy.Forward(RandomMatrix(&rng, 3, 2));
  CHECK(net.parameters() == params);
  CHECK(Matrix(net.output()) == y);
  CHECK(Matrix(copy.Forward(x)) != y);

  CHECK_FALSE(Mlp({3, 4, 1}, Activation::kRelu, Activation::kIdentity).SameArchitecture(net));
  CHECK_FALSE(Mlp({3, 5, 1}, Activation::kTanh, Activation::kIdentity).SameArchitecture(net));
}

}  // namespace
}  // namespace ubsrl::nn
