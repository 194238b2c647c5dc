// Behaviour of the six algorithms behind the Algorithm interface: construction and config
// errors, the event trigger's tier switch and store routing (paper Def. 1/2), learning
// moves the networks, checkpoints restore the policy exactly, and no allocation per update.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "common/algo/algorithm.h"
#include "common/algo/evolution_tier.h"
#include "common/algo/recovery_tier.h"
#include "common/algo/transition.h"
#include "common/rng.h"
#include "tests/support/alloc_counter.h"

namespace ubsrl::algo {
namespace {

constexpr int kBatch = 32;
const EnvDims kDims{.robots = 3, .obs = 6, .state = 9, .action = 2};

proto::AlgorithmConfig Config(const std::string& algo) {
  proto::AlgorithmConfig c;
  c.set_algo(algo);
  c.set_batch_size(kBatch);
  for (auto* n : {c.mutable_actor(), c.mutable_critic(), c.mutable_lyapunov()}) n->add_hidden(32);
  c.set_trigger_threshold(0.5);
  return c;
}

// `size` uniform [-1, 1] transitions, none terminal, unit importance weights.
struct Data {
  explicit Data(int size = kBatch, uint64_t seed = 3)
      : layout(kDims), rows(layout.width, size), weights(size) {
    Rng rng(seed);
    for (int b = 0; b < size; ++b) {
      for (int r = 0; r < layout.width; ++r) rows(r, b) = static_cast<float>(rng.Uniform(-1, 1));
      rows(layout.done, b) = 0.0f;
    }
    weights.setOnes();
  }
  Batch batch() const {
    return {&layout, nn::ConstMatrixMap(rows.data(), layout.width, rows.cols()),
            nn::ConstVectorMap(weights.data(), weights.size())};
  }
  TransitionLayout layout;
  nn::Matrix rows;
  nn::Vector weights;
};

std::vector<float> Actions(Algorithm& a, const std::vector<float>& obs,
                           const std::vector<float>& triggers, std::vector<Tier>* tiers) {
  std::vector<float> act(kDims.robots * kDims.action);
  Rng rng(1);
  a.Act(obs, triggers, /*explore=*/false, rng, act, *tiers);
  return act;
}

const char* const kAll[] = {"ubsrl", "simplified_ubsrl", "td3", "td3_lag", "sac", "sac_lag"};

}  // namespace

TEST_CASE("unknown algorithms and unusable dimensions are refused", "[algo]") {
  auto bad = MakeAlgorithm(Config("ppo"), kDims, 1);
  REQUIRE_FALSE(bad.ok());
  CHECK(std::string(bad.status().message()).find("algorithm.algo") != std::string::npos);
  EnvDims zero = kDims;
  zero.obs = 0;
  CHECK_FALSE(MakeAlgorithm(Config("td3"), zero, 1).ok());
}

TEST_CASE("the event trigger switches a robot to the recovery tier (Def. 1/2)", "[algo]") {
  for (const char* name : {"ubsrl", "simplified_ubsrl"}) {
    INFO(name);
    auto a = MakeAlgorithm(Config(name), kDims, 1);
    REQUIRE(a.ok());
    CHECK((*a)->uses_unsafe_store());
    std::vector<float> obs(kDims.robots * kDims.obs, 0.3f);
    std::vector<Tier> tiers(kDims.robots);
    Actions(**a, obs, {0.1f, 0.5f, 0.9f}, &tiers);
    CHECK(tiers[0] == Tier::kEvolution);
    CHECK(tiers[1] == Tier::kRecovery);  // e >= m
    CHECK(tiers[2] == Tier::kRecovery);
    const std::vector<float> safe = {0.0f, 0.2f, 0.4f}, danger = {0.0f, 0.6f, 0.0f};
    CHECK_FALSE((*a)->RouteToUnsafe(safe, safe));
    CHECK((*a)->RouteToUnsafe(safe, danger));  // entering danger
    CHECK((*a)->RouteToUnsafe(danger, safe));  // recovering
  }
  for (const char* name : {"td3", "td3_lag", "sac", "sac_lag"}) {
    INFO(name);
    auto a = MakeAlgorithm(Config(name), kDims, 1);
    REQUIRE(a.ok());
    CHECK_FALSE((*a)->uses_unsafe_store());
    std::vector<Tier> tiers(kDims.robots);
    Actions(**a, std::vector<float>(kDims.robots * kDims.obs, 0.3f), {1.0f, 1.0f, 1.0f}, &tiers);
    for (Tier t : tiers) CHECK(t == Tier::kEvolution);
    CHECK_FALSE((*a)->RouteToUnsafe(std::vector<float>{1, 1, 1}, std::vector<float>{1, 1, 1}));
  }
}

TEST_CASE("updates change the policy, checkpoints restore it exactly", "[algo]") {
  Data data;
  for (const char* name : kAll) {
    INFO(name);
    auto a = MakeAlgorithm(Config(name), kDims, 7);
    REQUIRE(a.ok());
    std::vector<float> obs(kDims.robots * kDims.obs, 0.2f);
    const std::vector<float> triggers = {0.0f, 0.9f, 0.0f};
    std::vector<Tier> tiers(kDims.robots);
    const auto before = Actions(**a, obs, triggers, &tiers);
    std::vector<float> prio(kBatch);
    Rng rng(2);
    for (int k = 0; k < 6; ++k) {
      (*a)->UpdateSafe(data.batch(), prio, rng);
      (*a)->UpdateUnsafe(data.batch(), prio, rng);
    }
    for (float p : prio) CHECK(std::isfinite(p));
    (*a)->OnEpisodeEnd(std::vector<double>{40.0, 10.0, 30.0});
    const auto after = Actions(**a, obs, triggers, &tiers);
    CHECK(after != before);
    std::vector<Metric> metrics;
    (*a)->AppendMetrics(&metrics);
    CHECK(!metrics.empty());
    for (const Metric& m : metrics) CHECK(std::isfinite(m.value));

    proto::AlgorithmState state;
    REQUIRE((*a)->Save(&state).ok());
    auto b = MakeAlgorithm(Config(name), kDims, 999);  // different initial weights
    REQUIRE(b.ok());
    CHECK(Actions(**b, obs, triggers, &tiers) != after);
    REQUIRE((*b)->Load(state).ok());
    CHECK(Actions(**b, obs, triggers, &tiers) == after);
    // A checkpoint of another algorithm is refused with a clear error.
    auto other = MakeAlgorithm(Config(std::string(name) == "td3" ? "sac" : "td3"), kDims, 1);
    REQUIRE(other.ok());
    CHECK_FALSE((*other)->Load(state).ok());
  }
}

TEST_CASE("critic fits on U_D batches do not stall the delayed actor updates", "[algo]") {
  // critic_unsafe_fraction 1: every U_D update also fits the evolution critic. Interleaved
  // with U_S updates, that once kept the policy-delay clock off phase forever.
  Data data;
  proto::AlgorithmConfig c = Config("ubsrl");
  c.set_critic_unsafe_fraction(1.0);
  c.set_policy_delay(2);
  auto a = MakeAlgorithm(c, kDims, 7);
  REQUIRE(a.ok());
  std::vector<float> obs(kDims.robots * kDims.obs, 0.2f);
  const std::vector<float> safe(kDims.robots, 0.0f);  // every robot on its evolution actor
  std::vector<Tier> tiers(kDims.robots);
  const auto before = Actions(**a, obs, safe, &tiers);
  std::vector<float> prio(kBatch);
  Rng rng(2);
  for (int k = 0; k < 6; ++k) {
    (*a)->UpdateSafe(data.batch(), prio, rng);
    (*a)->UpdateUnsafe(data.batch(), prio, rng);
  }
  for (Tier t : tiers) CHECK(t == Tier::kEvolution);
  CHECK(Actions(**a, obs, safe, &tiers) != before);
}

TEST_CASE("evolution_actor_on_unsafe trains the evolution actors on U_D batches", "[algo]") {
  // U_D updates only: the evolution actors move with the option and stay put without it.
  Data data;
  for (bool on : {false, true}) {
    INFO("evolution_actor_on_unsafe " << on);
    proto::AlgorithmConfig c = Config("ubsrl");
    c.set_evolution_actor_on_unsafe(on);
    auto a = MakeAlgorithm(c, kDims, 7);
    REQUIRE(a.ok());
    std::vector<float> obs(kDims.robots * kDims.obs, 0.2f);
    const std::vector<float> safe(kDims.robots, 0.0f);
    std::vector<Tier> tiers(kDims.robots);
    const auto before = Actions(**a, obs, safe, &tiers);
    std::vector<float> prio(kBatch);
    Rng rng(2);
    for (int k = 0; k < 4; ++k) (*a)->UpdateUnsafe(data.batch(), prio, rng);
    CHECK((Actions(**a, obs, safe, &tiers) != before) == on);
  }
}

TEST_CASE("Lagrangian multipliers rise on costly episodes and fall back to zero", "[algo]") {
  auto a = MakeAlgorithm(Config("td3_lag"), kDims, 1);
  REQUIRE(a.ok());
  auto lagrange = [&] {
    std::vector<Metric> m;
    (*a)->AppendMetrics(&m);
    for (const Metric& x : m) {
      if (x.name == "lagrange") return x.value;
    }
    return -1.0;
  };
  CHECK(lagrange() == 0.0);
  (*a)->OnEpisodeEnd(std::vector<double>{100.0, 100.0, 100.0});
  const double up = lagrange();
  CHECK(up > 0.0);
  for (int k = 0; k < 100; ++k) (*a)->OnEpisodeEnd(std::vector<double>{0.0, 0.0, 0.0});
  CHECK(lagrange() == 0.0);  // projected: never negative
}

TEST_CASE("updates allocate nothing after warm-up", "[algo][alloc]") {
  Data data;
  std::vector<proto::AlgorithmConfig> configs;
  for (const char* name : kAll) configs.push_back(Config(name));
  configs.push_back(Config("ubsrl"));
  configs.back().set_evolution_actor_on_unsafe(true);
  for (const proto::AlgorithmConfig& c : configs) {
    INFO(c.algo() << (c.evolution_actor_on_unsafe() ? " evolution_actor_on_unsafe" : ""));
    auto a = MakeAlgorithm(c, kDims, 7);
    REQUIRE(a.ok());
    std::vector<float> prio(kBatch), act(kDims.robots * kDims.action);
    std::vector<float> obs(kDims.robots * kDims.obs, 0.1f), trig = {0.0f, 0.9f, 0.2f};
    std::vector<Tier> tiers(kDims.robots);
    Rng rng(4);
    for (int k = 0; k < 3; ++k) {
      (*a)->UpdateSafe(data.batch(), prio, rng);
      (*a)->UpdateUnsafe(data.batch(), prio, rng);
      (*a)->Act(obs, trig, true, rng, act, tiers);
    }
    const uint64_t before = testing::AllocationCount();
    for (int k = 0; k < 5; ++k) {
      (*a)->UpdateSafe(data.batch(), prio, rng);
      (*a)->UpdateUnsafe(data.batch(), prio, rng);
      (*a)->Act(obs, trig, true, rng, act, tiers);
    }
    CHECK(testing::AllocationCount() - before == 0);
  }
}

TEST_CASE("concurrent_tiers rounds allocate nothing after warm-up", "[algo][alloc]") {
  Data data;
  proto::AlgorithmConfig c = Config("ubsrl");
  c.set_concurrent_tiers(true);
  auto a = MakeAlgorithm(c, kDims, 7);
  REQUIRE(a.ok());
  std::vector<float> safe_prio(kBatch), unsafe_prio(kBatch);
  Rng rng(4);
  const Batch batch = data.batch();
  for (int k = 0; k < 3; ++k) (*a)->UpdateRound(&batch, safe_prio, &batch, unsafe_prio, rng);
  const uint64_t before = testing::AllocationCount();  // counts every thread's allocations
  for (int k = 0; k < 5; ++k) (*a)->UpdateRound(&batch, safe_prio, &batch, unsafe_prio, rng);
  CHECK(testing::AllocationCount() - before == 0);
}

namespace {

// Serialized state and the last priorities after `rounds` UpdateRound() calls on U_S
// batch `safe` and U_D batch `unsafe` (MakeAlgorithm seed 7, update draws from Rng(5)).
struct RoundResult {
  std::string state;
  std::vector<float> safe_priorities, unsafe_priorities;
};
RoundResult Rounds(const proto::AlgorithmConfig& c, bool tier_thread, const Batch& safe,
                   const Batch& unsafe, int rounds) {
  auto a = MakeAlgorithm(c, kDims, 7, tier_thread);
  REQUIRE(a.ok());
  RoundResult r{.safe_priorities = std::vector<float>(kBatch),
                .unsafe_priorities = std::vector<float>(kBatch)};
  Rng rng(5);
  for (int k = 0; k < rounds; ++k) {
    (*a)->UpdateRound(&safe, r.safe_priorities, &unsafe, r.unsafe_priorities, rng);
  }
  proto::AlgorithmState state;
  REQUIRE((*a)->Save(&state).ok());
  r.state = state.SerializeAsString();
  return r;
}

// A U_S batch with no robot in danger at s or s', and a U_D batch with robot `in_danger`
// in danger at s (the other triggers uniform in [-1, 1]).
struct RoundData {
  explicit RoundData(int in_danger) : safe(kBatch, 3), unsafe(kBatch, 4) {
    for (int b = 0; b < kBatch; ++b) {
      for (int i = 0; i < kDims.robots; ++i) {
        safe.rows(safe.layout.trigger + i, b) = 0.1f;
        safe.rows(safe.layout.next_trigger + i, b) = 0.1f;
      }
      unsafe.rows(unsafe.layout.trigger + in_danger, b) = 0.9f;
    }
  }
  Data safe, unsafe;
};

}  // namespace

TEST_CASE("concurrent_tiers: same results on the worker thread and inline", "[algo]") {
  // Robot 1 in danger at s in the U_D batch, no robot in danger in the U_S batch. The
  // worker thread must change nothing but the wall time: a data race between the tiers
  // would make the two differ (over 12 rounds, every network of both tiers moves).
  const RoundData data(/*in_danger=*/1);
  const Batch safe_batch = data.safe.batch(), unsafe_batch = data.unsafe.batch();
  for (const char* name : {"ubsrl", "simplified_ubsrl"}) {
    INFO(name);
    proto::AlgorithmConfig c = Config(name);
    c.set_concurrent_tiers(true);
    const auto threaded = Rounds(c, true, safe_batch, unsafe_batch, 12);
    const auto inline_ = Rounds(c, false, safe_batch, unsafe_batch, 12);
    CHECK(threaded.state == inline_.state);
    CHECK(threaded.safe_priorities == inline_.safe_priorities);
    CHECK(threaded.unsafe_priorities == inline_.unsafe_priorities);
  }
}

TEST_CASE("concurrent_tiers: a round is both tiers' steps from the round's start", "[algo]") {
  // The round spelled out on the tiers themselves: both copy the other's networks first,
  // then the recovery step, the U_S step and the evolution critic's U_D fit (default
  // critic_unsafe_fraction 1; the U_D batch has triggers >= m at s', so that fit reads
  // rho_k'). Built from the same seed as MakeAlgorithm's, the two must agree to the bit; a
  // round that skipped either copy, or read a network the other thread was writing, would
  // not.
  const RoundData data(/*in_danger=*/1);
  const Batch safe_batch = data.safe.batch(), unsafe_batch = data.unsafe.batch();
  proto::AlgorithmConfig c = Config("ubsrl");
  c.set_concurrent_tiers(true);
  constexpr int kRounds = 8;
  const RoundResult round = Rounds(c, true, safe_batch, unsafe_batch, kRounds);

  Rng init(7);
  EvolutionTier evo(kDims, c, /*twin=*/true, /*cost_critic=*/false, init);
  RecoveryTier rec(kDims, c, &evo, init);
  std::vector<const nn::Mlp*> rho_targets;
  for (int i = 0; i < kDims.robots; ++i) rho_targets.push_back(&rec.rho_target(i));
  evo.SetRecoveryTargets(rho_targets, static_cast<float>(c.trigger_threshold()));
  std::vector<float> safe_prio(kBatch), unsafe_prio(kBatch), scratch(kBatch);
  Rng rng(5);
  for (int k = 0; k < kRounds; ++k) {
    std::fill(safe_prio.begin(), safe_prio.end(), 0.0f);
    std::fill(unsafe_prio.begin(), unsafe_prio.end(), 0.0f);
    evo.SyncRecoveryTargets();
    rec.SyncEvolutionViews();
    rec.Update(unsafe_batch, unsafe_prio);
    evo.Update(safe_batch, safe_prio, rng);
    REQUIRE(rng.Uniform() < c.critic_unsafe_fraction());  // the fit's draw (fraction 1)
    std::fill(scratch.begin(), scratch.end(), 0.0f);
    evo.UpdateCritics(unsafe_batch, scratch, rng);
  }
  proto::AlgorithmState state;
  state.set_algo("ubsrl");
  evo.Save(&state);
  rec.Save(&state);
  CHECK(round.state == state.SerializeAsString());
  CHECK(round.safe_priorities == safe_prio);
  CHECK(round.unsafe_priorities == unsafe_prio);
  // The sequential schedule is another algorithm (its recovery step reads the critic the
  // round's U_S step just wrote): its results differ.
  const RoundResult sequential = Rounds(Config("ubsrl"), true, safe_batch, unsafe_batch, kRounds);
  CHECK(sequential.state != round.state);
}

TEST_CASE("bf16 updates track the fp32 ones from the same initial weights", "[algo][bf16]") {
  // 64-wide layers at batch 512: the hidden products (64 x 64 x 512) run in bf16, so the
  // two runs differ, but only by bf16 rounding (relative 2^-8 per operand).
  constexpr int kBig = 512;
  const Data data(kBig, 5);
  const Batch batch = data.batch();
  for (const char* name : kAll) {
    INFO(name);
    auto run = [&](const std::string& precision) {
      proto::AlgorithmConfig c = Config(name);
      c.set_batch_size(kBig);
      for (auto* n : {c.mutable_actor(), c.mutable_critic(), c.mutable_lyapunov()}) {
        n->clear_hidden();
        n->add_hidden(64);
        n->add_hidden(64);
      }
      c.set_precision(precision);
      auto a = MakeAlgorithm(c, kDims, 7);
      REQUIRE(a.ok());
      std::vector<float> prio(kBig);
      Rng rng(2);
      for (int k = 0; k < 4; ++k) {
        (*a)->UpdateSafe(batch, prio, rng);
        (*a)->UpdateUnsafe(batch, prio, rng);
      }
      std::vector<Metric> metrics;
      (*a)->AppendMetrics(&metrics);
      std::vector<Tier> tiers(kDims.robots);
      return std::make_pair(metrics,
                            Actions(**a, std::vector<float>(kDims.robots * kDims.obs, 0.2f),
                                    {0.0f, 0.9f, 0.0f}, &tiers));
    };
    const auto [m32, act32] = run("fp32");
    const auto [m16, act16] = run("bf16");
    REQUIRE(m32.size() == m16.size());
    bool any_differs = false;
    for (size_t i = 0; i < m32.size(); ++i) {
      INFO(m32[i].name);
      CHECK(m16[i].value == Approx(m32[i].value).epsilon(0.05).margin(1e-3));
      any_differs = any_differs || m16[i].value != m32[i].value;
    }
    CHECK(any_differs);
    for (size_t j = 0; j < act32.size(); ++j) CHECK(act16[j] == Approx(act32[j]).margin(0.02));
  }
}

}  // namespace ubsrl::algo
