// A small policy snapshot for a scenario, from a real algorithm (ExportPolicy), for the actor
// tests that step envs.
#ifndef UBSRL_TESTS_ACTORS_TEST_SNAPSHOT_H_
#define UBSRL_TESTS_ACTORS_TEST_SNAPSHOT_H_

#include <string>

#include "common/algo/algorithm.h"
#include "common/check.h"
#include "sim/scenario.h"
#include "ubsrl/policy.pb.h"

namespace ubsrl::actor::testing {

// `algo` with one 16-wide hidden layer per network on `spec`'s shapes, at `version`.
inline proto::PolicySnapshot SmallSnapshot(const sim::ScenarioSpec& spec, uint64_t version,
                                           const std::string& algo = "ubsrl") {
  proto::AlgorithmConfig c;
  c.set_algo(algo);
  c.set_batch_size(16);
  for (auto* n : {c.mutable_actor(), c.mutable_critic(), c.mutable_lyapunov()}) {
    n->add_hidden(16);
  }
  auto a = algo::MakeAlgorithm(c,
                               {.robots = spec.num_robots,
                                .obs = spec.obs_dim,
                                .state = spec.state_dim,
                                .action = spec.action_dim},
                               /*seed=*/11, /*tier_thread=*/false);
  UBSRL_CHECK(a.ok(), "SmallSnapshot: MakeAlgorithm failed");
  proto::PolicySnapshot s;
  (*a)->ExportPolicy(&s);
  s.set_version(version);
  return s;
}

}  // namespace ubsrl::actor::testing

#endif  // UBSRL_TESTS_ACTORS_TEST_SNAPSHOT_H_
