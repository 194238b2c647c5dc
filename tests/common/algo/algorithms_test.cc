// Behaviour of the six algorithms behind the Algorithm interface: construction and config
// errors, the event trigger's tier switch and store routing (paper Def. 1/2), learning
// moves the networks, checkpoints restore the policy exactly, and no allocation per update.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <tuple>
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

bool IsUbsrl(const std::string& algo) { return algo == "ubsrl" || algo == "simplified_ubsrl"; }

// Adam steps taken per optimizer of a saved state, by name without the robot index
// ("evolution.0.actor_opt" -> "evolution.actor_opt"), CHECKed equal across the robots.
std::map<std::string, int64_t> OptimizerSteps(const proto::AlgorithmState& state) {
  std::map<std::string, int64_t> steps;
  for (const proto::NamedOptimizer& o : state.optimizers()) {
    const std::string& name = o.name();
    const std::string key = name.substr(0, name.find('.')) + name.substr(name.rfind('.'));
    INFO(name);
    if (steps.contains(key)) CHECK(steps[key] == o.state().step());
    steps[key] = o.state().step();
  }
  CHECK(state.optimizers_size() % kDims.robots == 0);
  return steps;
}

std::map<std::string, int64_t> OptimizerSteps(const Algorithm& a) {
  proto::AlgorithmState state;
  REQUIRE(a.Save(&state).ok());
  return OptimizerSteps(state);
}

// Robot i's action moved from `before` to `after` by an amount of a few Adam steps at the
// default learning rate 1e-4 (measured 1e-3 to 3e-3 after three actor steps).
void CheckEveryRobotMoved(const std::vector<float>& before, const std::vector<float>& after) {
  for (int i = 0; i < kDims.robots; ++i) {
    float moved = 0.0f;
    for (int j = 0; j < kDims.action; ++j) {
      moved = std::max(moved, std::abs(after[i * kDims.action + j] - before[i * kDims.action + j]));
    }
    INFO("robot " << i << " moved " << moved);
    CHECK(moved > 1e-4f);
    CHECK(moved < 2e-2f);
  }
}

double MetricNamed(const Algorithm& a, const std::string& name) {
  std::vector<Metric> metrics;
  a.AppendMetrics(&metrics);
  for (const Metric& m : metrics) {
    if (m.name == name) return m.value;
  }
  FAIL("no metric " << name);
  return 0;
}

}  // namespace

TEST_CASE("unknown algorithms and unusable dimensions are refused", "[algo]") {
  auto bad = MakeAlgorithm(Config("ppo"), kDims, 1);
  REQUIRE_FALSE(bad.ok());
  CHECK(std::string(bad.status().message()).find("algorithm.algo") != std::string::npos);
  EnvDims zero = kDims;
  zero.obs = 0;
  auto no_obs = MakeAlgorithm(Config("td3"), zero, 1);
  REQUIRE(absl::IsInvalidArgument(no_obs.status()));
  CHECK(std::string(no_obs.status().message()).find("obs=0") != std::string::npos);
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
    // Mean episode cost 80/3 above the limit 25: the multipliers rise by one Adam step of
    // lagrange_lr (0.05) at each of the six updates, to 0.3.
    (*a)->OnEpisodeEnd(std::vector<double>{40.0, 10.0, 30.0});
    for (int k = 0; k < 6; ++k) {
      (*a)->UpdateSafe(data.batch(), prio, rng);
      (*a)->UpdateUnsafe(data.batch(), prio, rng);
    }
    // The last update wrote every sample's priority (a mean |TD error|: positive).
    for (float p : prio) CHECK((std::isfinite(p) && p > 0.0f));
    const auto after = Actions(**a, obs, triggers, &tiers);
    CheckEveryRobotMoved(before, after);
    // Six rounds: 6 critic steps per store (UBSRL also fits the evolution critic on every
    // U_D batch, critic_unsafe_fraction 1), TD3's actors every 2nd U_S step, SAC's every one.
    const std::string algo = name;
    std::map<std::string, int64_t> want;
    if (algo.starts_with("sac")) {
      want = {{"sac.actor_opt", 6}, {"sac.critic_opt", 6}};
      if (algo == "sac_lag") want["sac.cost_opt"] = 6;
    } else {
      want = {{"evolution.actor_opt", 3}, {"evolution.critic_opt", IsUbsrl(algo) ? 12 : 6}};
      if (algo == "td3_lag") want["evolution.cost_opt"] = 6;
      if (IsUbsrl(algo)) want.insert({{"recovery.rho_opt", 6}, {"recovery.lyapunov_opt", 6}});
    }
    CHECK(OptimizerSteps(**a) == want);
    std::vector<Metric> metrics;
    (*a)->AppendMetrics(&metrics);
    std::vector<std::string> names, want_names;
    for (const Metric& m : metrics) names.push_back(m.name);
    if (algo.starts_with("sac")) {
      want_names = {"critic_loss", "actor_loss", "entropy", "alpha"};
    } else {
      want_names = {"critic_loss", "actor_loss", "q_mean"};
      if (algo == "td3_lag") want_names.push_back("cost_critic_loss");
    }
    if (algo.ends_with("_lag")) want_names.push_back("lagrange");
    if (IsUbsrl(algo)) {
      want_names.insert(want_names.end(),
                        {"lyapunov_loss", "recovery_loss", "cost_constraint", "decrease_constraint",
                         "lyapunov_clipped", "lambda1", "lambda2"});
    }
    CHECK(names == want_names);
    for (const Metric& m : metrics) CHECK(std::isfinite(m.value));
    // Written by the updates (the members start at 0): the losses of the last steps.
    CHECK(MetricNamed(**a, "critic_loss") > 0.0);
    CHECK(MetricNamed(**a, "actor_loss") != 0.0);
    if (algo == "td3_lag") CHECK(MetricNamed(**a, "cost_critic_loss") > 0.0);
    if (algo.ends_with("_lag")) CHECK(MetricNamed(**a, "lagrange") == Approx(0.3));
    if (algo.starts_with("sac")) CHECK(MetricNamed(**a, "alpha") != Approx(0.2));  // auto-tuned
    if (IsUbsrl(algo)) {
      CHECK(MetricNamed(**a, "lyapunov_loss") > 0.0);
      CHECK(MetricNamed(**a, "recovery_loss") != 0.0);
      CHECK(MetricNamed(**a, "lambda1") != 1.0);  // moved from lambda_init
      CHECK(MetricNamed(**a, "lambda2") != 1.0);
    }

    proto::AlgorithmState state;
    REQUIRE((*a)->Save(&state).ok());
    auto b = MakeAlgorithm(Config(name), kDims, 999);  // different initial weights
    REQUIRE(b.ok());
    CHECK(Actions(**b, obs, triggers, &tiers) != after);
    REQUIRE((*b)->Load(state).ok());
    CHECK(Actions(**b, obs, triggers, &tiers) == after);
    // Everything came back: networks, optimizer moments, multipliers and counters.
    proto::AlgorithmState reloaded;
    REQUIRE((*b)->Save(&reloaded).ok());
    CHECK(reloaded.SerializeAsString() == state.SerializeAsString());
    // A checkpoint of another algorithm is refused with a clear error.
    const std::string other_name = algo == "td3" ? "sac" : "td3";
    auto other = MakeAlgorithm(Config(other_name), kDims, 1);
    REQUIRE(other.ok());
    const absl::Status refused = (*other)->Load(state);
    REQUIRE(absl::IsInvalidArgument(refused));
    CHECK(std::string(refused.message()) ==
          "checkpoint is of algorithm '" + algo + "', not '" + other_name + "'");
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
  // The delay counts U_S updates only: no actor step after the first, one after the second.
  (*a)->UpdateSafe(data.batch(), prio, rng);
  (*a)->UpdateUnsafe(data.batch(), prio, rng);
  CHECK(Actions(**a, obs, safe, &tiers) == before);
  for (int k = 1; k < 6; ++k) {
    (*a)->UpdateSafe(data.batch(), prio, rng);
    (*a)->UpdateUnsafe(data.batch(), prio, rng);
  }
  for (Tier t : tiers) CHECK(t == Tier::kEvolution);
  CheckEveryRobotMoved(before, Actions(**a, obs, safe, &tiers));
  // 6 U_S updates: actor steps at the 2nd, 4th and 6th; 12 critic fits (6 U_S + 6 U_D).
  const auto steps = OptimizerSteps(**a);
  CHECK(steps.at("evolution.actor_opt") == 3);
  CHECK(steps.at("evolution.critic_opt") == 12);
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
    // Every policy_delay (2) U_D updates: nothing moves after the first.
    (*a)->UpdateUnsafe(data.batch(), prio, rng);
    CHECK(Actions(**a, obs, safe, &tiers) == before);
    for (int k = 1; k < 4; ++k) (*a)->UpdateUnsafe(data.batch(), prio, rng);
    const auto after = Actions(**a, obs, safe, &tiers);
    if (on) {
      CheckEveryRobotMoved(before, after);
    } else {
      CHECK(after == before);
    }
    const auto steps = OptimizerSteps(**a);
    CHECK(steps.at("evolution.actor_opt") == (on ? 2 : 0));
    CHECK(steps.at("evolution.critic_opt") == 4);  // the U_D critic fits, either way
  }
}

TEST_CASE("Lagrangian multipliers step at each update on the recent episodes' cost", "[algo]") {
  // OmniSafe's TD3Lag / SACLag: one Adam step of lagrange_lr on -lambda (J_C - 25) per
  // update, J_C over the last lagrange_window episodes; recording an episode moves nothing.
  Data data;
  for (const char* name : {"td3_lag", "sac_lag"}) {
    INFO(name);
    proto::AlgorithmConfig c = Config(name);
    c.set_lagrange_lr(0.01);
    c.set_lagrange_window(2);
    c.set_lambda_max(0.05);
    auto a = MakeAlgorithm(c, kDims, 1);
    REQUIRE(a.ok());
    std::vector<float> prio(kBatch);
    Rng rng(2);
    auto lagrange = [&] { return MetricNamed(**a, "lagrange"); };
    auto update = [&](int times) {
      for (int k = 0; k < times; ++k) (*a)->UpdateSafe(data.batch(), prio, rng);
    };
    update(1);
    CHECK(lagrange() == 0.0);  // no episode yet: lagrange_init
    (*a)->OnEpisodeEnd(std::vector<double>{100.0, 100.0, 100.0});
    CHECK(lagrange() == 0.0);
    update(1);
    CHECK(lagrange() == Approx(0.01));  // one step of lr, not 0.01 (100 - 25)
    update(1);
    CHECK(lagrange() == Approx(0.02));
    (*a)->OnEpisodeEnd(std::vector<double>{0.0, 0.0, 0.0});  // J_C = (100 + 0) / 2 > 25
    update(1);
    CHECK(lagrange() > 0.02);
    (*a)->OnEpisodeEnd(std::vector<double>{0.0, 10.0, 20.0});  // window {0, 10}: below
    update(60);                // Adam's momentum carries lambda on for a few updates, then it falls
    CHECK(lagrange() == 0.0);  // projected: never negative
    (*a)->OnEpisodeEnd(std::vector<double>{1e4, 1e4, 1e4});
    update(30);
    CHECK(lagrange() == 0.05);  // ... nor above lambda_max
  }
  // The algorithms without a multiplier ignore episode costs.
  auto td3 = MakeAlgorithm(Config("td3"), kDims, 1);
  REQUIRE(td3.ok());
  proto::AlgorithmState before, after;
  REQUIRE((*td3)->Save(&before).ok());
  (*td3)->OnEpisodeEnd(std::vector<double>{100.0, 100.0, 100.0});
  REQUIRE((*td3)->Save(&after).ok());
  CHECK(after.SerializeAsString() == before.SerializeAsString());
}

TEST_CASE("updates allocate nothing after warm-up", "[algo][alloc]") {
  Data data;
  std::vector<proto::AlgorithmConfig> configs;
  for (const char* name : kAll) configs.push_back(Config(name));
  configs.push_back(Config("ubsrl"));
  configs.back().set_evolution_actor_on_unsafe(true);
  for (const proto::AlgorithmConfig& c : configs) {
    INFO(c.algo() << (c.evolution_actor_on_unsafe() ? " evolution_actor_on_unsafe" : ""));
    const uint64_t at_start = testing::AllocationCount();
    auto a = MakeAlgorithm(c, kDims, 7);
    REQUIRE(a.ok());
    REQUIRE(testing::AllocationCount() > at_start);  // the counter is live
    std::vector<float> prio(kBatch), act(kDims.robots * kDims.action);
    std::vector<float> obs(kDims.robots * kDims.obs, 0.1f), trig = {0.0f, 0.9f, 0.2f};
    std::vector<Tier> tiers(kDims.robots);
    Rng rng(4);
    // An episode over the cost limit, so that the Lagrangian multipliers step too.
    const std::vector<double> costs = {40.0, 30.0, 50.0};
    (*a)->OnEpisodeEnd(costs);
    for (int k = 0; k < 3; ++k) {
      (*a)->UpdateSafe(data.batch(), prio, rng);
      (*a)->UpdateUnsafe(data.batch(), prio, rng);
      (*a)->Act(obs, trig, true, rng, act, tiers);
    }
    const uint64_t before = testing::AllocationCount();
    for (int k = 0; k < 5; ++k) {
      (*a)->OnEpisodeEnd(costs);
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
    // Not vacuous: every network of both tiers moved, every priority was written, and each
    // round took both tiers' steps (U_S and U_D critic fits, actors every 2nd round).
    proto::AlgorithmState initial, trained;
    REQUIRE(initial.ParseFromString(Rounds(c, true, safe_batch, unsafe_batch, 0).state));
    REQUIRE(trained.ParseFromString(threaded.state));
    REQUIRE(trained.networks_size() == initial.networks_size());
    for (int k = 0; k < trained.networks_size(); ++k) {
      const std::string& net = trained.networks(k).name();
      INFO(net);
      const bool moved = trained.networks(k).parameters().SerializeAsString() !=
                         initial.networks(k).parameters().SerializeAsString();
      // The single-critic ablation keeps a second critic it never trains.
      const bool unused = std::string(name) == "simplified_ubsrl" && net.find(".q2") != net.npos;
      CHECK(moved == !unused);
    }
    for (float p : threaded.safe_priorities) CHECK(p > 0.0f);
    for (float p : threaded.unsafe_priorities) CHECK(p > 0.0f);
    const std::map<std::string, int64_t> want = {{"evolution.actor_opt", 6},
                                                 {"evolution.critic_opt", 24},
                                                 {"recovery.lyapunov_opt", 12},
                                                 {"recovery.rho_opt", 12}};
    CHECK(OptimizerSteps(trained) == want);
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
      const std::vector<float> obs(kDims.robots * kDims.obs, 0.2f), triggers = {0.0f, 0.9f, 0.0f};
      std::vector<Tier> tiers(kDims.robots);
      const std::vector<float> initial = Actions(**a, obs, triggers, &tiers);
      std::vector<float> prio(kBig);
      Rng rng(2);
      for (int k = 0; k < 4; ++k) {
        (*a)->UpdateSafe(batch, prio, rng);
        (*a)->UpdateUnsafe(batch, prio, rng);
      }
      std::vector<Metric> metrics;
      (*a)->AppendMetrics(&metrics);
      return std::make_tuple(metrics, initial, Actions(**a, obs, triggers, &tiers));
    };
    const auto [m32, init32, act32] = run("fp32");
    const auto [m16, init16, act16] = run("bf16");
    REQUIRE(m32.size() == m16.size());
    bool any_differs = false;
    for (size_t i = 0; i < m32.size(); ++i) {
      INFO(m32[i].name);
      CHECK(m16[i].value == Approx(m32[i].value).epsilon(0.02).margin(2e-4));
      any_differs = any_differs || m16[i].value != m32[i].value;
    }
    CHECK(any_differs);
    // Acting on one observation runs in fp32: the same initial actions. What the updates
    // moved them by (about 1e-3 in four steps) agrees to within a tenth.
    CHECK(init16 == init32);
    double moved = 0, apart = 0;
    for (size_t j = 0; j < act32.size(); ++j) {
      moved += (act32[j] - init32[j]) * (act32[j] - init32[j]);
      apart += (act16[j] - act32[j]) * (act16[j] - act32[j]);
    }
    CHECK(std::sqrt(moved) > 1e-4);
    CHECK(std::sqrt(apart) < 0.1 * std::sqrt(moved));
  }
}

}  // namespace ubsrl::algo
