#include "common/nn/dense.h"

#include <catch2/catch.hpp>

#include "common/nn/init.h"
#include "common/nn/mlp.h"
#include "tests/common/nn/gradient_check.h"

namespace ubsrl::nn {
namespace {

using testing::RandomMatrix;

TEST_CASE("Dense layer gradients match finite differences for every activation",
          "[nn][dense][gradcheck]") {
  for (Activation act : {Activation::kIdentity, Activation::kRelu, Activation::kTanh}) {
    INFO("activation " << ActivationName(act));
    Rng rng(10 + static_cast<int>(act));
    Mlp layer({6, 5}, act, act, 4);  // exactly one Dense layer
    InitUniformFanIn(&rng, &layer);
    testing::CheckMlpGradients(&layer, RandomMatrix(&rng, 6, 4), RandomMatrix(&rng, 5, 4));
  }
}

// A Dense over parameters owned by the test: W (3 x 2) then b (3).
struct OwnedLayer {
  Vector params = Vector::LinSpaced(9, -1.0f, 1.0f);
  Vector grads = Vector::Zero(9);
  DenseParams Params() const {
    return {ConstMatrixMap(params.data(), 3, 2), ConstVectorMap(params.data() + 6, 3)};
  }
  DenseGrads Grads() { return {MatrixMap(grads.data(), 3, 2), VectorMap(grads.data() + 6, 3)}; }
};

TEST_CASE("Dense computes f(W x + b) and honours the optional outputs of Backward", "[nn][dense]") {
  OwnedLayer p;
  GemmWorkspace ws;
  Dense dense(2, 3, Activation::kRelu, 1);
  CHECK(dense.parameter_count() == 9);
  Matrix x(2, 2);
  x << 1.0f, -1.0f, 0.5f, 2.0f;
  const Matrix y = dense.Forward(p.Params(), x, &ws);  // grows from capacity 1 to 2
  CHECK(dense.capacity() == 2);
  CHECK(dense.batch() == 2);
  const Matrix z = (p.Params().weight * x).colwise() + Vector(p.Params().bias);
  CHECK(y.isApprox(z.cwiseMax(0.0f)));

  // Without grads and dx, Backward only converts dL/da into dL/dz.
  dense.output_grad().setOnes();
  dense.Backward(p.Params(), x, nullptr, nullptr, &ws);
  CHECK(p.grads.isZero());
  const Matrix dz = dense.output_grad();
  CHECK(dz == (z.array() > 0.0f).cast<float>().matrix());

  // With both: grads are ADDED, dx is written.
  DenseGrads grads = p.Grads();
  Matrix dx_storage = Matrix::Constant(2, 2, 7.0f);
  MatrixMap dx(dx_storage.data(), 2, 2);
  for (int i = 0; i < 2; ++i) {
    dense.output_grad().setOnes();
    dense.Backward(p.Params(), x, &grads, &dx, &ws);
  }
  CHECK(grads.weight.isApprox(2.0f * dz * x.transpose()));
  CHECK(grads.bias.isApprox(2.0f * dz.rowwise().sum()));
  CHECK(dx.isApprox(p.Params().weight.transpose() * dz));
}

}  // namespace
}  // namespace ubsrl::nn
