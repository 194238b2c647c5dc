// One fully connected layer over a batch of columns: a = f(W x + b), with W out x in,
// b out, x in x B, a out x B.
//
// A Dense owns only its activation buffers; its parameters live in the flat storage of the
// network that holds it (mlp.h) and come in as DenseParams / DenseGrads views, so a whole
// network is one contiguous vector for the optimizer, target updates and snapshots.
//
// Buffers hold `capacity()` columns. Forward() with more columns grows them (the only
// allocation); at or below capacity Forward() and Backward() allocate nothing.
// Thread-safety: not thread-safe; one thread at a time. Complexity: Forward O(in out B),
// Backward up to twice that.
#ifndef UBSRL_COMMON_NN_DENSE_H_
#define UBSRL_COMMON_NN_DENSE_H_

#include <cstdint>

#include "common/nn/activation.h"
#include "common/nn/eigen_types.h"
#include "common/nn/gemm.h"

namespace ubsrl::nn {

struct DenseParams {
  ConstMatrixMap weight;  // out x in
  ConstVectorMap bias;    // out
};

struct DenseGrads {
  MatrixMap weight;  // out x in, dL/dW
  VectorMap bias;    // out, dL/db
};

class Dense {
 public:
  // in, out >= 1; max_batch >= 1 (CHECKed).
  Dense(int in, int out, Activation activation, int max_batch);

  int in() const { return in_; }
  int out() const { return out_; }
  Activation activation() const { return activation_; }
  // out * in weights followed by out biases.
  int64_t parameter_count() const { return int64_t{out_} * (in_ + 1); }
  int capacity() const { return static_cast<int>(output_.cols()); }
  // Columns of the last Forward(); 0 before the first one and after a growing Reserve().
  int batch() const { return batch_; }

  // Grows the buffers to `max_batch` columns (invalidating the last Forward) and makes
  // `workspace` large enough for this layer's three products at that batch.
  void Reserve(int max_batch, GemmWorkspace* workspace);

  // a = f(W x + b) for x (in x B). Returns a view of the owned output, valid until the next
  // Forward() or Reserve().
  ConstMatrixMap Forward(const DenseParams& params, const ConstMatrixRef& x,
                         GemmWorkspace* workspace);
  // The output of the last Forward(), out x batch().
  ConstMatrixMap output() const { return ConstMatrixMap(output_.data(), out_, batch_); }
  // Where the caller writes dL/da (out x batch()) before Backward().
  MatrixMap output_grad() { return MatrixMap(output_grad_.data(), out_, batch_); }

  // Backpropagates output_grad() through the last Forward(), whose input `x` the caller
  // passes again (same values). Turns output_grad() into dL/dz in place; when `grads` is
  // set, ADDS dL/dW = dz x^T and dL/db = sum_b dz to it; when `dx` is set, WRITES
  // dL/dx = W^T dz (in x batch()) into it. `dx` must not alias x or output_grad().
  void Backward(const DenseParams& params, const ConstMatrixRef& x, DenseGrads* grads,
                MatrixMap* dx, GemmWorkspace* workspace);

 private:
  int in_;
  int out_;
  Activation activation_;
  int batch_ = 0;
  Matrix output_;       // out x capacity: a
  Matrix output_grad_;  // out x capacity: dL/da, then dL/dz
};

}  // namespace ubsrl::nn

#endif  // UBSRL_COMMON_NN_DENSE_H_
