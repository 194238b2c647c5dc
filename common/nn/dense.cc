#include "common/nn/dense.h"

#include "common/check.h"

namespace ubsrl::nn {

Dense::Dense(int in, int out, Activation activation, int max_batch)
    : in_(in), out_(out), activation_(activation) {
  UBSRL_CHECK(in >= 1 && out >= 1, "Dense: layer sizes must be positive");
  UBSRL_CHECK(max_batch >= 1, "Dense: max_batch must be positive");
  output_.resize(out_, max_batch);
  output_grad_.resize(out_, max_batch);
}

void Dense::Reserve(int max_batch, GemmWorkspace* workspace) {
  if (max_batch > capacity()) {
    output_.resize(out_, max_batch);
    output_grad_.resize(out_, max_batch);
    batch_ = 0;
  }
  workspace->Reserve(out_, max_batch, in_);  // Forward: W x
  workspace->Reserve(out_, in_, max_batch);  // dW += dz x^T
  workspace->Reserve(in_, max_batch, out_);  // dx = W^T dz
}

ConstMatrixMap Dense::Forward(const DenseParams& params, const ConstMatrixRef& x,
                              GemmWorkspace* workspace) {
  UBSRL_CHECK(x.rows() == in_, "Dense::Forward: input rows != layer inputs");
  if (x.cols() > capacity()) Reserve(static_cast<int>(x.cols()), workspace);
  batch_ = static_cast<int>(x.cols());
  MatrixMap a(output_.data(), out_, batch_);
  a.colwise() = params.bias;
  Gemm(Transpose::kNo, params.weight, Transpose::kNo, x, GemmUpdate::kAdd, a, workspace);
  ApplyActivation(activation_, a);
  return output();
}

void Dense::Backward(const DenseParams& params, const ConstMatrixRef& x, DenseGrads* grads,
                     MatrixMap* dx, GemmWorkspace* workspace) {
  UBSRL_CHECK(batch_ > 0, "Dense::Backward without a Forward");
  UBSRL_CHECK(x.rows() == in_ && x.cols() == batch_,
              "Dense::Backward: x is not the input of the last Forward");
  MatrixMap dz = output_grad();
  BackpropActivation(activation_, output(), dz);
  if (grads != nullptr) {
    Gemm(Transpose::kNo, dz, Transpose::kYes, x, GemmUpdate::kAdd, grads->weight, workspace);
    grads->bias += dz.rowwise().sum();
  }
  if (dx != nullptr) {
    UBSRL_CHECK(dx->rows() == in_ && dx->cols() == batch_, "Dense::Backward: dx shape");
    Gemm(Transpose::kYes, params.weight, Transpose::kNo, dz, GemmUpdate::kAssign, *dx, workspace);
  }
}

}  // namespace ubsrl::nn
