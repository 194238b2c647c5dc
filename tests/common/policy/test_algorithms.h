// Small algorithms of every family and their policy snapshots, for the policy tests.
#ifndef UBSRL_TESTS_COMMON_POLICY_TEST_ALGORITHMS_H_
#define UBSRL_TESTS_COMMON_POLICY_TEST_ALGORITHMS_H_

#include <memory>
#include <string>

#include "common/algo/algorithm.h"
#include "common/check.h"
#include "ubsrl/policy.pb.h"

namespace ubsrl::policy::testing {

inline constexpr const char* kAllAlgorithms[] = {"ubsrl", "simplified_ubsrl", "td3",     "td3_lag",
                                                 "sac",   "sac_lag",          "ppo_lag", "cpo"};
inline constexpr algo::EnvDims kDims{.robots = 3, .obs = 6, .state = 9, .action = 2};

// `algo` with 32-wide layers (16 with `narrow`) on kDims, networks initialised from `seed`.
inline std::unique_ptr<algo::Algorithm> MakeSmall(const std::string& algo, uint64_t seed,
                                                  bool narrow = false) {
  proto::AlgorithmConfig c;
  c.set_algo(algo);
  c.set_batch_size(32);
  for (auto* n : {c.mutable_actor(), c.mutable_critic(), c.mutable_lyapunov()}) {
    n->add_hidden(narrow ? 16 : 32);
  }
  auto a = algo::MakeAlgorithm(c, kDims, seed);
  UBSRL_CHECK(a.ok(), "MakeSmall: MakeAlgorithm failed");
  return std::move(*a);
}

inline proto::PolicySnapshot SnapshotOf(const algo::Algorithm& algorithm) {
  proto::PolicySnapshot s;
  algorithm.ExportPolicy(&s);
  return s;
}

}  // namespace ubsrl::policy::testing

#endif  // UBSRL_TESTS_COMMON_POLICY_TEST_ALGORITHMS_H_
