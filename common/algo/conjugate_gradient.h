// Conjugate gradient for F x = g with F symmetric positive definite and known only through
// its products F v (CPO's Fisher-vector product; Achiam et al. 2017, and TRPO before it).
// Thread-safety: not thread-safe (owns its scratch). Complexity: `iterations` products F v
// plus O(iterations * n); no allocation once the scratch is sized (first call at size n).
#ifndef UBSRL_COMMON_ALGO_CONJUGATE_GRADIENT_H_
#define UBSRL_COMMON_ALGO_CONJUGATE_GRADIENT_H_

#include <functional>

#include "common/nn/eigen_types.h"

namespace ubsrl::algo {

// out = F v. `v` and `out` have the problem's size; `out` must not alias `v`.
using MatrixVectorProduct = std::function<void(const nn::Vector& v, nn::Vector* out)>;

class ConjugateGradient {
 public:
  // Starts from x = 0 and runs at most `iterations` steps, stopping early once the squared
  // residual |g - F x|^2 is below `tolerance`. Returns the steps taken.
  int Solve(const MatrixVectorProduct& product, const nn::Vector& g, int iterations, nn::Vector* x,
            double tolerance = 1e-10);

 private:
  nn::Vector r_, p_, fp_;
};

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_CONJUGATE_GRADIENT_H_
