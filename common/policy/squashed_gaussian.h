// The log-std rule of the SAC family's squashed Gaussian actors (action_rule "gaussian"):
// the actor's raw log-std head is squashed smoothly into [kLogStdMin, kLogStdMax], and a
// sample is tanh(mean + exp(log_std) * eps), eps ~ N(0, 1). One definition for the learner
// (common/algo/sac_tier.cc) and the acting policy (policy.cc), so both act alike bit for bit.
// Thread-safety: pure functions.
#ifndef UBSRL_COMMON_POLICY_SQUASHED_GAUSSIAN_H_
#define UBSRL_COMMON_POLICY_SQUASHED_GAUSSIAN_H_

#include <cmath>

namespace ubsrl::policy {

inline constexpr float kLogStdMin = -5.0f, kLogStdMax = 2.0f;

// log_std = min + (max - min) (tanh(raw) + 1) / 2.
inline float LogStd(float raw) {
  return kLogStdMin + 0.5f * (kLogStdMax - kLogStdMin) * (std::tanh(raw) + 1.0f);
}
// d log_std / d raw.
inline float LogStdSlope(float raw) {
  const float t = std::tanh(raw);
  return 0.5f * (kLogStdMax - kLogStdMin) * (1.0f - t * t);
}

}  // namespace ubsrl::policy

#endif  // UBSRL_COMMON_POLICY_SQUASHED_GAUSSIAN_H_
