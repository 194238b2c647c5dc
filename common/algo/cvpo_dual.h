// CVPO's E-step (Liu et al. 2022, "Constrained variational policy optimization for safe
// reinforcement learning", Sec. 4.1; FSRL's form): over B states with K actions sampled from
// the current policy at each, the non-parametric policy
//   q(a_k | s_b) = softmax_k( (Q(s_b, a_k) - lambda Q_C(s_b, a_k)) / eta )
// that maximises E_q[Q] subject to E_s KL(q || pi) <= epsilon and E_s E_q[Q_C] <= epsilon_c,
// with (eta, lambda) minimising the convex dual
//   g(eta, lambda) = eta epsilon + lambda epsilon_c
//                    + eta mean_b log mean_k exp((Q - lambda Q_C) / eta),
// over eta in [1e-6, 1e5], lambda in [0, 1e5], by projected gradient descent with a
// backtracking step, warm-started from the last solution.
// Thread-safety: pure functions. Complexity: O(iterations * K * B); no allocation.
#ifndef UBSRL_COMMON_ALGO_CVPO_DUAL_H_
#define UBSRL_COMMON_ALGO_CVPO_DUAL_H_

#include <span>

namespace ubsrl::algo {

struct CvpoDualInput {
  std::span<const float> q, q_cost;  // K x B, column b holds state b's K samples
  int samples = 0;                   // K
  double epsilon = 0.1;              // KL(q || pi) budget
  double epsilon_cost = 0.0;         // bound on E_q[Q_C]
};

struct CvpoDual {
  double eta = 1.0, lambda = 0.0;
};

// g and its gradient at `x`.
double CvpoDualValue(const CvpoDualInput& in, const CvpoDual& x, double* d_eta, double* d_lambda);

// Minimises g from `start` in at most `iterations` projected steps.
CvpoDual SolveCvpoDual(const CvpoDualInput& in, const CvpoDual& start, int iterations);

// The E-step weights of the solution: w (K x B), each column summing to 1.
void CvpoWeights(const CvpoDualInput& in, const CvpoDual& x, std::span<float> weights);

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_CVPO_DUAL_H_
