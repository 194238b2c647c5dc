// CPO's step from its quadratic model (Achiam et al. 2017, "Constrained policy optimization",
// Eqs. 10-13 and App. 10.2; the case analysis of its reference implementation, which OmniSafe's
// CPO follows). With g the reward surrogate's gradient, b the cost surrogate's, F the Fisher
// matrix, x = F^-1 g and y = F^-1 b:
//   q = g.x,  r = g.y,  s = b.y,  c = J_C - d (how far the policy's cost is over its limit),
//   delta the trust region's KL.
// The step maximises g.d subject to d^T F d / 2 <= delta and c + b.d <= 0:
//   case 4 (b ~ 0, c < 0) and case 3 (c < 0, B < 0: the whole trust region is feasible):
//            d = sqrt(2 delta / q) x                           (a TRPO step)
//   cases 2 (c < 0, B >= 0) and 1 (c >= 0, B >= 0): from the dual (lambda, nu),
//            d = (x - nu y) / lambda,  nu = max(0, lambda c + r) / s
//            (the paper's Eq. 13 reads lambda c - r: that is with g the gradient of the
//            reward loss, as its reference code takes it; with g the gradient of the reward
//            surrogate, as here, r changes sign, which the tests check against the primal's
//            closed-form optimum)
//   case 0 (c >= 0, B < 0: no point of the trust region is feasible): the recovery step
//            d = -sqrt(2 delta / s) y                          (only lowers the cost)
// with A = q - r^2 / s and B = 2 delta - c^2 / s.
// Thread-safety: pure function.
#ifndef UBSRL_COMMON_ALGO_CPO_STEP_H_
#define UBSRL_COMMON_ALGO_CPO_STEP_H_

namespace ubsrl::algo {

struct CpoQuadratics {
  double q = 0, r = 0, s = 0, c = 0, delta = 0;
  bool cost_gradient_vanishes = false;  // |b|^2 <= 1e-8: the constraint has no direction
};

struct CpoStep {
  int optim_case = 0;  // 0..4 as above
  double lambda = 0, nu = 0;
  // d = x_coef x + y_coef y.
  double x_coef = 0, y_coef = 0;
};

CpoStep SolveCpoStep(const CpoQuadratics& m);

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_CPO_STEP_H_
