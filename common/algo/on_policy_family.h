// PPO-Lagrangian (algo "ppo_lag") and CPO (algo "cpo") behind the Algorithm interface: the
// on-policy tier (on_policy_tier.h) acting through the squashed Gaussian policy and
// learning from whole rollouts (Algorithm::UpdateOnPolicy).
#ifndef UBSRL_COMMON_ALGO_ON_POLICY_FAMILY_H_
#define UBSRL_COMMON_ALGO_ON_POLICY_FAMILY_H_

#include <memory>

#include "common/algo/algorithm.h"
#include "common/algo/on_policy_tier.h"

namespace ubsrl::algo {

std::unique_ptr<Algorithm> MakeOnPolicyAlgorithm(const proto::AlgorithmConfig& config,
                                                 const EnvDims& dims, uint64_t seed,
                                                 OnPolicyMethod method);

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_ON_POLICY_FAMILY_H_
