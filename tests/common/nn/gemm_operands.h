// Operands for the product tests of gemm_test.cc and bf16_gemm_test.cc: random A and B
// stored as the transpose flags ask, and op(X) in double for the reference products.
#ifndef UBSRL_TESTS_COMMON_NN_GEMM_OPERANDS_H_
#define UBSRL_TESTS_COMMON_NN_GEMM_OPERANDS_H_

#include "common/nn/gemm.h"
#include "common/rng.h"
#include "tests/common/nn/gradient_check.h"

namespace ubsrl::nn::testing {

struct GemmShape {
  int m, n, k;  // op(A) is m x k, op(B) is k x n
};

struct GemmOperands {
  Matrix a, b;
};

// Uniform [-1, 1] operands: a is m x k (k x m when ta), b is k x n (n x k when tb); a first.
inline GemmOperands RandomOperands(Rng* rng, const GemmShape& s, Transpose ta, Transpose tb) {
  Matrix a = ta == Transpose::kYes ? RandomMatrix(rng, s.k, s.m) : RandomMatrix(rng, s.m, s.k);
  Matrix b = tb == Transpose::kYes ? RandomMatrix(rng, s.n, s.k) : RandomMatrix(rng, s.k, s.n);
  return {std::move(a), std::move(b)};
}

// op(X) = X, or X^T when t is kYes.
inline Eigen::MatrixXd Op(Transpose t, const Eigen::MatrixXd& x) {
  return t == Transpose::kYes ? Eigen::MatrixXd(x.transpose()) : x;
}

}  // namespace ubsrl::nn::testing

#endif  // UBSRL_TESTS_COMMON_NN_GEMM_OPERANDS_H_
