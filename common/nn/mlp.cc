#include "common/nn/mlp.h"

#include <utility>

#include "common/check.h"

namespace ubsrl::nn {

Mlp::Mlp(std::vector<int> sizes, Activation hidden, Activation output, int max_batch)
    : sizes_(std::move(sizes)), hidden_(hidden), output_(output) {
  UBSRL_CHECK(sizes_.size() >= 2, "Mlp: needs at least input and output sizes");
  UBSRL_CHECK(max_batch >= 1, "Mlp: max_batch must be positive");
  const int layers = static_cast<int>(sizes_.size()) - 1;
  Index total = 0;
  for (int l = 0; l < layers; ++l) {
    layers_.emplace_back(sizes_[l], sizes_[l + 1], l + 1 < layers ? hidden : output, 1);
    offsets_.push_back(total);
    total += layers_.back().parameter_count();
  }
  params_.setZero(total);
  grads_.setZero(total);
  input_.resize(input_size(), 1);
  input_grad_.resize(input_size(), 1);
  Reserve(max_batch);
}

bool Mlp::SameArchitecture(const Mlp& other) const {
  return sizes_ == other.sizes_ && hidden_ == other.hidden_ && output_ == other.output_;
}

void Mlp::Reserve(int max_batch) {
  UBSRL_CHECK(max_batch >= 1, "Mlp::Reserve: max_batch must be positive");
  if (max_batch > capacity()) {
    input_.resize(input_size(), max_batch);
    input_grad_.resize(input_size(), max_batch);
  }
  for (Dense& layer : layers_) layer.Reserve(max_batch, &workspace_);
}

ConstMatrixMap Mlp::Forward(const ConstMatrixRef& x) {
  UBSRL_CHECK(x.rows() == input_size(), "Mlp::Forward: input rows != input_size()");
  UBSRL_CHECK(x.cols() >= 1, "Mlp::Forward: empty batch");
  const int batch = static_cast<int>(x.cols());
  if (batch > capacity()) Reserve(batch);
  MatrixMap input(input_.data(), input_size(), batch);
  input = x;
  layers_[0].Forward(Params(0), input, &workspace_);
  for (int l = 1; l < num_layers(); ++l) {
    layers_[l].Forward(Params(l), layers_[l - 1].output(), &workspace_);
  }
  return output();
}

ConstMatrixMap Mlp::Backward(const ConstMatrixRef& dy, Backprop mode) {
  const int batch = layers_.back().batch();
  UBSRL_CHECK(batch > 0, "Mlp::Backward without a Forward");
  UBSRL_CHECK(dy.rows() == output_size() && dy.cols() == batch,
              "Mlp::Backward: dy is not output_size() x batch of the last Forward");
  layers_.back().output_grad() = dy;
  MatrixMap input_grad(input_grad_.data(), input_size(), batch);
  for (int l = num_layers() - 1; l >= 0; --l) {
    DenseGrads grads{weight_grad(l), bias_grad(l)};
    DenseGrads* grads_or_null = mode == Backprop::kInputOnly ? nullptr : &grads;
    if (l > 0) {
      MatrixMap dx = layers_[l - 1].output_grad();
      layers_[l].Backward(Params(l), layers_[l - 1].output(), grads_or_null, &dx, &workspace_);
    } else {
      const ConstMatrixMap input(input_.data(), input_size(), batch);
      layers_[0].Backward(Params(0), input, grads_or_null,
                          mode == Backprop::kParametersOnly ? nullptr : &input_grad, &workspace_);
    }
  }
  const int cols = mode == Backprop::kParametersOnly ? 0 : batch;
  return ConstMatrixMap(input_grad_.data(), input_size(), cols);
}

}  // namespace ubsrl::nn
