// Policy::Act allocates nothing after Create() for any K <= max_envs, exploring or not, and
// neither do SyncPolicy() nor a Load() of a snapshot of the same shapes (what an actor does
// between steps). Its own binary: the allocation counter replaces operator new.
#include <catch2/catch.hpp>
#include <vector>

#include "common/policy/policy.h"
#include "common/rng.h"
#include "tests/common/policy/test_algorithms.h"
#include "tests/support/alloc_counter.h"

namespace ubsrl::policy {
namespace {

using testing::kDims;

TEST_CASE("Policy::Act, SyncPolicy and Load allocate nothing", "[policy][alloc]") {
  constexpr int kMaxEnvs = 8;
  for (const char* name : {"ubsrl", "td3", "sac"}) {
    INFO(name);
    auto algorithm = testing::MakeSmall(name, 7);
    const proto::PolicySnapshot other = testing::SnapshotOf(*testing::MakeSmall(name, 8));
    auto created = Policy::Create(testing::SnapshotOf(*algorithm), kMaxEnvs);
    REQUIRE(created.ok());
    Policy& policy = **created;
    std::vector<float> obs(kMaxEnvs * kDims.robots * kDims.obs), triggers(kMaxEnvs * kDims.robots);
    std::vector<float> actions(kMaxEnvs * kDims.robots * kDims.action);
    std::vector<algo::Tier> tiers(kMaxEnvs * kDims.robots);
    Rng rng(2);
    for (float& x : obs) x = static_cast<float>(rng.Uniform(-1, 1));
    for (float& e : triggers) e = static_cast<float>(rng.Uniform());
    const uint64_t before = ubsrl::testing::AllocationCount();
    for (const int k : {1, 5, kMaxEnvs, 3}) {
      for (const bool explore : {false, true}) {
        const size_t slots = static_cast<size_t>(k) * kDims.robots;
        policy.Act(std::span(obs).first(slots * kDims.obs), std::span(triggers).first(slots),
                   explore, rng, std::span(actions).first(slots * kDims.action),
                   std::span(tiers).first(slots));
      }
      algorithm->SyncPolicy(&policy);
      REQUIRE(policy.Load(other).ok());
    }
    CHECK(ubsrl::testing::AllocationCount() - before == 0);
  }
}

}  // namespace
}  // namespace ubsrl::policy
