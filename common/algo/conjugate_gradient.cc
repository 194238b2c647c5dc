#include "common/algo/conjugate_gradient.h"

namespace ubsrl::algo {

int ConjugateGradient::Solve(const MatrixVectorProduct& product, const nn::Vector& g,
                             int iterations, nn::Vector* x, double tolerance) {
  x->setZero(g.size());
  r_ = g;  // residual g - F x at x = 0
  p_ = g;
  fp_.resize(g.size());
  double rr = r_.squaredNorm();
  int k = 0;
  for (; k < iterations && rr >= tolerance; ++k) {
    product(p_, &fp_);
    const double pfp = p_.dot(fp_);
    if (!(pfp > 0.0)) break;  // F not positive along p (or NaN): keep the last iterate
    const float alpha = static_cast<float>(rr / pfp);
    *x += alpha * p_;
    r_ -= alpha * fp_;
    const double rr_next = r_.squaredNorm();
    p_ = r_ + static_cast<float>(rr_next / rr) * p_;
    rr = rr_next;
  }
  return k;
}

}  // namespace ubsrl::algo
