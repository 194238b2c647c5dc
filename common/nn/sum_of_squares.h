// The output head of the Lyapunov (safety-cost) critic: L = sum_j h_j^2 over the last layer
// h (dim x B) of an Mlp, so L >= 0 by construction (LAC, Han et al. 2020; UBSRL §4
// recovery tier). Typical use:
//   auto h = net.Forward(x);  auto l = head.Forward(h);          // l: 1 x B
//   auto dh = head.Backward(h, dl);  net.Backward(dh);           // dl = dLoss/dl, 1 x B
// Owns its output buffers (capacity columns; more columns grow them once, else no
// allocation). Stateless between calls: Backward() needs only h and dl.
// Thread-safety: not thread-safe. Complexity: O(dim B).
#ifndef UBSRL_COMMON_NN_SUM_OF_SQUARES_H_
#define UBSRL_COMMON_NN_SUM_OF_SQUARES_H_

#include "common/nn/eigen_types.h"

namespace ubsrl::nn {

class SumOfSquaresHead {
 public:
  // dim >= 1, max_batch >= 1 (CHECKed).
  explicit SumOfSquaresHead(int dim, int max_batch = 1);

  int dim() const { return dim_; }
  int capacity() const { return static_cast<int>(value_.cols()); }
  void Reserve(int max_batch);

  // l_b = sum_j h_jb^2 for h (dim x B). Returns a 1 x B view, valid until the next Forward().
  ConstMatrixMap Forward(const ConstMatrixRef& h);
  // dL/dh = 2 h * dl (dl: 1 x B, broadcast over rows). Returns a dim x B view, valid until
  // the next Backward().
  ConstMatrixMap Backward(const ConstMatrixRef& h, const ConstMatrixRef& dl);

 private:
  int dim_;
  Matrix value_;  // 1 x capacity
  Matrix grad_;   // dim x capacity
};

}  // namespace ubsrl::nn

#endif  // UBSRL_COMMON_NN_SUM_OF_SQUARES_H_
