// The acting-only policy: snapshots it refuses (naming the field), the same actions, tiers
// and draws as Algorithm::Act for every algorithm, K envs batched as K single calls, the
// event trigger's tier per robot (paper Def. 1/2), and snapshot swaps (Load, SyncPolicy).
#include "common/policy/policy.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common/rng.h"
#include "tests/common/policy/test_algorithms.h"

namespace ubsrl::policy {
namespace {

using algo::Tier;
using testing::kAllAlgorithms;
using testing::kDims;
using testing::MakeSmall;
using testing::SnapshotOf;

constexpr int kObs = kDims.robots * kDims.obs, kAct = kDims.robots * kDims.action;

std::unique_ptr<Policy> MakePolicy(const proto::PolicySnapshot& s, int max_envs = 1) {
  auto p = Policy::Create(s, max_envs);
  REQUIRE(p.ok());
  return std::move(*p);
}

// K envs of uniform [-1, 1] observations and [0, 1] triggers, some exactly at m = 0.5.
struct Inputs {
  Inputs(int k, uint64_t seed) : obs(k * kObs), triggers(k * kDims.robots) {
    Rng rng(seed);
    for (float& x : obs) x = static_cast<float>(rng.Uniform(-1, 1));
    for (float& e : triggers) e = static_cast<float>(rng.Uniform());
    triggers[0] = 0.5f;
  }
  std::vector<float> obs, triggers;
};

struct Acted {
  std::vector<float> actions;
  std::vector<Tier> tiers;
};

Acted Act(Policy& p, const Inputs& in, bool explore, Rng& rng) {
  const size_t k = in.triggers.size() / kDims.robots;
  Acted r{std::vector<float>(k * kAct), std::vector<Tier>(k * kDims.robots)};
  p.Act(in.obs, in.triggers, explore, rng, r.actions, r.tiers);
  return r;
}

Acted Act(algo::Algorithm& a, const Inputs& in, bool explore, Rng& rng) {
  Acted r{std::vector<float>(kAct), std::vector<Tier>(kDims.robots)};
  a.Act(in.obs, in.triggers, explore, rng, r.actions, r.tiers);
  return r;
}

// Create() of `s` fails with InvalidArgument mentioning every one of `words`.
void RequireRefused(const proto::PolicySnapshot& s, const std::vector<std::string>& words,
                    int max_envs = 1) {
  const auto p = Policy::Create(s, max_envs);
  REQUIRE_FALSE(p.ok());
  CHECK(p.status().code() == absl::StatusCode::kInvalidArgument);
  for (const std::string& w : words)
    CHECK_THAT(std::string(p.status().message()), Catch::Contains(w));
}

TEST_CASE("Policy::Create refuses bad snapshots naming the field", "[policy]") {
  const proto::PolicySnapshot good = SnapshotOf(*MakeSmall("ubsrl", 7));
  REQUIRE(Policy::Create(good, 1).ok());
  RequireRefused(good, {"max_envs"}, 0);
  proto::PolicySnapshot s = good;
  s.set_action_rule("stochastic");
  RequireRefused(s, {"action_rule", "stochastic"});
  s = good;
  s.set_robots(0);
  RequireRefused(s, {"robots", "got 0"});
  s = good;
  s.set_exploration_noise(std::nan(""));
  RequireRefused(s, {"exploration_noise"});
  s = good;
  s.mutable_evolution_actors()->RemoveLast();
  RequireRefused(s, {"evolution_actors", "expected 3", "got 2"});
  s = good;
  s.mutable_recovery_actors()->RemoveLast();
  RequireRefused(s, {"recovery_actors", "got 2"});
  s = good;
  s.set_obs_dim(kDims.obs + 1);
  RequireRefused(s, {"evolution_actors[0]", "inputs (obs_dim)"});
  s = good;
  s.set_action_rule("gaussian");  // TD3 actors have action_dim outputs, not 2 * action_dim
  RequireRefused(s, {"evolution_actors[0]", "outputs"});
  s = good;
  s.mutable_recovery_actors(1)->mutable_tensors(2)->set_values(5, std::nanf(""));
  RequireRefused(s, {"recovery_actors[1]", "layers.1.weight", "not finite"});
  s = good;
  s.mutable_evolution_actors(2)->mutable_tensors(1)->add_shape(1);
  RequireRefused(s, {"evolution_actors[2]", "layers.0.bias", "shape"});
  s = good;
  s.mutable_evolution_actors(0)->set_output_activation("identity");
  RequireRefused(s, {"evolution_actors[0]", "output_activation", "tanh"});
}

TEST_CASE("a policy from ExportPolicy acts exactly as Algorithm::Act with K = 1", "[policy]") {
  for (const char* name : kAllAlgorithms) {
    for (const bool explore : {false, true}) {
      INFO(name << (explore ? " exploring" : " deterministic"));
      auto algorithm = MakeSmall(name, 7);
      auto policy = MakePolicy(SnapshotOf(*algorithm));
      CHECK(policy->has_recovery_tier() == algorithm->uses_unsafe_store());
      Rng algorithm_rng(11), policy_rng(11);
      int recovery = 0;
      for (int step = 0; step < 40; ++step) {
        const Inputs in(1, 100 + step);
        const Acted want = Act(*algorithm, in, explore, algorithm_rng);
        const Acted got = Act(*policy, in, explore, policy_rng);
        REQUIRE(got.actions == want.actions);  // bit for bit
        REQUIRE(got.tiers == want.tiers);
        for (Tier t : got.tiers) recovery += t == Tier::kRecovery;
      }
      CHECK(algorithm_rng.NextU64() == policy_rng.NextU64());  // as many draws
      CHECK((recovery > 0) == policy->has_recovery_tier());    // both tiers were exercised
    }
  }
}

TEST_CASE("SyncPolicy copies another algorithm's actors into the policy", "[policy]") {
  for (const char* name : kAllAlgorithms) {
    INFO(name);
    auto first = MakeSmall(name, 7), second = MakeSmall(name, 8);
    auto policy = MakePolicy(SnapshotOf(*first));
    second->SyncPolicy(policy.get());
    const Inputs in(1, 5);
    Rng rng_a(3), rng_b(3);
    CHECK(Act(*policy, in, true, rng_a).actions == Act(*second, in, true, rng_b).actions);
    CHECK(Act(*policy, in, false, rng_a).actions != Act(*first, in, false, rng_b).actions);
  }
}

TEST_CASE("K envs batched act as K single-env calls, tiers as each robot's trigger says",
          "[policy]") {
  constexpr int kEnvs = 5;
  // Batched products sum in another order than single columns may: 1e-6 absolute on
  // actions in [-1, 1] (float epsilon is 1.2e-7).
  constexpr float kTolerance = 1e-6f;
  for (const char* name : kAllAlgorithms) {
    for (const bool explore : {false, true}) {
      INFO(name << (explore ? " exploring" : " deterministic"));
      const proto::PolicySnapshot snapshot = SnapshotOf(*MakeSmall(name, 7));
      auto batched = MakePolicy(snapshot, kEnvs), single = MakePolicy(snapshot);
      const Inputs all(kEnvs, 21);
      Rng batched_rng(4), single_rng(4);
      const Acted got = Act(*batched, all, explore, batched_rng);
      for (int e = 0; e < kEnvs; ++e) {
        Inputs one(1, 0);
        one.obs.assign(all.obs.begin() + e * kObs, all.obs.begin() + (e + 1) * kObs);
        one.triggers.assign(all.triggers.begin() + e * kDims.robots,
                            all.triggers.begin() + (e + 1) * kDims.robots);
        const Acted want = Act(*single, one, explore, single_rng);  // env-major draws
        for (int j = 0; j < kAct; ++j) {
          CHECK(got.actions[e * kAct + j] == Approx(want.actions[j]).margin(kTolerance));
        }
        for (int i = 0; i < kDims.robots; ++i) {
          const bool in_danger = one.triggers[i] >= snapshot.trigger_threshold();
          const Tier expected =
              in_danger && batched->has_recovery_tier() ? Tier::kRecovery : Tier::kEvolution;
          CHECK(got.tiers[e * kDims.robots + i] == expected);
          CHECK(want.tiers[i] == expected);
        }
      }
    }
  }
}

TEST_CASE("Load swaps in a snapshot's parameters and refuses another shape unchanged", "[policy]") {
  for (const char* name : {"ubsrl", "sac"}) {
    INFO(name);
    auto first = MakeSmall(name, 7), second = MakeSmall(name, 8);
    auto policy = MakePolicy(SnapshotOf(*first));
    const Inputs in(1, 9);
    Rng rng(1);
    const Acted before = Act(*policy, in, false, rng);

    proto::PolicySnapshot newer = SnapshotOf(*second);
    newer.set_version(4);
    REQUIRE(policy->Load(newer).ok());
    CHECK(policy->version() == 4);
    const Acted loaded = Act(*policy, in, false, rng);
    CHECK(loaded.actions != before.actions);
    CHECK(loaded.actions == Act(*second, in, false, rng).actions);

    // Refused: a NaN in the last network (the earlier ones are valid and must not have been
    // written either); another algorithm family; narrower layers.
    proto::PolicySnapshot bad_last = SnapshotOf(*first);
    proto::NetworkParameters* last = policy->has_recovery_tier()
                                         ? bad_last.mutable_recovery_actors(kDims.robots - 1)
                                         : bad_last.mutable_evolution_actors(kDims.robots - 1);
    last->mutable_tensors(0)->set_values(0, std::numeric_limits<float>::quiet_NaN());
    bad_last.set_version(5);
    const proto::PolicySnapshot other_family =
        SnapshotOf(*MakeSmall(policy->has_recovery_tier() ? "td3" : "ubsrl", 8));
    for (const proto::PolicySnapshot& bad : {bad_last, other_family}) {
      CHECK(policy->Load(bad).code() == absl::StatusCode::kInvalidArgument);
      CHECK(policy->version() == 4);
      CHECK(Act(*policy, in, false, rng).actions == loaded.actions);
    }
    const absl::Status narrow = policy->Load(SnapshotOf(*MakeSmall(name, 8, /*narrow=*/true)));
    CHECK_THAT(std::string(narrow.message()),
               Catch::Contains("evolution_actors[0]") && Catch::Contains("shape"));
    CHECK(Act(*policy, in, false, rng).actions == loaded.actions);
  }
}

}  // namespace
}  // namespace ubsrl::policy
