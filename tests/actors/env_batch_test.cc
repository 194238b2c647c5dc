#include "actors/env_batch.h"

#include <catch2/catch.hpp>
#include <memory>
#include <vector>

#include "common/seeds.h"
#include "sim/registry.h"
#include "tests/actors/test_snapshot.h"

namespace ubsrl::actor {
namespace {

// What the local trainer does for one env and step (server/trainer/local_trainer.cc EnvStep),
// written out again: the reference the batch must match row for row.
struct ReferenceEnv {
  std::unique_ptr<sim::Scenario> s;
  std::vector<float> obs, state, triggers, row;

  void Copy() {
    obs.assign(s->observations().begin(), s->observations().end());
    state.assign(s->state().begin(), s->state().end());
    triggers.assign(s->triggers().begin(), s->triggers().end());
  }
  void Step(const algo::TransitionLayout& layout, std::span<const float> actions,
            std::span<const algo::Tier> tiers) {
    s->Step(actions);
    const bool terminal = s->terminal();
    row.assign(layout.width, -7.0f);
    algo::PackTransition(layout,
                         {.state = state,
                          .next_state = s->state(),
                          .obs = obs,
                          .next_obs = s->observations(),
                          .actions = actions,
                          .rewards = s->rewards(),
                          .costs = s->costs(),
                          .triggers = triggers,
                          .next_triggers = s->triggers(),
                          .done = terminal,
                          .tiers = tiers},
                         row);
  }
};

// `envs` envs of `scenario` with `robots` robots (0: its default).
std::unique_ptr<EnvBatch> MakeBatch(const char* scenario, int robots, int envs) {
  proto::TrainConfig c;
  c.set_scenario(scenario);
  c.set_robots(robots);
  auto made = EnvBatch::Create(c, envs);
  REQUIRE(made.ok());
  return *std::move(made);
}

TEST_CASE("EnvBatch packs every env's transition as the local trainer does",
          "[actors][env_batch]") {
  constexpr int kEnvs = 3, kActor = 2;
  constexpr uint64_t kSeed = 5;
  const std::unique_ptr<EnvBatch> made = MakeBatch("formation_circle", 3, kEnvs);
  EnvBatch& batch = *made;
  const sim::ScenarioSpec& spec = batch.spec();
  const algo::TransitionLayout& layout = batch.layout();
  const int r = spec.num_robots, a = spec.action_dim;
  REQUIRE(r == 3);
  auto policy = policy::Policy::Create(testing::SmallSnapshot(spec, 1), kEnvs);
  auto reference_policy = policy::Policy::Create(testing::SmallSnapshot(spec, 1), kEnvs);
  REQUIRE(policy.ok());
  REQUIRE(reference_policy.ok());

  std::vector<ReferenceEnv> ref(kEnvs);
  for (int e = 0; e < kEnvs; ++e) {
    auto s = sim::MakeScenario("formation_circle", {.num_robots = 3});
    REQUIRE(s.ok());
    ref[e].s = *std::move(s);
    ref[e].s->Reset(TrainEpisodeSeed(kSeed, kActor, e));
    ref[e].Copy();
  }
  batch.Start(kSeed, kActor);
  CHECK(batch.episodes_started() == kEnvs);

  Rng rng(9), reference_rng(9);
  int64_t next_episode = kEnvs;
  std::vector<float> obs, triggers, actions(kEnvs * r * a);
  std::vector<algo::Tier> tiers(kEnvs * r);
  for (int step = 0; step < 200; ++step) {
    const bool random = step < 100;
    batch.Step(**policy, random, rng);
    // The reference actions: uniform env-major draws (tiers from triggers, as the policy has a
    // recovery tier), else one batched Act over the same observations.
    obs.clear();
    triggers.clear();
    for (const ReferenceEnv& e : ref) {
      obs.insert(obs.end(), e.obs.begin(), e.obs.end());
      triggers.insert(triggers.end(), e.triggers.begin(), e.triggers.end());
    }
    if (random) {
      for (float& x : actions) x = static_cast<float>(reference_rng.Uniform(-1.0, 1.0));
      for (size_t i = 0; i < tiers.size(); ++i) {
        tiers[i] = triggers[i] >= (*reference_policy)->trigger_threshold() ? algo::Tier::kRecovery
                                                                           : algo::Tier::kEvolution;
      }
    } else {
      (*reference_policy)->Act(obs, triggers, true, reference_rng, actions, tiers);
    }
    for (int e = 0; e < kEnvs; ++e) {
      ref[e].Step(layout, std::span<const float>(actions).subspan(e * r * a, r * a),
                  std::span<const algo::Tier>(tiers).subspan(e * r, r));
      const std::span<const float> row = batch.row(e);
      REQUIRE(std::vector<float>(row.begin(), row.end()) == ref[e].row);
      // An episode that ended restarts at once with the actor's next episode seed.
      REQUIRE((batch.episode_end(e) != nullptr) == ref[e].s->done());
      if (ref[e].s->done()) ref[e].s->Reset(TrainEpisodeSeed(kSeed, kActor, next_episode++));
      ref[e].Copy();
    }
  }
}

TEST_CASE("EnvBatch reports each finished episode and resets with the actor's next seed",
          "[actors][env_batch]") {
  constexpr int kEnvs = 2, kActor = 1;
  constexpr uint64_t kSeed = 3;
  const std::unique_ptr<EnvBatch> made = MakeBatch("circle", 0, kEnvs);
  EnvBatch& batch = *made;
  const sim::ScenarioSpec& spec = batch.spec();
  auto policy = policy::Policy::Create(testing::SmallSnapshot(spec, 0), kEnvs);
  REQUIRE(policy.ok());
  batch.Start(kSeed, kActor);
  Rng rng(1);
  std::vector<double> costs(kEnvs, 0.0), returns(kEnvs, 0.0);
  const algo::TransitionLayout& layout = batch.layout();
  int ended = 0;
  for (int step = 1; step <= spec.max_steps; ++step) {
    batch.Step(**policy, /*random=*/true, rng);
    for (int e = 0; e < kEnvs; ++e) {
      const std::span<const float> row = batch.row(e);
      returns[e] += row[layout.reward];
      costs[e] += row[layout.cost];
      const v1::EpisodeEnd* end = batch.episode_end(e);
      if (end == nullptr) continue;
      ++ended;
      CHECK(step == spec.max_steps);  // circle ends at its horizon
      CHECK(end->steps() == spec.max_steps);
      CHECK(row[layout.done] == 0.0f);  // the horizon truncates: no terminal
      CHECK(end->episode_return() == Approx(returns[e]));
      CHECK(end->episode_cost() == Approx(costs[e]));
      REQUIRE(end->robot_costs_size() == 1);
      CHECK(end->robot_costs(0) == Approx(costs[e]));
      CHECK(
          (end->outcome() == "success" || end->outcome() == "risk" || end->outcome() == "timeout"));
      CHECK(end->wall_seconds() >= 0);
    }
  }
  CHECK(ended == kEnvs);
  CHECK(batch.episodes_started() == 2 * kEnvs);
  // Env 0 restarted with this actor's episode 2, env 1 with episode 3: the next rows start
  // from those episodes' first observations.
  batch.Step(**policy, /*random=*/true, rng);
  for (int e = 0; e < kEnvs; ++e) {
    auto s = sim::MakeScenario("circle");
    REQUIRE(s.ok());
    (*s)->Reset(TrainEpisodeSeed(kSeed, kActor, kEnvs + e));
    const std::span<const float> row = batch.row(e).subspan(layout.obs, spec.obs_dim);
    const std::span<const float> first = (*s)->observations();
    CHECK(std::vector<float>(row.begin(), row.end()) ==
          std::vector<float>(first.begin(), first.end()));
  }
}

TEST_CASE("EnvBatch's episode costs repeat a risk ending's last cost to the horizon",
          "[actors][env_batch]") {
  // coop_search under random actions: episodes end in collisions long before the 500-step
  // horizon. The robot costs the learners see add (500 - steps) times each robot's last
  // cost (common/algo/transition.h AbsorbingEpisodeCosts); episode_cost stays as paid.
  const std::unique_ptr<EnvBatch> made = MakeBatch("coop_search", 3, 1);
  EnvBatch& batch = *made;
  const sim::ScenarioSpec& spec = batch.spec();
  auto policy = policy::Policy::Create(testing::SmallSnapshot(spec, 0), 1);
  REQUIRE(policy.ok());
  batch.Start(5, 0);
  Rng rng(2);
  const algo::TransitionLayout& layout = batch.layout();
  std::vector<double> paid(3, 0.0);
  bool checked = false;
  for (int step = 0; step < 20 * spec.max_steps && !checked; ++step) {
    batch.Step(**policy, /*random=*/true, rng);
    const std::span<const float> row = batch.row(0);
    for (int i = 0; i < 3; ++i) paid[i] += row[layout.cost + i];
    const v1::EpisodeEnd* end = batch.episode_end(0);
    if (end == nullptr) continue;
    REQUIRE(end->robot_costs_size() == 3);
    if (end->outcome() == "risk" && end->steps() < spec.max_steps) {
      REQUIRE(row[layout.done] == 1.0f);
      const int left = spec.max_steps - end->steps();
      double sum = 0, extra = 0;
      for (int i = 0; i < 3; ++i) {
        INFO("robot " << i);
        CHECK(end->robot_costs(i) == Approx(paid[i] + left * row[layout.cost + i]));
        sum += paid[i];
        extra += end->robot_costs(i) - paid[i];
      }
      CHECK(end->episode_cost() == Approx(sum));
      CHECK(extra >= left);  // the robot that collided paid 1 at its last step
      checked = true;
    } else {
      for (int i = 0; i < 3; ++i) CHECK(end->robot_costs(i) == Approx(paid[i]));
    }
    std::fill(paid.begin(), paid.end(), 0.0);
  }
  CHECK(checked);
}

}  // namespace
}  // namespace ubsrl::actor
