// A multilayer perceptron: a stack of Dense layers (dense.h) over batches of columns, e.g.
// sizes {66, 256, 256, 1} = 66 inputs, two hidden layers of 256, one output.
//
// Parameters and gradients live in two flat vectors with one layout: for each layer in
// order, W (out x in, column-major) then b (out). parameters() / gradients() view them
// whole (optimizer, clipping, target updates, snapshots); weight(l) / bias(l) per layer.
// A new Mlp has all parameters zero; initialize it (init.h) before use.
//
// Forward() copies its input (the caller may reuse its buffer before Backward()) and keeps
// every layer's output in member buffers sized for `capacity()` columns, so Backward() can
// follow; Backward() ADDS parameter gradients (ZeroGrad() clears them) and returns dL/dx,
// e.g. dQ/da for an actor update. After Reserve(B), batches of up to B columns allocate
// nothing; a larger batch grows the buffers once. Memory beyond the 2 P parameters and
// gradients: (2 in + 2 sum(out)) B floats of activations plus a GEMM workspace of at most
// 2 max(out in, out B, in B) floats over the layers (1 MiB for {66, 256, 256, 1} at 512).
//
// Copyable (a target network starts as a copy) and movable. Thread-safety: not
// thread-safe; concurrent const access is fine. Complexity: Forward 2 * P * B flops for
// P weights; Backward about twice that (less when a Backprop mode skips a part).
#ifndef UBSRL_COMMON_NN_MLP_H_
#define UBSRL_COMMON_NN_MLP_H_

#include <cstdint>
#include <vector>

#include "common/nn/activation.h"
#include "common/nn/dense.h"
#include "common/nn/eigen_types.h"
#include "common/nn/gemm.h"

namespace ubsrl::nn {

// What Backward() computes.
enum class Backprop {
  kAll,             // parameter gradients and dL/dx
  kParametersOnly,  // parameter gradients (critic and actor losses); no dL/dx
  kInputOnly,       // dL/dx only, e.g. dQ/da through a critic during the actor update
};

class Mlp {
 public:
  // sizes = {inputs, hidden..., outputs}: at least 2 entries, all >= 1 (CHECKed). Hidden
  // layers use `hidden`, the last layer `output`.
  Mlp(std::vector<int> sizes, Activation hidden, Activation output, int max_batch = 1);

  const std::vector<int>& sizes() const { return sizes_; }
  int input_size() const { return sizes_.front(); }
  int output_size() const { return sizes_.back(); }
  int num_layers() const { return static_cast<int>(layers_.size()); }
  Activation hidden_activation() const { return hidden_; }
  Activation output_activation() const { return output_; }
  const Dense& layer(int l) const { return layers_[l]; }
  // Same sizes and activations (parameters may differ).
  bool SameArchitecture(const Mlp& other) const;

  int64_t parameter_count() const { return params_.size(); }
  int capacity() const { return static_cast<int>(input_.cols()); }
  // Sizes every buffer for `max_batch` columns; invalidates the last Forward() if it grows.
  void Reserve(int max_batch);

  // Y = net(X) for X (input_size() x B). Returns a view of the output (output_size() x B),
  // valid until the next Forward() or Reserve().
  ConstMatrixMap Forward(const ConstMatrixRef& x);
  ConstMatrixMap output() const { return layers_.back().output(); }

  // Backpropagates dY = dL/dY (output_size() x B, B of the last Forward()). Returns dL/dX
  // (input_size() x B, valid until the next Backward() or Reserve()), or an
  // input_size() x 0 view under kParametersOnly. Does not consume the forward state: a
  // second Backward() after one Forward() is valid.
  ConstMatrixMap Backward(const ConstMatrixRef& dy, Backprop mode = Backprop::kAll);

  void ZeroGrad() { grads_.setZero(); }

  // The arithmetic of this network's products (gemm.h); fp32 unless set. A copy keeps it.
  Precision precision() const { return workspace_.precision(); }
  void set_precision(Precision precision) { workspace_.set_precision(precision); }

  VectorMap parameters() { return VectorMap(params_.data(), params_.size()); }
  ConstVectorMap parameters() const { return ConstVectorMap(params_.data(), params_.size()); }
  VectorMap gradients() { return VectorMap(grads_.data(), grads_.size()); }
  ConstVectorMap gradients() const { return ConstVectorMap(grads_.data(), grads_.size()); }

  MatrixMap weight(int l) { return {params_.data() + offsets_[l], Rows(l), Cols(l)}; }
  ConstMatrixMap weight(int l) const { return {params_.data() + offsets_[l], Rows(l), Cols(l)}; }
  VectorMap bias(int l) { return {params_.data() + BiasOffset(l), Rows(l)}; }
  ConstVectorMap bias(int l) const { return {params_.data() + BiasOffset(l), Rows(l)}; }
  MatrixMap weight_grad(int l) { return {grads_.data() + offsets_[l], Rows(l), Cols(l)}; }
  VectorMap bias_grad(int l) { return {grads_.data() + BiasOffset(l), Rows(l)}; }

 private:
  Index Rows(int l) const { return sizes_[l + 1]; }
  Index Cols(int l) const { return sizes_[l]; }
  Index BiasOffset(int l) const { return offsets_[l] + Rows(l) * Cols(l); }
  DenseParams Params(int l) const { return {weight(l), bias(l)}; }

  std::vector<int> sizes_;
  Activation hidden_;
  Activation output_;
  std::vector<Dense> layers_;
  std::vector<Index> offsets_;  // start of layer l's W in params_ / grads_
  Vector params_;
  Vector grads_;
  Matrix input_;       // input_size() x capacity: the last Forward's X
  Matrix input_grad_;  // input_size() x capacity: the last Backward's dL/dX
  GemmWorkspace workspace_;
};

}  // namespace ubsrl::nn

#endif  // UBSRL_COMMON_NN_MLP_H_
