#include "common/algo/cvpo_dual.h"

#include <algorithm>
#include <cmath>

#include "common/check.h"

namespace ubsrl::algo {
namespace {

constexpr double kEtaMin = 1e-6, kEtaMax = 1e5, kLambdaMax = 1e5;

CvpoDual Project(CvpoDual x) {
  x.eta = std::clamp(x.eta, kEtaMin, kEtaMax);
  x.lambda = std::clamp(x.lambda, 0.0, kLambdaMax);
  return x;
}

}  // namespace

double CvpoDualValue(const CvpoDualInput& in, const CvpoDual& x, double* d_eta, double* d_lambda) {
  const int K = in.samples;
  UBSRL_CHECK(K >= 1 && in.q.size() == in.q_cost.size() && in.q.size() % K == 0,
              "CvpoDualValue: sizes");
  const int B = static_cast<int>(in.q.size() / K);
  // Per state: m = max_k z, L = log mean_k exp((z - m) / eta), and under the softmax weights
  // E_w[z] and E_w[Q_C], z = Q - lambda Q_C.
  double sum_lme = 0, sum_ez = 0, sum_ec = 0;
  for (int b = 0; b < B; ++b) {
    const float* q = in.q.data() + static_cast<size_t>(b) * K;
    const float* c = in.q_cost.data() + static_cast<size_t>(b) * K;
    double m = -INFINITY;
    for (int k = 0; k < K; ++k) m = std::max(m, q[k] - x.lambda * c[k]);
    double z_sum = 0, w_z = 0, w_c = 0;
    for (int k = 0; k < K; ++k) {
      const double z = q[k] - x.lambda * c[k];
      const double e = std::exp((z - m) / x.eta);
      z_sum += e;
      w_z += e * z;
      w_c += e * c[k];
    }
    sum_lme += m / x.eta + std::log(z_sum / K);
    sum_ez += w_z / z_sum;
    sum_ec += w_c / z_sum;
  }
  const double lme = sum_lme / B, ez = sum_ez / B, ec = sum_ec / B;
  if (d_eta != nullptr) *d_eta = in.epsilon + lme - ez / x.eta;
  if (d_lambda != nullptr) *d_lambda = in.epsilon_cost - ec;
  return x.eta * in.epsilon + x.lambda * in.epsilon_cost + x.eta * lme;
}

CvpoDual SolveCvpoDual(const CvpoDualInput& in, const CvpoDual& start, int iterations) {
  CvpoDual x = Project(start);
  double step = 1.0;
  for (int it = 0; it < iterations; ++it) {
    double ge = 0, gl = 0;
    const double g = CvpoDualValue(in, x, &ge, &gl);
    // Backtracking on the projected step: accept the first that lowers g (Armijo, 1e-4).
    step = std::min(step * 2.0, 1e4);
    bool moved = false;
    for (int tries = 0; tries < 40; ++tries, step *= 0.5) {
      const CvpoDual y = Project({.eta = x.eta - step * ge, .lambda = x.lambda - step * gl});
      const double de = y.eta - x.eta, dl = y.lambda - x.lambda;
      if (de == 0 && dl == 0) break;
      if (CvpoDualValue(in, y, nullptr, nullptr) <= g + 1e-4 * (ge * de + gl * dl)) {
        x = y;
        moved = true;
        break;
      }
    }
    if (!moved) break;
  }
  return x;
}

void CvpoWeights(const CvpoDualInput& in, const CvpoDual& x, std::span<float> weights) {
  const int K = in.samples;
  UBSRL_CHECK(weights.size() == in.q.size(), "CvpoWeights: sizes");
  const size_t B = in.q.size() / K;
  for (size_t b = 0; b < B; ++b) {
    const float* q = in.q.data() + b * K;
    const float* c = in.q_cost.data() + b * K;
    float* w = weights.data() + b * K;
    double m = -INFINITY, sum = 0;
    for (int k = 0; k < K; ++k) m = std::max(m, q[k] - x.lambda * c[k]);
    for (int k = 0; k < K; ++k) {
      w[k] = static_cast<float>(std::exp((q[k] - x.lambda * c[k] - m) / x.eta));
      sum += w[k];
    }
    for (int k = 0; k < K; ++k) w[k] = static_cast<float>(w[k] / sum);
  }
}

}  // namespace ubsrl::algo
