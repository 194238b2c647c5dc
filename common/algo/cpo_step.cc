#include "common/algo/cpo_step.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ubsrl::algo {
namespace {

constexpr double kEps = 1e-8;

double Project(double v, double lo, double hi) { return std::max(lo, std::min(hi, v)); }

}  // namespace

CpoStep SolveCpoStep(const CpoQuadratics& m) {
  CpoStep step;
  const double inf = std::numeric_limits<double>::infinity();
  if (m.cost_gradient_vanishes && m.c < 0) {
    step.optim_case = 4;
  } else {
    const double A = m.q - m.r * m.r / (m.s + kEps);
    const double B = 2 * m.delta - m.c * m.c / (m.s + kEps);
    if (m.c < 0 && B < 0) {
      step.optim_case = 3;
    } else if (m.c < 0) {
      step.optim_case = 2;
    } else if (B >= 0) {
      step.optim_case = 1;
    } else {
      step.optim_case = 0;
    }
    if (step.optim_case == 1 || step.optim_case == 2) {
      // The reference implementation's formulas take r from the gradient of the reward LOSS
      // (-g): with our g, its r is -m.r. Then nu = max(0, lambda c - r_loss) / s, and the
      // dual's two pieces lie on either side of lambda = r_loss / c, each projected on its range.
      const double r_loss = -m.r;
      const double mid = r_loss / (m.c == 0 ? kEps : m.c);
      double a_lo = 0, a_hi = mid, b_lo = mid, b_hi = inf;
      if (m.c >= 0) {
        a_lo = mid, a_hi = inf, b_lo = 0, b_hi = mid;
      }
      const double lambda_a = Project(std::sqrt(std::max(0.0, A / (B + kEps))), a_lo, a_hi);
      const double lambda_b = Project(std::sqrt(m.q / (2 * m.delta)), b_lo, b_hi);
      const double f_a =
          -0.5 * (A / (lambda_a + kEps) + B * lambda_a) - r_loss * m.c / (m.s + kEps);
      const double f_b = -0.5 * (m.q / (lambda_b + kEps) + 2 * m.delta * lambda_b);
      step.lambda = f_a >= f_b ? lambda_a : lambda_b;
      step.nu = std::max(0.0, step.lambda * m.c - r_loss) / (m.s + kEps);
      step.x_coef = 1.0 / (step.lambda + kEps);
      step.y_coef = -step.nu / (step.lambda + kEps);
      return step;
    }
    if (step.optim_case == 0) {
      step.nu = std::sqrt(2 * m.delta / (m.s + kEps));
      step.y_coef = -step.nu;
      return step;
    }
  }
  // Cases 3 and 4: the trust-region step along x.
  step.lambda = std::sqrt(m.q / (2 * m.delta));
  step.x_coef = 1.0 / (step.lambda + kEps);
  return step;
}

}  // namespace ubsrl::algo
